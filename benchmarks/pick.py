"""Grasps from a table, picked (issue 37): each object rests on a table under its lowest point
(z up, as its file has it); Procedure 1 plans with the table (start poses whose hand reaches
below it are rejected), simulates with it, ranks as always (escape load, then GLI) and runs
the pick test (lift 20 cm, hold 2 s, shake; the object may move 2 cm in the hand) on every
final grasp. Prints per object how many hypotheses the table removes, whether the
best-ranked grasp is picked and whether any is, and the shares over each set.

Sets: the paper's five stand-ins, the six third-party objects, the caging benchmark's 31.

    python benchmarks/pick.py [--max-hypotheses 8] [--workers 2] [--sets five third-party
        benchmark] [--out DIR] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import logging
import tempfile
import time
from pathlib import Path


def _objects(sets: list[str]):
    """(set, name, mesh, cloud, mass or None) of every object, sampled as their experiments
    sample them (2100 points, 0.3 cm noise, seed 0)."""
    from drake_holegrasp.objects import BUILTIN_OBJECTS, THIRD_PARTY_OBJECTS, resolve_input
    from drake_holegrasp.objects.caging_set import benchmark_objects, load_benchmark_mesh
    from drake_holegrasp.objects.sampling import DEFAULT_POINTS, PAPER_NOISE, sample_surface

    five = ("cup", "toy", "scissors", "double_torus", "chair")
    if "five" in sets:
        for name in five:
            assert name in BUILTIN_OBJECTS
            src = resolve_input(name, DEFAULT_POINTS, PAPER_NOISE, 0)
            yield "five", name, src.mesh, src.points, None
    if "third-party" in sets:
        for name in sorted(THIRD_PARTY_OBJECTS):
            src = resolve_input(name, DEFAULT_POINTS, PAPER_NOISE, 0)
            yield "third-party", name, src.mesh, src.points, src.mass
    if "benchmark" in sets:
        for obj in benchmark_objects():
            mesh = load_benchmark_mesh(obj)
            yield "benchmark", obj.name, mesh, sample_surface(mesh, DEFAULT_POINTS,
                                                              PAPER_NOISE, 0), None


def run_object(name, mesh, cloud, mass, out: Path, executor, max_hypotheses: int) -> dict:
    from drake_holegrasp.config import override, table_under
    from drake_holegrasp.evaluation.ranking import ranked
    from drake_holegrasp.procedure1 import Procedure1Config, plan_procedure1, run_planned

    table = table_under(mesh.vertices)
    base = override(Procedure1Config(), max_hypotheses=max_hypotheses, object_mass=mass)
    floating = plan_procedure1(cloud, override(base, max_hypotheses=None), name)
    config = override(base, table=table, pick=True)
    plan = plan_procedure1(cloud, config, name)
    on_table = plan_procedure1(cloud, override(config, max_hypotheses=None), name)
    below = sum(1 for r in on_table.records if r.reason and "below the table" in r.reason)
    t0 = time.perf_counter()
    result = run_planned(plan, cloud, mesh, out / name, config=config, executor=executor,
                         progress=False, label=name)
    sims = ranked(result.simulated)
    picked = [r.held("pick") for r in sims]
    return {"object": name, "table": table, "tasks_floating": len(floating.tasks),
            "tasks_on_table": len(on_table.tasks), "rejected_below_table": below,
            "simulated": len(sims), "best_picked": bool(picked and picked[0]),
            "any_picked": any(picked), "picked": sum(picked),
            "best_escape_load_g": sims[0].load_g if sims else None,
            "best_key": sims[0].key if sims else None, "wall_s": time.perf_counter() - t0}


def main() -> None:
    from drake_holegrasp.runs.executors import make_executor

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-hypotheses", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--sets", nargs="+", default=["five", "third-party", "benchmark"])
    parser.add_argument("--out", type=Path, help="run folders (default: a temporary one)")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    logging.getLogger("drake").setLevel(logging.WARNING)
    out = args.out or Path(tempfile.mkdtemp(prefix="pick_"))
    rows = []
    print(f"{'set':12s} {'object':28s} tasks floating -> on table (below it)  simulated  "
          "best picked  any  picked")
    executor = make_executor(args.workers)
    try:
        for group, name, mesh, cloud, mass in _objects(args.sets):
            try:
                row = {"set": group, **run_object(name, mesh, cloud, mass, out / group,
                                                  executor, args.max_hypotheses)}
            except Exception as exc:  # noqa: BLE001  (reported, the sweep goes on)
                row = {"set": group, "object": name, "error": str(exc).splitlines()[0]}
                print(f"{group:12s} {name:28s} not run: {row['error']}", flush=True)
                rows.append(row)
                continue
            rows.append(row)
            print(f"{group:12s} {name:28s} {row['tasks_floating']:5d} -> "
                  f"{row['tasks_on_table']:3d} ({row['rejected_below_table']:3d})"
                  f"{'':12s}{row['simulated']:4d}  {'yes' if row['best_picked'] else 'no':>9s}"
                  f"  {'yes' if row['any_picked'] else 'no':>4s}  {row['picked']:4d}",
                  flush=True)
    finally:
        executor.close()
    for group in dict.fromkeys(r["set"] for r in rows):
        done = [r for r in rows if r["set"] == group and "error" not in r]
        if not done:
            continue
        print(f"{group}: best-ranked grasp picked on {sum(r['best_picked'] for r in done)} of "
              f"{len(done)} objects, any grasp on {sum(r['any_picked'] for r in done)}; the "
              f"table removes {sum(r['rejected_below_table'] for r in done)} of "
              f"{sum(r['tasks_floating'] for r in done)} hypotheses")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
