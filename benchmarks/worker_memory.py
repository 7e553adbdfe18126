"""Benchmark: a worker's memory across many objects (issue: caches that grow per object).

One process does what a Procedure 1 worker does for each of N objects in turn (set the object
up, build its diagram, run one hypothesis): the built-in objects at N different scales, each a
new object to every cache. It prints the resident memory after 5 objects and after N, and the
ratio (the target is within 20 %).

    python benchmarks/worker_memory.py [--objects 50] [--max-time 1.0]
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from drake_holegrasp.experiments import procedure1
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.sim.grasp_diagram import delaunay_surface, loops_of, plan_segments

NAMES = ("torus", "cup", "double_torus", "scissors", "toy")


def rss_mb() -> float:
    """The process's current resident set (MB), from /proc (ru_maxrss is only the peak)."""
    with open("/proc/self/statm") as fh:
        pages = int(fh.read().split()[1])
    return pages * resource.getpagesize() / 2**20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=50)
    parser.add_argument("--max-time", type=float, default=1.0,
                        help="simulated seconds per hypothesis (memory, not grasps, is measured)")
    args = parser.parse_args()
    config = procedure1.Procedure1Config(max_time=args.max_time)
    marks = {}
    t0 = time.perf_counter()
    for k in range(args.objects):
        mesh = make_object(NAMES[k % len(NAMES)], 1.0 + 0.01 * k)
        points = sample_surface(mesh, 2100, 0.003, seed=k)
        loops = loops_of(points)
        plans = plan_segments(points, loops, 0, *delaunay_surface(points))
        segment = next((p.segment for p in plans if not p.obstructed), 0)
        procedure1._init_worker(points, np.asarray(mesh.vertices), np.asarray(mesh.faces),
                                loops, config)
        procedure1._run_one((0, segment, 0.0))
        marks[k + 1] = rss_mb()
        if (k + 1) % 5 == 0:
            print(f"{k + 1:3d} objects: {marks[k + 1]:7.1f} MB resident "
                  f"({time.perf_counter() - t0:.0f} s)", flush=True)
    first, last = marks[min(5, args.objects)], marks[args.objects]
    print(f"after 5 objects {first:.1f} MB, after {args.objects} {last:.1f} MB: "
          f"x{last / first:.3f}")


if __name__ == "__main__":
    main()
