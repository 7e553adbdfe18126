"""Grasps from a table, picked (issue 37): each object rests on a table under its lowest point
(z up, as its file has it); Procedure 1 plans with the table (start poses whose hand reaches
below it are rejected), simulates with it, ranks as always (escape load, then GLI) and runs
the pick test (lift 20 cm, hold 2 s, shake; the object may move 2 cm in the hand) on every
final grasp. Prints per object how many hypotheses the table removes, whether the
best-ranked grasp is picked and whether any is, and the shares over each set.

Sets: the paper's five stand-ins, the six third-party objects, the caging benchmark's 31.

    python benchmarks/pick.py [--max-hypotheses 8] [--workers 2] [--sets five third-party
        benchmark] [--out DIR] [--json OUT] [--report DIR]
"""

from __future__ import annotations

import argparse
import json
import logging
import tempfile
import time
from pathlib import Path

import numpy as np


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


def failure_mode(row: dict, folder: Path) -> str:
    """Why an object's best-ranked grasp was not picked, from its run folder: nothing was
    simulated, no grasp links its loop, or a linked grasp did not carry the object; and
    whether the best grasp's loop lies flat on the table (its plane's normal within 37 deg
    of vertical: fingers would have to pass under it)."""
    if row.get("error"):
        return "not run"
    if row["best_picked"]:
        return "picked"
    doc = json.loads((folder / "hypotheses.json").read_text())
    sims = [h for h in doc["hypotheses"] if h.get("max_linking") is not None]
    if not sims:
        return "nothing simulated"
    best = next(h for h in sims if h["key"] == row["best_key"])
    points = np.asarray(next(lp["points"] for lp in doc["loops"] if lp["loop"] == best["loop"]))
    normal = np.linalg.svd(points - points.mean(axis=0))[2][-1]
    flat = " (loop flat on the table)" if abs(normal[2]) > 0.8 else ""
    if not any(h["max_linking"] >= 0.75 for h in sims):
        return "no grasp links its loop" + flat
    return "linked, not carried" + flat


def write_report(rows: list[dict], out: Path, path: Path) -> None:
    """report.md: the table per object, the shares per set and the failure modes, with the
    versions the runs were made with (the first run folder's)."""
    from drake_holegrasp.provenance import provenance_line

    first = next((out / r["set"] / r["object"] / "hypotheses.json" for r in rows
                  if not r.get("error")), None)
    prov = json.loads(first.read_text())["provenance"] if first else None
    lines = ["# Grasps from a table, picked", "",
             "Each object on a table under its lowest point (z up, as its file has it); "
             "Procedure 1 with the table (8 hypotheses per object, evenly spaced, ranked by "
             "escape load then GLI) and the pick test on every final grasp "
             "(`python benchmarks/pick.py`).", "", provenance_line(prov), "",
             "| set | object | to try, floating | on the table | rejected below it | "
             "simulated | best-ranked picked | picked | why not |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mode = failure_mode(r, out / r["set"] / r["object"])
        r["mode"] = mode
        if r.get("error"):
            lines.append(f"| {r['set']} | {r['object']} | | | | | | | {r['error']} |")
            continue
        lines.append(f"| {r['set']} | {r['object']} | {r['tasks_floating']} | "
                     f"{r['tasks_on_table']} | {r['rejected_below_table']} | {r['simulated']} | "
                     f"{'yes' if r['best_picked'] else 'no'} | {r['picked']} | "
                     f"{'' if mode == 'picked' else mode} |")
    lines += ["", "| set | best-ranked grasp picked | hypotheses to try, floating -> on the "
              "table | start poses rejected below the table (paper's and turned) |",
              "|---|---|---|---|"]
    for group in dict.fromkeys(r["set"] for r in rows):
        done = [r for r in rows if r["set"] == group and not r.get("error")]
        lines.append(f"| {group} | {sum(r['best_picked'] for r in done)} of {len(done)} | "
                     f"{sum(r['tasks_floating'] for r in done)} -> "
                     f"{sum(r['tasks_on_table'] for r in done)} | "
                     f"{sum(r['rejected_below_table'] for r in done)} |")
    modes: dict[str, int] = {}
    for r in rows:
        modes[r["mode"]] = modes.get(r["mode"], 0) + 1
    lines += ["", "Outcomes over every object: " + "; ".join(
        f"{k} {v}" for k, v in sorted(modes.items(), key=lambda kv: -kv[1])) + ".", ""]
    path.write_text("\n".join(lines))


def main() -> None:
    from drake_holegrasp.runs.executors import make_executor

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-hypotheses", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--sets", nargs="+", default=["five", "third-party", "benchmark"])
    parser.add_argument("--out", type=Path, help="run folders (default: a temporary one)")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--report", type=Path, help="write report.md and rows.json here")
    parser.add_argument("--from-json", type=Path,
                        help="only write the report, from an earlier run's --json and --out")
    args = parser.parse_args()
    if args.from_json:
        rows = json.loads(args.from_json.read_text())
        args.report.mkdir(parents=True, exist_ok=True)
        write_report(rows, args.out, args.report / "report.md")
        (args.report / "rows.json").write_text(json.dumps(rows, indent=1))
        return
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
              f"{len(done)} objects, any grasp on {sum(r['any_picked'] for r in done)}; "
              f"hypotheses to try {sum(r['tasks_floating'] for r in done)} floating, "
              f"{sum(r['tasks_on_table'] for r in done)} on the table")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    if args.report:
        args.report.mkdir(parents=True, exist_ok=True)
        write_report(rows, out, args.report / "report.md")
        (args.report / "rows.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
