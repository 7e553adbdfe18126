"""Is topology worth it? The topological controller beside two baselines a user would
try instead, on the same objects and hypotheses, scored by the same linking and cage test.

- ``topological``: ours (the paper's controller with task weights), then auto-grasp.
- ``approach-and-close``: the same start pose, open flat hand, no controller: straight
  along the palm normal to the segment's midpoint until contact, then the auto-grasp.
- ``sampled-power``: GraspIt!-style power grasps: per hypothesis one approach direction
  sampled over the hemisphere outside the surface point nearest the midpoint (seeded),
  the open flat hand, then the same approach and auto-grasp. As many attempts per
  object as the topological controller has hypotheses.

Every figure in the report is read back from the result files.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..config import AutoGraspParams
from ..grasping.task_map import ControllerParams
from ..objects import THIRD_PARTY_OBJECTS, load_third_party, make_object, sample_surface
from ..objects.cache import write_atomically
from ..provenance import provenance, provenance_line
from .ablation import read_ablation
from .procedure1 import Procedure1Config, run_procedure1
from .reporting import box_plot, fmt

BUILTIN_SET = ("chair", "scissors", "double_torus", "toy", "cup")
METHODS = ("topological", "approach-and-close", "sampled-power")


def method_configs(max_hypotheses: int | None, cage: bool,
                   seed: int = 0) -> dict[str, Procedure1Config]:
    """The three methods' Procedure 1 settings."""
    base = Procedure1Config(max_hypotheses=max_hypotheses, cage=cage)
    # No controller iterations: converged at once; the open flat hand; an approach long
    # enough to reach the target from the start pose.
    direct = replace(ControllerParams(), max_iterations=0, preshape_fingers=0.0)
    reach = replace(AutoGraspParams(), max_travel=base.standoff + 0.1)
    approach = replace(base, controller=direct, auto_grasp=reach)
    return {"topological": base, "approach-and-close": approach,
            "sampled-power": replace(approach, start_mode="sampled", start_seed=seed)}


def baselines_experiment(out: str | Path, objects=BUILTIN_SET + tuple(THIRD_PARTY_OBJECTS),
                         max_hypotheses: int | None = 10, cage: bool = True, workers: int = 2,
                         points: int = 2100, noise: float = 0.003, seed: int = 0) -> Path:
    """Run the three methods on ``objects``; writes ``<method>/<object>/``, box plots,
    ``baselines.json`` and ``report.md``. Returns the report's path."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    configs = method_configs(max_hypotheses, cage, seed)
    for name in objects:
        mesh = load_third_party(name) if name in THIRD_PARTY_OBJECTS else make_object(name)
        pts = sample_surface(mesh, points, noise, seed)
        for method, config in configs.items():
            run_procedure1(pts, mesh, out / method / name, config, workers=workers,
                           label=f"{method} {name}")
    table = read_baselines(out, objects)
    write_atomically(out / "baselines.json", json.dumps({**table, "provenance": provenance()},
                                                   indent=1))
    _plots(out, objects)
    lines = ["# Is topology worth it? Baselines on the same objects", "",
             f"{points} points, noise {noise} m, seed {seed}; "
             + (f"the same {max_hypotheses} evenly spaced hypotheses per object"
                if max_hypotheses else "every accepted hypothesis")
             + (", each cage-tested" if cage else "") + ". See "
             "`drake_holegrasp/experiments/baselines.py` for the methods.", "",
             provenance_line(), "",
             *baselines_table(table, objects), "", *conclusion(table, objects), "",
             "![max linking by method](gli_by_method.png)", ""]
    write_atomically(out / "report.md", "\n".join(lines) + "\n")
    return out / "report.md"


def read_baselines(out: Path, objects) -> dict:
    """Per method and object (and pooled): the figures and the failure breakdown, read
    from the result files."""
    table = read_ablation(out, METHODS, objects)
    for method in METHODS:
        for name in objects:
            if name in table[method]:
                table[method][name].update(failure_breakdown(Path(out) / method / name))
    return table


def baselines_table(table: dict, objects) -> list[str]:
    lines = ["| object | method | simulated | GLI >= 0.75 | GLI >= 1.0 | caged | "
             "median s / attempt |", "|---|---|---|---|---|---|---|"]
    for name in [*objects, "all"]:
        for method in METHODS:
            f = table[method].get(name)
            if f is None:
                continue
            lines.append(f"| {name} | {method} | {f['simulated']} | {fmt(f['share_075'], True)} "
                         f"| {fmt(f['share_100'], True)} | {fmt(f['cage_rate'], True)} "
                         f"| {fmt(f['median_wall'])} |")
    return lines


def cage_margin(table: dict, objects) -> tuple[float | None, list[tuple[str, float]]]:
    """(the topological cage rate minus the better baseline's, averaged over the objects,
    in points; per object that difference)."""
    per = []
    for name in objects:
        rates = {m: (table[m].get(name) or {}).get("cage_rate") for m in METHODS}
        if any(r is None for r in rates.values()):
            continue
        best = max(rates["approach-and-close"], rates["sampled-power"])
        per.append((name, 100 * (rates["topological"] - best)))
    return (float(np.mean([d for _, d in per])) if per else None), per


def conclusion(table: dict, objects) -> list[str]:
    margin, per = cage_margin(table, objects)
    if margin is None:
        return ["No object has cage results for all three methods."]
    ahead = [n for n, d in per if d > 0]
    level = [n for n, d in per if d == 0]
    behind = [n for n, d in per if d < 0]
    lines = ["## What the numbers say", "",
             f"Averaged over {len(per)} objects, the topological controller's cage-confirmed "
             f"rate is {margin:+.0f} points against the better baseline on each object "
             "(our goal: +20).", "",
             f"- ahead on {len(ahead)}: {', '.join(ahead) or 'none'};",
             f"- level on {len(level)}: {', '.join(level) or 'none'};",
             f"- behind on {len(behind)}: {', '.join(behind) or 'none'}."]
    for name in ahead + behind:
        lines.append(f"  - {name}: " + "; ".join(
            f"{m}: caged {fmt(table[m][name]['cage_rate'], True)}, "
            f"{_why(table[m][name])}" for m in METHODS) + ".")
    return lines


def failure_breakdown(folder: Path) -> dict:
    """Why the attempts of one method on one object did not cage: the palm stopped more
    than 10 cm short of the target (blocked on the way), it reached the target without
    a linking of 1, or it linked but the object escaped the cage test."""
    from .reporting import BLOCKED_DISTANCE

    path = folder / "hypotheses.json"
    sims = [h for h in json.loads(path.read_text())["hypotheses"]
            if h.get("max_linking") is not None] if path.exists() else []
    out = {"blocked": 0, "reached_unlinked": 0, "linked_escaped": 0}
    for h in sims:
        if (h.get("cage") or {}).get("caged_without_friction"):
            continue
        if h.get("palm_to_target_m", 0.0) > BLOCKED_DISTANCE:
            out["blocked"] += 1
        elif h["max_linking"] < 1.0:
            out["reached_unlinked"] += 1
        else:
            out["linked_escaped"] += 1
    return out


def _why(f: dict) -> str:
    return (f"not caged: {f.get('blocked', 0)} blocked short of the target, "
            f"{f.get('reached_unlinked', 0)} reached it unlinked, "
            f"{f.get('linked_escaped', 0)} linked but escaped")


def _plots(out: Path, objects) -> None:
    labels, data = [], []
    for name in objects:
        for method in METHODS:
            path = out / method / name / "hypotheses.json"
            if not path.exists():
                continue
            gli = [h["max_linking"] for h in json.loads(path.read_text())["hypotheses"]
                   if h.get("max_linking") is not None]
            labels.append(f"{name[:8]}\n{method.split('-')[0][:5]}")
            data.append(gli)
    if data:
        box_plot(labels, data, out / "gli_by_method.png",
                 "Max linking per method (topo = ours, appro = approach-and-close, "
                 "sampl = sampled power grasps)", "object / method")
