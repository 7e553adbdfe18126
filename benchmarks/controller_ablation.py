"""Benchmark: what each of our controller's changes to the paper's buys.

Runs the controller ablation (drake_holegrasp.experiments.ablation) on the five
objects with the cage test, and prints the table: per controller configuration,
the share of grasps with max GLI >= 0.75 and >= 1.0, the cage rate, the wall time
per hypothesis and the median penetration.

    python benchmarks/controller_ablation.py [--out results/controller_ablation]
        [--per-object 10] [--workers 2]
"""

from __future__ import annotations

import argparse
import logging

from drake_holegrasp.experiments.ablation import controller_ablation


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/controller_ablation")
    parser.add_argument("--per-object", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    report = controller_ablation(args.out, max_hypotheses=args.per_object, workers=args.workers)
    print(report.read_text())


if __name__ == "__main__":
    main()
