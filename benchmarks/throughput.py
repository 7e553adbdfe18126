"""Benchmark: hypotheses per second on one object set, per engine.

Runs the same batch (Procedure 1 on a few built-in objects, the same evenly spaced
hypotheses of each) with 1 local process, a 2-process pool, and a 2-worker Dask
LocalCluster, each into a fresh folder, and prints the throughput and the scaling
efficiency (throughput / (workers x the 1-process throughput)).

    python benchmarks/throughput.py [--objects cup torus scissors] [--per-object 4]
"""

from __future__ import annotations

import argparse
import logging
import tempfile
import time
from pathlib import Path

from drake_holegrasp.config import override
from drake_holegrasp.procedure1 import Procedure1Config
from drake_holegrasp.procedure1.batch import run_batch
from drake_holegrasp.runs.executors import DaskExecutor, ProcessExecutor, SerialExecutor


def _run(label: str, executor, objects, config, root: Path) -> tuple[int, float]:
    t0 = time.perf_counter()
    run_batch(objects, root / label, config, executor, progress=False)
    wall = time.perf_counter() - t0
    count = sum(1 for f in (root / label).glob("*/hypotheses.jsonl")
                for line in f.read_text().splitlines() if line.strip())
    return count, wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", nargs="+", default=["cup", "torus", "scissors"])
    parser.add_argument("--per-object", type=int, default=4)
    args = parser.parse_args()
    logging.getLogger("distributed").setLevel(logging.WARNING)
    config = override(Procedure1Config(), max_hypotheses=args.per_object)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        rows = [("1 process", 1, *_run("serial", SerialExecutor(), args.objects, config, root))]
        pool = ProcessExecutor(2)
        try:
            rows.append(("process pool, 2", 2, *_run("pool", pool, args.objects, config, root)))
        finally:
            pool.close()
        dask = DaskExecutor(workers=2)
        try:
            rows.append(("Dask LocalCluster, 2", 2,
                         *_run("dask", dask, args.objects, config, root)))
        finally:
            dask.close()
    base = rows[0][2] / rows[0][3]
    print(f"{len(args.objects)} objects x {args.per_object} hypotheses; wall includes "
          "planning and worker start-up")
    print("engine                  workers  hypotheses  wall s  hyp/s  efficiency")
    for label, workers, count, wall in rows:
        rate = count / wall
        print(f"{label:22s}  {workers:7d}  {count:10d}  {wall:6.1f}  {rate:5.2f}  "
              f"{rate / (workers * base):9.0%}")


if __name__ == "__main__":
    main()
