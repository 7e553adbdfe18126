"""Benchmark: two Procedure 1 runs compared on the hypotheses they share.

For each object folder present in both runs (each holding a ``hypotheses.json``),
takes the hypotheses simulated in both (same loop and segment) and prints, per
object and pooled: how many, the share with max GLI >= 0.75 and >= 1.0, the median
and largest penetration estimate, and the mean wall time, for run A beside run B.
Used to measure a change to the model (e.g. the collision potential) on committed
results.

    python benchmarks/compare_runs.py RUN_A RUN_B [--objects chair cup ...]
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np


def _simulated(path: Path) -> dict[str, dict]:
    """Simulated hypotheses by key, from hypotheses.json or (committed results) .csv."""
    if (path / "hypotheses.json").exists():
        doc = json.loads((path / "hypotheses.json").read_text())
        return {h["key"]: h for h in doc["hypotheses"] if h.get("max_linking") is not None}
    rows = csv.DictReader((path / "hypotheses.csv").open())
    return {r["key"]: {"max_linking": float(r["max_linking"]),
                       "penetration_estimate_mm": float(r["penetration_estimate_mm"]),
                       "wall_time": float(r["wall_time"])} for r in rows if r["max_linking"]}


def _row(label: str, hyps: list[dict]) -> str:
    gli = np.array([h["max_linking"] for h in hyps])
    pen = np.array([h["penetration_estimate_mm"] for h in hyps])
    wall = np.mean([h["wall_time"] for h in hyps])
    return (f"{label:>4} GLI>=0.75 {100 * (gli >= 0.75).mean():5.1f} %  GLI>=1.0 "
            f"{100 * (gli >= 1.0).mean():5.1f} %  penetration median {np.median(pen):5.2f} mm, "
            f"max {pen.max():5.2f} mm  wall {wall:5.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_a", type=Path)
    parser.add_argument("run_b", type=Path)
    parser.add_argument("--objects", nargs="*")
    args = parser.parse_args()
    names = args.objects or sorted(
        p.parent.name for p in args.run_a.glob("*/hypotheses.csv")
        if (args.run_b / p.parent.name / "hypotheses.csv").exists())
    pooled_a, pooled_b = [], []
    for name in names:
        a, b = _simulated(args.run_a / name), _simulated(args.run_b / name)
        shared = sorted(set(a) & set(b))
        if not shared:
            print(f"{name}: no shared hypotheses")
            continue
        print(f"{name}: {len(shared)} shared hypotheses")
        print(_row("A", [a[k] for k in shared]))
        print(_row("B", [b[k] for k in shared]))
        pooled_a += [a[k] for k in shared]
        pooled_b += [b[k] for k in shared]
    if pooled_a:
        print(f"pooled: {len(pooled_a)} shared hypotheses")
        print(_row("A", pooled_a))
        print(_row("B", pooled_b))


if __name__ == "__main__":
    main()
