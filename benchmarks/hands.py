"""Benchmark: two hands on the same object set, side by side.

Reads two benchmark folders (``holegrasp experiment benchmark --out DIR [--hand NAME]``, one
per hand) and prints, per object and pooled: whether the best-ranked grasp is solved by the
frictionless cage test and by DexGraspBench's protocol, the grasps simulated, and the wall
seconds of one hypothesis (its grasp, then its grasp with the validations and score), with
each hand's ratio to the first's. Objects are grouped by the width of their narrowest
graspable hole (twice its aperture radius, from the first folder's ``hypotheses.json``): 2-6 cm,
the holes of household objects at their real size, and wider, so the table shows where each
hand belongs.

    python benchmarks/hands.py results/benchmark results/benchmark_shadow \
        --labels bh8_280 shadow --plot results/benchmark_shadow/hands.png

``--cost OBJECT ...`` instead runs the same hypotheses of those benchmark objects with each
hand, one process, nothing else running (``hypotheses --max-hypotheses 8 --validate``, no grasp
search or grip), and prints each hand's median seconds per hypothesis and their ratio:

    python benchmarks/hands.py --cost mug_pb peg_ring_mw hoop_mw

``--plot`` draws each object at its narrowest graspable hole's width and its shortest loop's
length, marked by which hands' best-ranked grasps the cage test solves, with each hand's
hand-size rule (its finger thickness and shortest loop).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def _rows(folder: Path) -> dict[str, dict]:
    doc = json.loads((folder / "summary.json").read_text())
    return {r["object"]: r for r in doc["objects"]}, doc


def _records(folder: Path, name: str) -> list[dict]:
    path = folder / name / "hypotheses.jsonl"
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _hypothesis_seconds(folder: Path, names: list[str]) -> tuple[float, float, int]:
    """(median grasp wall s, median grasp + validations wall s, count) of the simulated
    hypotheses (the paper's ones, not grips) of these objects; a grasp's seconds are both of
    its finishes' (the best-of finish simulates two). The escape load's are not recorded."""
    grasp, whole = [], []
    for name in names:
        for r in _records(folder, name):
            if r.get("wall_time") is None or r.get("grip"):
                continue
            both = r["wall_time"] + ((r.get("alternative") or {}).get("wall_time") or 0.0)
            grasp.append(both)
            checks = sum(v.get("wall_time") or 0.0 for v in (r.get("validation") or {}).values()
                         if isinstance(v, dict))
            whole.append(both + checks)
    if not grasp:
        return float("nan"), float("nan"), 0
    return float(np.median(grasp)), float(np.median(whole)), len(grasp)


def _hole_width(folder: Path, name: str) -> float | None:
    """The narrowest graspable hole's width (m) of an object's run, None without one."""
    path = folder / name / "hypotheses.json"
    if not path.exists():
        return None
    loops = json.loads(path.read_text()).get("loops") or []
    widths = [2 * lp["hole"]["aperture"] for lp in loops if lp.get("graspable") and lp.get("hole")]
    return min(widths) if widths else None


def _shortest_loop(folder: Path, name: str) -> float | None:
    path = folder / name / "hypotheses.json"
    if not path.exists():
        return None
    lengths = [lp["length"] for lp in json.loads(path.read_text()).get("loops") or []
               if lp.get("graspable")]
    return min(lengths) if lengths else None


def _plot(path: Path, names, hole, loop, solved, labels) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_holegrasp.grasping.hypotheses import min_loop_length
    from drake_holegrasp.hand.spec import HANDS

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    style = {(True, True): ("o", "tab:green", "both"), (True, False): ("s", "tab:blue", None),
             (False, True): ("D", "tab:orange", None), (False, False): ("x", "tab:gray", "neither")}
    style[(True, False)] = ("s", "tab:blue", f"{labels[0]} only")
    style[(False, True)] = ("D", "tab:orange", f"{labels[1]} only")
    seen = set()
    for n in names:
        if hole[n] is None or loop[n] is None:
            continue
        key = (solved[0][n], solved[1][n])
        marker, colour, label = style[key]
        ax.scatter(100 * hole[n], 100 * loop[n], marker=marker, color=colour,
                   label=None if key in seen else f"cage solved: {label}")
        seen.add(key)
        ax.annotate(n.rsplit("_", 1)[0], (100 * hole[n], 100 * loop[n]), fontsize=6,
                    xytext=(3, 2), textcoords="offset points")
    for lab, dash in zip(labels, ("--", ":")):
        spec = HANDS.get(lab)
        if spec is not None:
            ax.axvline(100 * spec.finger_thickness, ls=dash, color="k", lw=0.8)
            ax.axhline(100 * min_loop_length(spec.finger_thickness), ls=dash, color="k", lw=0.8,
                       label=f"{lab}: finger {100 * spec.finger_thickness:.1f} cm, shortest "
                             f"loop {100 * min_loop_length(spec.finger_thickness):.1f} cm")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("narrowest graspable hole (cm across)")
    ax.set_ylabel("shortest graspable loop (cm)")
    ax.set_title("Which objects each hand cages (the benchmark's best-ranked grasps)")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    print(f"wrote {path}")


def _solved(row: dict | None, protocol: str) -> str:
    if row is None or row.get("status") != "done":
        return "-" if row is None else row.get("status", "-")
    return "yes" if (row.get(protocol) or {}).get("solved") else "no"


def cost(objects: list[str], hands=("bh8_280", "shadow"), hypotheses: int = 8) -> None:
    """Each hand's median wall seconds per hypothesis on the same objects, run in turn."""
    import subprocess
    import sys
    import tempfile

    from drake_holegrasp.objects.caging_set import BENCHMARK_DIR, benchmark_object

    root = Path(tempfile.mkdtemp(prefix="hands_cost_"))
    medians = {}
    for hand in hands:
        for name in objects:
            mesh = BENCHMARK_DIR / benchmark_object(name).file
            subprocess.run([sys.executable, "-m", "drake_holegrasp.cli", "hypotheses", str(mesh),
                            "--hand", hand, "--out", str(root / hand / name), "--validate",
                            "--max-hypotheses", str(hypotheses), "--workers", "1",
                            "--no-grasp-search", "--no-force-closure"],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        medians[hand] = _hypothesis_seconds(root / hand, objects)
        g, w, k = medians[hand]
        print(f"{hand}: {g:.2f} s to grasp, {w:.2f} s with its validations (median of {k})")
    (g0, w0, _), (g1, w1, _) = medians[hands[0]], medians[hands[1]]
    print(f"{hands[1]} / {hands[0]}: {g1 / g0:.2f}x to grasp, {w1 / w0:.2f}x with validations")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="*", type=Path)
    ap.add_argument("--cost", nargs="+", metavar="OBJECT", default=None)
    ap.add_argument("--labels", nargs=2, default=None)
    ap.add_argument("--plot", type=Path, default=None, help="write the picture here (PNG)")
    args = ap.parse_args()
    if args.cost:
        cost(args.cost)
        return
    if len(args.folders) != 2:
        ap.error("give two benchmark folders (or --cost OBJECT ...)")
    labels = args.labels or [f.name for f in args.folders]
    (a, doc_a), (b, doc_b) = (_rows(f) for f in args.folders)
    names = [n for n in a if n in b]
    hole = {n: _hole_width(args.folders[0], n) or _hole_width(args.folders[1], n)
            for n in names}
    print(f"{'object':22s} {'hole (cm)':>9s}  " + "  ".join(
        f"{lab[:9]:>9s} cage/DGB/n" for lab in labels))
    for n in sorted(names, key=lambda n: hole[n] or 0.0):
        cells = [f"{_solved(r[n], 'cage'):>9s} {_solved(r[n], 'dexgraspbench'):>3s} "
                 f"{r[n].get('simulated', 0):3d}" for r in (a, b)]
        width = "-" if hole[n] is None else f"{100 * hole[n]:.1f}"
        print(f"{n:22s} {width:>9s}  " + "  ".join(cells))
    print()
    groups = (("holes 2-6 cm", lambda w: w is not None and 0.02 <= w <= 0.06),
              ("wider holes", lambda w: w is not None and w > 0.06),
              ("no graspable loop", lambda w: w is None), ("all", lambda w: True))
    for words, belongs in groups:
        group = [n for n in names if belongs(hole[n])]
        parts = []
        for lab, r in zip(labels, (a, b)):
            cage = sum(_solved(r[n], "cage") == "yes" for n in group)
            dgb = sum(_solved(r[n], "dexgraspbench") == "yes" for n in group)
            parts.append(f"{lab}: cage {cage}/{len(group)}, DGB {dgb}/{len(group)}")
        print(f"{words} ({len(group)} objects): " + "; ".join(parts))
    print()
    if args.plot is not None:
        loop = {n: _shortest_loop(args.folders[0], n) or _shortest_loop(args.folders[1], n)
                for n in names}
        solved = [{n: _solved(r[n], "cage") == "yes" for n in names} for r in (a, b)]
        _plot(args.plot, names, hole, loop, solved, labels)
    base = None
    for lab, folder in zip(labels, args.folders):
        g, w, k = _hypothesis_seconds(folder, names)
        base = base or (g, w)
        print(f"{lab}: one hypothesis {g:.2f} s to grasp ({g / base[0]:.2f}x), {w:.2f} s with "
              f"its validations ({w / base[1]:.2f}x), median of {k}")


if __name__ == "__main__":
    main()
