"""Tutorial 3: Procedure 1 (every grasp hypothesis of an object) on the double torus.

Extracts the loops, applies the hand-size rule, plans a start pose and an
obstruction test per segment, and runs the accepted hypotheses on two worker
processes with a progress bar. Each grasp gets its escape load (the load in g it
holds without friction), and the list comes ranked by it: the first is the one to
execute. The output folder is resumable: run the script again and finished
hypotheses are skipped.

    .venv/bin/python tutorials/03_procedure1.py [--out out/tutorial_03] [--max 8]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from drake_holegrasp.experiments.procedure1 import Procedure1Config, record_best, run_procedure1
from drake_holegrasp.experiments.ranking import ranked
from drake_holegrasp.objects import make_object, sample_surface


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/tutorial_03")
    parser.add_argument("--max", type=int, default=8, help="accepted hypotheses to run")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()

    mesh = make_object("double_torus")
    points = sample_surface(mesh, 2100, noise=0.003, seed=0)
    config = Procedure1Config(max_hypotheses=args.max)
    result = run_procedure1(points, mesh, args.out, config, workers=args.workers)
    print(f"Betti numbers {result.betti}; loops: "
          + ", ".join(f"{lp['length']:.3f} m" for lp in result.loops))
    print("most likely to hold first:")
    print("hypothesis  escape load (g)  max GLI  finish")
    for r in ranked(result.records):
        print(f"{r['key']:<10}  {r['escape_load']['g']:>15.2f}  {r['max_linking']:>7.2f}  "
              f"{r['finish']}")
    for r in result.records:
        if not r["accepted"]:
            print(f"{r['key']:<10}  rejected: {r['reason']}")
    for path in record_best(points, mesh, result, Path(args.out), 1, config):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
