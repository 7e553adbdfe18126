"""Benchmark: the cost of storing one hypothesis record (on the path of every hypothesis).

Stores N records of a real hypothesis's size (one of the torus, with its final state and
linking) in a fresh run folder, each in its own durable transaction, and prints the median and
95th percentile per record.

    python benchmarks/run_store.py [--records 500] [--folder DIR]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time

import numpy as np

from drake_holegrasp.runs.folder import run_setup
from drake_holegrasp.runs.store import RunStore


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", type=int, default=500)
    parser.add_argument("--folder", default=None, help="where (default: a temporary folder)")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    record = {"loop": 0, "accepted": True, "reason": None, "max_linking": 1.2,
              "linking": [1.2, 1.1], "windings": [1.4, 1.3],
              "start_pose": rng.normal(size=(4, 4)).tolist(),
              "final_state": {f"q{k}": float(v) for k, v in enumerate(rng.normal(size=16))},
              "cage": {"caged_without_friction": True, "trials": [{"escaped": False}] * 10}}
    print(f"record of {len(json.dumps(record))} bytes")
    folder = args.folder or tempfile.mkdtemp(prefix="run_store_")
    setup = run_setup({"max_time": 25.0}, False, None, np.zeros((3, 3)), vertices=np.zeros((3, 3)),
                      faces=np.zeros((1, 3), dtype=int))
    times = []
    with RunStore(folder, setup) as store:
        for k in range(args.records):
            t0 = time.perf_counter()
            store.add({**record, "key": f"L00S{k:04d}", "segment": k})
            times.append(time.perf_counter() - t0)
    ms = 1e3 * np.asarray(times)
    print(f"{args.records} records in {folder}: median {np.median(ms):.2f} ms, "
          f"95th percentile {np.percentile(ms, 95):.2f} ms, max {ms.max():.2f} ms per record")


if __name__ == "__main__":
    main()
