"""Benchmark: a worker's memory across many objects (issue: caches that grow per object).

A worker does, for each of N objects in turn, what Procedure 1 asks of it: set the object up,
build its diagram, run one hypothesis. The objects are the built-in ones at N different
scales, each new to every cache. Printed: the worker's resident memory after 5 objects and
after N, and the ratio (the target is within 20 %), for
- ``pool``: a one-process ProcessExecutor, as a batch runs (its pool is started anew every
  ``objects_per_pool`` objects);
- ``inline``: one process that never restarts (what pydrake itself leaves behind).

    python benchmarks/worker_memory.py [--objects 50] [--max-time 1.0] [--modes pool inline]
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from drake_holegrasp.config import override
from drake_holegrasp.grasping.distance import delaunay_surface
from drake_holegrasp.hand.planning import plan_loop_segments
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.procedure1 import run as procedure1
from drake_holegrasp.procedure1 import worker
from drake_holegrasp.runs.executors import ProcessExecutor
from drake_holegrasp.topology import compute_loop_set

NAMES = ("torus", "cup", "double_torus", "scissors", "toy")


def rss_mb() -> float:
    """The process's current resident set (MB), from /proc (ru_maxrss is only the peak)."""
    with open("/proc/self/statm") as fh:
        pages = int(fh.read().split()[1])
    return pages * resource.getpagesize() / 2**20


def one_hypothesis(task) -> float:
    """In the worker: run the task, then report the worker's resident memory."""
    worker.run_hypothesis(task)
    return rss_mb()


def object_job(k: int, config) -> tuple[tuple, tuple]:
    """(the worker's set-up arguments, one task) for the k-th object."""
    mesh = make_object(NAMES[k % len(NAMES)], 1.0 + 0.01 * k)
    points = sample_surface(mesh, 2100, 0.003, seed=k)
    loops = compute_loop_set(points)
    plans = plan_loop_segments(points, loops, 0, delaunay_surface(points))
    segment = next((p.segment for p in plans if not p.obstructed), 0)
    initargs = (worker.WorkerSetup(points, np.asarray(mesh.vertices), np.asarray(mesh.faces),
                                   loops, config),)
    return initargs, (0, segment, 0.0)


def measure(mode: str, objects: int, config) -> dict[int, float]:
    marks = {}
    executor = ProcessExecutor(1) if mode == "pool" else None
    t0 = time.perf_counter()
    try:
        for k in range(objects):
            initargs, task = object_job(k, config)
            if executor is None:
                worker.init_worker(*initargs)
                marks[k + 1] = one_hypothesis(task)
            else:
                ((_, marks[k + 1]),) = executor.run(one_hypothesis, [task],
                                                    worker.init_worker, initargs)
            if (k + 1) % 5 == 0:
                print(f"{mode}: {k + 1:3d} objects, worker at {marks[k + 1]:7.1f} MB "
                      f"({time.perf_counter() - t0:.0f} s)", flush=True)
    finally:
        if executor is not None:
            executor.close()
    return marks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=50)
    parser.add_argument("--max-time", type=float, default=1.0,
                        help="simulated seconds per hypothesis (memory, not grasps, is measured)")
    parser.add_argument("--modes", nargs="+", default=["pool", "inline"],
                        choices=["pool", "inline"])
    args = parser.parse_args()
    config = override(procedure1.Procedure1Config(), max_time=args.max_time)
    for mode in args.modes:
        marks = measure(mode, args.objects, config)
        first, last = marks[min(5, args.objects)], marks[args.objects]
        peak = max(marks.values())
        print(f"{mode}: after 5 objects {first:.1f} MB, after {args.objects} {last:.1f} MB "
              f"(x{last / first:.3f}); the most at any object {peak:.1f} MB (x{peak / first:.3f})")


if __name__ == "__main__":
    main()
