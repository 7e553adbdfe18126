"""Cost and verdicts of the early-verdict protocols (evaluation.tester) against the reference.

For every hypothesis of the five objects (or --per-object N of each, evenly spaced): the
grasp is simulated, then validated four ways, all on the one grasp tester:

- reference cage test: ``GraspTester.cage_test`` (4 ms, every perturbation to its horizon,
  with and without friction), the test ``--cage`` runs; its frictionless verdict is the one
  the benchmark's cage protocol reproduces;
- fast cage protocol: the shared diagram, 4 ms, early verdicts, stop at the first failure
  (and, for the record, the same at 8 ms, which changed verdicts and is not used);
- DexGraspBench in full: 4 ms, every direction for its whole 2 s;
- DexGraspBench fast: 4 ms, early verdicts, stop at the first failure.

Prints the confusion tables (fast against reference) and the median wall time per
hypothesis of both fast validations together, each process on one core.

    python benchmarks/validation_speed.py [--per-object N] [--workers 2] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import logging
import multiprocessing as mp
import time

import numpy as np

OBJECTS = ("cup", "toy", "scissors", "double_torus", "chair")
_STATE: dict = {}


def _plan(name: str, per_object: int | None):
    from drake_holegrasp.config import override
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.procedure1 import Procedure1Config, plan_procedure1

    src = resolve_input(name, 2100, 0.003, 0, scale=1.0)
    config = override(Procedure1Config(), max_hypotheses=per_object)
    plan = plan_procedure1(src.points, config, name)
    return src, plan


def _one(job) -> dict:
    from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
    from drake_holegrasp.diagrams.grasp_run import run_grasp
    from drake_holegrasp.evaluation.protocols import (
        TEST_TIME_STEP,
        cage_protocol,
        dexgraspbench_protocol,
    )
    from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp

    logging.getLogger("drake").setLevel(logging.WARNING)
    name, index, per_object = job
    if _STATE.get("name") != name:
        src, plan = _plan(name, per_object)
        fast = GraspTester(src.mesh)
        _STATE.clear()
        _STATE.update(name=name, src=src, plan=plan,
                      diagram=build_grasp_diagram(src.points, src.mesh, loops=plan.loops),
                      fast=fast, full=GraspTester(src.mesh, time_step=TEST_TIME_STEP),
                      fast8=GraspTester(src.mesh, time_step=0.008),
                      cage=cage_protocol(fast.mass), dex=dexgraspbench_protocol(),
                      cage_short=cage_protocol(fast.mass))
    s = _STATE
    loop, segment, approach = s["plan"].tasks[index]
    grasp = run_grasp(s["diagram"], loop, segment, approach=approach)
    held = HeldGrasp.of(grasp, s["plan"].loops.loops[loop].points)
    t0 = time.perf_counter()
    reference = s["full"].cage_test(held)
    t1 = time.perf_counter()
    fast = s["fast"].run_all((s["cage"], s["dex"]), held)
    t2 = time.perf_counter()
    short = s["fast8"].run(s["cage_short"], held)
    full_dex = s["full"].run(s["dex"], held, early=False, stop_at_failure=False)
    return {"object": name, "task": index, "gli": grasp.max_linking,
            "reference_cage": reference.caged_without_friction,
            "reference_friction": reference.caged_with_friction,
            "reference_s": t1 - t0,
            "fast_cage": fast["cage"].held, "fast_dex": fast["dexgraspbench"].held,
            "fast_s": t2 - t1, "fast_cage_s": fast["cage"].wall_time,
            "fast_dex_s": fast["dexgraspbench"].wall_time,
            "fast_simulated_s": fast["cage"].simulated_time
            + fast["dexgraspbench"].simulated_time,
            "full_dex": full_dex.held, "full_dex_s": full_dex.wall_time,
            "short_cage": short.held, "short_cage_s": short.wall_time}


def confusion(fast: list[bool], reference: list[bool]) -> dict:
    """Counts of (reference, fast) verdict pairs and the agreement share."""
    pairs = list(zip(reference, fast))
    table = {f"{'held' if r else 'failed'} -> {'held' if f else 'failed'}":
             pairs.count((r, f)) for r in (True, False) for f in (True, False)}
    table["agreement"] = float(np.mean([r == f for r, f in pairs])) if pairs else None
    return table


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-object", type=int, default=None)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--objects", nargs="+", default=list(OBJECTS))
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    jobs = []
    for name in args.objects:
        _, plan = _plan(name, args.per_object)
        jobs += [(name, k, args.per_object) for k in range(len(plan.tasks))]
    print(f"{len(jobs)} hypotheses on {len(args.objects)} objects, {args.workers} processes",
          flush=True)
    rows = []
    with mp.get_context("fork").Pool(args.workers, maxtasksperchild=None) as pool:
        for k, row in enumerate(pool.imap(_one, jobs)):
            rows.append(row)
            if (k + 1) % 10 == 0 or k + 1 == len(jobs):
                fast = np.median([r["fast_s"] for r in rows])
                ref = np.median([r["reference_s"] for r in rows])
                print(f"  {k + 1}/{len(jobs)}: median fast {fast:.2f} s, reference {ref:.2f} s",
                      flush=True)
    cage = confusion([r["fast_cage"] for r in rows], [r["reference_cage"] for r in rows])
    dex = confusion([r["fast_dex"] for r in rows], [r["full_dex"] for r in rows])
    short = confusion([r["short_cage"] for r in rows], [r["reference_cage"] for r in rows])
    times = {k: float(np.median([r[k] for r in rows])) for k in
             ("fast_s", "fast_cage_s", "fast_dex_s", "reference_s", "full_dex_s",
              "short_cage_s")}
    print("\nfrictionless cage: reference (4 ms, full horizons) -> fast protocol")
    print("  " + ", ".join(f"{k}: {v}" for k, v in cage.items()))
    print("frictionless cage: reference -> the fast protocol at 8 ms (not the default)")
    print("  " + ", ".join(f"{k}: {v}" for k, v in short.items()))
    print("DexGraspBench: full (4 ms, 2 s each, every direction) -> fast")
    print("  " + ", ".join(f"{k}: {v}" for k, v in dex.items()))
    print("median wall time per hypothesis (s): " + ", ".join(f"{k} {v:.2f}"
                                                             for k, v in times.items()))
    print(f"p90 fast: {np.percentile([r['fast_s'] for r in rows], 90):.2f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"cage": cage, "cage_8ms": short, "dexgraspbench": dex,
                       "median_s": times, "rows": rows}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
