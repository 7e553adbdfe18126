"""Fault injection at scale: kill -9 a Procedure 1 run at random instants, then rerun.

An uninterrupted reference run of N hypotheses (the torus, one worker), then K trials: each
starts the same run into a fresh folder, kills it with SIGKILL at a random instant, reruns it
to the end, and checks that every key is stored exactly once and that every record equals the
reference's (timings aside). Prints each trial and the totals.

    python benchmarks/kill_resume.py [--hypotheses 20] [--kills 50] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

KEEP = ("key", "accepted", "reason", "linking", "windings", "final_state",
        "controller_iterations", "fingers_in_contact")


def command(out: Path, hypotheses: int) -> list[str]:
    return [sys.executable, "-m", "drake_holegrasp.cli", "hypotheses", "torus", "--out",
            str(out), "--max-hypotheses", str(hypotheses), "--workers", "1",
            "--record-best", "0", "--max-time", "3"]


def stored(out: Path) -> tuple[list[str], dict]:
    with sqlite3.connect(out / "run.sqlite") as db:
        rows = [json.loads(t) for (t,) in db.execute("SELECT json FROM records")]
    return [r["key"] for r in rows], {r["key"]: {k: r.get(k) for k in KEEP} for r in rows}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hypotheses", type=int, default=20)
    parser.add_argument("--kills", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp(prefix="kill_resume_"))
    t0 = time.perf_counter()
    subprocess.run(command(root / "reference", args.hypotheses), check=True,
                   capture_output=True)
    span = time.perf_counter() - t0
    _, reference = stored(root / "reference")
    print(f"reference: {len(reference)} records in {span:.1f} s", flush=True)
    rng = np.random.default_rng(args.seed)
    good = 0
    for trial in range(args.kills):
        out = root / f"trial_{trial:02d}"
        delay = rng.uniform(0.0, span)
        proc = subprocess.Popen(command(out, args.hypotheses), stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        time.sleep(delay)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        before = len(stored(out)[0]) if (out / "run.sqlite").exists() else 0
        subprocess.run(command(out, args.hypotheses), check=True, capture_output=True)
        keys, records = stored(out)
        once = len(keys) == len(set(keys)) == len(reference)
        same = records == reference
        good += once and same
        print(f"trial {trial:2d}: killed at {delay:5.1f} s with {before:2d} stored; after the "
              f"rerun {len(keys)} records, each key once: {once}, equal to the reference: "
              f"{same}", flush=True)
    print(f"{good} of {args.kills} trials: every key exactly once and every record equal")


if __name__ == "__main__":
    main()
