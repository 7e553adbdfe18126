"""Benchmark: Procedure 1 wall times (targets: 100 % cup <= 60 s on 2 workers;
the whole five-objects experiment <= 20 min).

    python benchmarks/procedure1_speed.py [--five-objects]
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from drake_holegrasp.experiments import paper
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.procedure1 import run_procedure1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--five-objects", action="store_true",
                        help="also time the whole five-objects experiment (~10 min)")
    args = parser.parse_args()
    mesh = make_object("cup")
    points = sample_surface(mesh, 2100, 0.003, seed=0)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        result = run_procedure1(points, mesh, tmp, workers=args.workers, progress=False)
        wall = time.perf_counter() - t0
    gli = np.array([r["max_linking"] for r in result.simulated])
    print(f"cup 100 %: {len(result.records)} hypotheses ({len(result.simulated)} simulated, "
          f"{len(result.records) - len(result.simulated)} rejected) in {wall:.1f} s wall on "
          f"{args.workers} workers (target <= 60 s); max GLI >= 1.0 in "
          f"{int((gli >= 1).sum())}, >= 0.75 in {int((gli >= 0.75).sum())}")
    if args.five_objects:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            paper.five_objects(tmp, workers=args.workers, recordings=0)
            print(f"five-objects experiment: {time.perf_counter() - t0:.0f} s wall on "
                  f"{args.workers} workers (target <= 1200 s)")


if __name__ == "__main__":
    main()
