"""Benchmark: the measurements behind the controller and auto-grasp settings.

Runs the same evenly spaced sample of unobstructed hypotheses on built-in and
third-party objects under several settings (the chosen defaults, and one
change each), and prints per setting and object the share of grasps with
max GLI >= 0.75 and the median wall time per hypothesis.

    python benchmarks/tuning.py [--per-object 6] [--workers 2]
"""

from __future__ import annotations

import argparse
import logging
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np

from drake_holegrasp.config import AutoGraspParams, GraspConfig, override
from drake_holegrasp.grasping.task_map import ControllerParams
from drake_holegrasp.objects import resolve_input

OBJECTS = ("chair", "scissors", "double_torus", "toy", "cup", "mug_pybullet", "hoop_metaworld")
CHOSEN = GraspConfig()
_FAST_STEPS = replace(ControllerParams(), max_translation=0.008, max_rotation=0.04,
                      max_joint=0.06)
VARIANTS = {
    "chosen (pre-shape 45 deg, 10 ms / 5 ms, fast auto-grasp)": CHOSEN,
    "8 ms plant (the default until 2026-12-15)": override(CHOSEN, time_step=0.008),
    "auto-grasp 5 ms, motors 4 ms (until 2026-12-14)": replace(
        CHOSEN, motor_period=0.004, auto_grasp=replace(AutoGraspParams(), period=0.005)),
    "4 ms plant (the default until 2026-12)": override(CHOSEN, time_step=0.004),
    "pre-shape 30 deg": replace(CHOSEN, controller=replace(
        ControllerParams(), preshape_fingers=float(np.deg2rad(30)))),
    "2 ms plant / 10 ms control, slow auto-grasp": replace(
        CHOSEN, time_step=0.002, control_period=0.01,
        auto_grasp=AutoGraspParams(approach_speed=0.05, close_speed=1.2)),
    "10 ms control, clamps x2": override(CHOSEN, control_period=0.01, controller=_FAST_STEPS),
    "stop window 100 iterations": replace(CHOSEN, controller=replace(ControllerParams(),
                                                                     window=100)),
}


def _sample(name: str, per_object: int):
    from drake_holegrasp.grasping.distance import delaunay_surface
    from drake_holegrasp.hand.planning import plan_loop_segments
    from drake_holegrasp.topology import compute_loop_set

    src = resolve_input(name, 2100, 0.003, 0)
    loops = compute_loop_set(src.points)
    surface = delaunay_surface(src.points)
    plans = [p for k in range(len(loops.loops))
             for p in plan_loop_segments(src.points, loops, k, surface) if not p.obstructed]
    idx = np.unique(np.linspace(0, len(plans) - 1, per_object).round().astype(int))
    return [(plans[i].loop, plans[i].segment) for i in idx]


def _run(task):
    variant, name, loop, segment = task
    logging.getLogger("drake").setLevel(logging.WARNING)
    from drake_holegrasp.diagrams.grasp_run import grasp_object
    from drake_holegrasp.grasping.distance import object_distance
    from drake_holegrasp.topology import compute_loop_set

    src = resolve_input(name, 2100, 0.003, 0)
    object_distance(src.mesh)  # built once per object and process, not timed per hypothesis
    loops = compute_loop_set(src.points)
    t0 = time.perf_counter()
    r = grasp_object(src.points, src.mesh, loop, segment, loops=loops, config=VARIANTS[variant])
    return variant, name, r.max_linking, time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-object", type=int, default=6)
    parser.add_argument("--variants", nargs="*", default=None,
                        help="run only the variants whose names start with these")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    chosen = [v for v in VARIANTS
              if args.variants is None or any(v.startswith(p) for p in args.variants)]
    tasks = [(v, name, loop, seg) for name in OBJECTS
             for loop, seg in _sample(name, args.per_object) for v in chosen]
    results: dict = {}
    with ProcessPoolExecutor(args.workers) as pool:
        for variant, name, gli, wall in pool.map(_run, tasks):
            results.setdefault((variant, name), []).append((gli, wall))
    print(f"{args.per_object} hypotheses per object, {args.workers} processes; "
          "GLI >= 0.75 share / median wall s per hypothesis")
    print(f"{'setting':<56}" + "".join(f"{n:>18}" for n in OBJECTS))
    for variant in chosen:
        cells = []
        for name in OBJECTS:
            rows = np.array(results[(variant, name)])
            share, wall = 100 * (rows[:, 0] >= 0.75).mean(), np.median(rows[:, 1])
            cells.append(f"{share:4.0f} % {wall:5.1f} s")
        print(f"{variant:<56}" + "".join(f"{c:>18}" for c in cells))


if __name__ == "__main__":
    main()
