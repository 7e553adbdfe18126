"""Time to the first grasp that holds, per benchmark object, and what the order of the
hypotheses does to it, from the committed records.

For each object of a benchmark folder (default ``results/benchmark``) the hypotheses are
planned again, as the run planned them, and their records read back. A hypothesis costs
what a default Procedure 1 run spends on it: the grasp (every finish tried) and its escape
load; the benchmark's own validations are not counted (a user's run does not make them).
A grasp *holds* when the benchmark's frictionless cage protocol held it. Walking the
hypotheses in an order, the time to the first that holds is the cost of every hypothesis up
to and including it, serially on one core (the run's workers share that work); the wall
figure includes the plan.

Orders (free before any simulation, except the last):
- ``plan``: the order a run takes today (loop by loop, segment by segment);
- ``clearance``: the freest approach first (the clearance the obstruction test measures);
- ``longest``: the longest loop first (the widest, most persistent holes first);
- ``random``: the mean over 20 shuffles (seeded), the baseline an order must beat;
- ``oracle``: the first grasp that holds first, the floor no order goes under.

Both simulated seconds (deterministic) and the recorded wall seconds are printed.

Measured (2026-12-19, the committed benchmark): medians over the 16 objects with a holding
grasp, simulated / wall s: plan 15.9 / 4.4, clearance 15.8 / 4.2, longest 10.2 / 3.5, random
15.3 / 4.1, oracle 6.2 / 2.2. The longest-loop order is not made the default. On the five
objects' committed records (cage test) it takes the chair from 41.7 to 113.5 s and the
scissors from 6.0 to 14.1 s to their first caged grasp; on the third-party set it halves only
pybullet's torus (157.5 to 73.8 s). So it helps on one set and hurts on another.

    python benchmarks/first_hold.py [--folder results/benchmark] [--objects NAME ...]
"""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path

import numpy as np

from drake_holegrasp.config import config_from_dict
from drake_holegrasp.grasping.distance import delaunay_surface
from drake_holegrasp.hand.planning import plan_loop_segments
from drake_holegrasp.objects.caging_set import benchmark_objects, load_benchmark_mesh
from drake_holegrasp.objects.sampling import DEFAULT_POINTS, PAPER_NOISE, sample_surface
from drake_holegrasp.procedure1 import Procedure1Config, plan_procedure1
from drake_holegrasp.runs.store import read_records

SHUFFLES = 20


def time_to_first(order: list[int], holds: np.ndarray, cost: np.ndarray) -> float | None:
    """Summed cost up to and including the first hypothesis in ``order`` that holds."""
    spent = 0.0
    for i in order:
        spent += cost[i]
        if holds[i]:
            return spent
    return None


def clearances(points, config: Procedure1Config, plan) -> dict[tuple[int, int], float]:
    """The approach clearance of every planned (loop, segment), as the plan measured it."""
    planning = config.grasp.planning
    vertices, surface = delaunay_surface(points, plan.loops.max_edge)
    out = {}
    for loop in sorted({t[0] for t in plan.tasks}):
        for p in plan_loop_segments(points, plan.loops, loop, (vertices, surface),
                                    clearance=planning.clearance, standoff=planning.standoff,
                                    footprint=planning.footprint,
                                    params=config.grasp.controller,
                                    approach_fallback=planning.approach_fallback,
                                    approach_search=planning.approach_search):
            out[(loop, p.segment)] = p.clearance
    return out


def object_figures(obj, folder: Path, config: Procedure1Config) -> dict | None:
    """The time to the first holding grasp under each order, for one object."""
    path = folder / obj.name / "hypotheses.jsonl"
    if not path.exists():
        return None
    records = {r.key: r for r in read_records(path)}
    points = sample_surface(load_benchmark_mesh(obj), DEFAULT_POINTS, PAPER_NOISE, 0)
    plan = plan_procedure1(points, config, obj.name)
    keys = [f"L{loop:02d}S{segment:03d}" for loop, segment, _ in plan.tasks]
    runs = [records.get(k) for k in keys]
    if not runs or any(r is None or not r.simulated or not r.validation for r in runs):
        return None
    holds = np.array([r.held("cage") for r in runs])
    sim, wall = (np.array(c) for c in zip(*(r.run_cost() for r in runs)))
    free = clearances(points, config, plan)
    orders = {"plan": list(range(len(runs))),
              "clearance": sorted(range(len(runs)),
                                  key=lambda i: -free[plan.tasks[i][:2]]),
              "longest": sorted(range(len(runs)),
                                key=lambda i: (-plan.loops.loops[plan.tasks[i][0]].length, i)),
              "oracle": (sorted(range(len(runs)), key=lambda i: (not holds[i], sim[i]))
                         if holds.any() else list(range(len(runs))))}
    rng = np.random.default_rng(0)
    shuffles = [list(rng.permutation(len(runs))) for _ in range(SHUFFLES)]
    out = {"hypotheses": len(runs), "holding": int(holds.sum()), "plan_s": plan.plan_time}
    for name, cost, start in (("sim", sim, 0.0), ("wall", wall, plan.plan_time)):
        for order_name, order in orders.items():
            t = time_to_first(order, holds, cost)
            out[f"{order_name}_{name}"] = None if t is None else t + start
        shuffled = [time_to_first(o, holds, cost) for o in shuffles]
        out[f"random_{name}"] = (None if None in shuffled
                                 else float(np.mean(shuffled)) + start)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folder", type=Path, default=Path("results/benchmark"))
    parser.add_argument("--objects", nargs="*")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    logging.disable(logging.WARNING)
    # the settings the benchmark ran with (its hypotheses per object among them)
    doc = json.loads((args.folder / "summary.json").read_text())
    config = config_from_dict(doc["config"], Procedure1Config)
    rows = {}
    for obj in benchmark_objects():
        if args.objects and obj.name not in args.objects:
            continue
        fig = object_figures(obj, args.folder, config)
        if fig is None:
            continue
        rows[obj.name] = fig
        cells = "  ".join(f"{o} {_s(fig[f'{o}_sim'])}/{_s(fig[f'{o}_wall'])}"
                          for o in ("plan", "clearance", "longest", "random", "oracle"))
        print(f"{obj.name:<22} {fig['holding']:>2}/{fig['hypotheses']:<2} hold  "
              f"(simulated s / wall s)  {cells}", flush=True)
    held = [r for r in rows.values() if r["holding"]]
    print(f"\n{len(held)} of {len(rows)} objects have a grasp that holds; median over them "
          "(simulated s / wall s, one core, the wall including the plan):")
    for order in ("plan", "clearance", "longest", "random", "oracle"):
        sim = float(np.median([r[f"{order}_sim"] for r in held]))
        wall = float(np.median([r[f"{order}_wall"] for r in held]))
        print(f"  {order:<10} {sim:7.1f} / {wall:7.1f}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


def _s(x) -> str:
    return "-" if x is None else f"{x:.1f}"


if __name__ == "__main__":
    main()
