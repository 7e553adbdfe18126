"""Benchmark: one grasp hypothesis end to end (start -> controller -> auto-grasp -> score).

Prints controller iterations, simulated time, wall time (build / simulate) and
the real-time factor, for an object's unobstructed segments of its first loop, on
one core: first with a diagram built for each hypothesis, then with one diagram
built once and reused (what Procedure 1 does), and the median of each.

    python benchmarks/grasp.py [--object cup|mug_pybullet|FILE] [--segments N]
"""

from __future__ import annotations

import argparse
import os
import time

from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
from drake_holegrasp.diagrams.grasp_run import run_grasp
from drake_holegrasp.grasping.distance import delaunay_surface, object_distance
from drake_holegrasp.hand.planning import plan_loop_segments
from drake_holegrasp.objects import resolve_input
from drake_holegrasp.topology import compute_loop_set


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--segments", type=int, default=4, help="how many free segments to run")
    parser.add_argument("--object", default="cup",
                        help="a built-in or third-party object name, or a mesh file")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    src = resolve_input(args.object, 2100, 0.003, 0)
    mesh, points = src.mesh, src.points
    loops = compute_loop_set(points)
    t0 = time.perf_counter()
    object_distance(mesh)
    print(f"{args.object}: {len(mesh.faces)} triangles; distance field (once per "
          f"object): {time.perf_counter() - t0:.2f} s")
    free = [p for p in plan_loop_segments(points, loops, 0, delaunay_surface(points))
            if not p.obstructed][: args.segments]
    t0 = time.perf_counter()
    reused = build_grasp_diagram(points, mesh, loops=loops)
    print(f"one diagram (built once per object): {time.perf_counter() - t0:.2f} s")
    for label, diagram in (("built per hypothesis", None), ("built once, reused", reused)):
        print(f"\n{label}\nsegment  iterations  sim s  wall s (build + simulate)  real-time"
              "  max GLI")
        walls = []
        for p in free:
            r = run_grasp(diagram, 0, p.segment)
            walls.append(r.wall_time)
            print(f"{p.segment:7d}  {r.controller_iterations:10d}  {r.sim_time:5.1f}  "
                  f"{r.wall_time:6.2f} ({r.timings['build']:.2f} + "
                  f"{r.timings['simulate']:.2f})      "
                  f"{r.sim_time / r.wall_time:5.2f}  {r.max_linking:7.2f}", flush=True)
        print(f"median wall per hypothesis: {sorted(walls)[len(walls) // 2]:.2f} s")


if __name__ == "__main__":
    main()
