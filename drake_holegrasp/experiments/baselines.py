"""Is topology worth it? Our pipeline beside its own variants and the baselines a user
would try instead, on the same objects and hypotheses, scored by the same linking, escape
load and cage test.

- ``ours``: the default Procedure 1: the topological controller then auto-grasp, and the
  straight approach-and-close from the same start when that grasp does not hold the
  escape test's full load; the one with the higher escape load is kept.
- ``topological``: the controller (the paper's with task weights) then auto-grasp alone.
- ``paper``: the paper's plain J^T controller then auto-grasp alone (``--controller paper``).
- ``approach-and-close``: the same start pose, open flat hand, no controller: straight
  along the palm normal to the segment's midpoint until contact, then the auto-grasp.
- ``sampled-power``: per hypothesis one approach direction sampled over the hemisphere
  outside the surface point nearest the midpoint (seeded), the open flat hand, then the
  same approach and auto-grasp: one draw, no search (the no-search row).
- ``graspit``: GraspIt!-style search (experiments.graspit): sampled approaches and
  pre-shapes over the whole object until ours' simulated time on it is spent, each
  scored by the epsilon quality at friction 0.6; the best-scored grasp is its answer.

Every figure in the report is read back from the result files.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..config import load_config, override
from ..evaluation.ranking import hold_rank, ranked
from ..evaluation.records import HypothesisRecord
from ..evaluation.results import CageTest
from ..objects import THIRD_PARTY_OBJECTS, load_third_party, make_object, sample_surface
from ..objects.cache import write_atomically
from ..objects.sampling import DEFAULT_POINTS, PAPER_NOISE, SamplingParams
from ..procedure1 import Procedure1Config, run_procedure1
from ..procedure1.config import PAPER_STEPS_ONLY
from ..provenance import provenance, provenance_line
from ..reports.escape_analysis import escape_lines, escaped_grasps
from ..reports.report import box_plot, fmt, roc_plot
from ..reports.statistics import auroc, lexicographic_scores, wilson_interval
from ..runs.store import read_records as read_run_records
from .ablation import read_ablation
from .graspit import run_graspit
from .methods import METHODS, PROCEDURE_METHODS, SCENARIOS

BUILTIN_SET = ("chair", "scissors", "double_torus", "toy", "cup")


def method_configs(max_hypotheses: int | None, cage: bool, seed: int = 0,
                   sampling: SamplingParams | None = None, *,
                   base: Procedure1Config | None = None) -> dict[str, Procedure1Config]:
    """The Procedure 1 methods' settings (each scored, so all can be ranked) on the clouds:
    the named scenarios of :data:`~.methods.SCENARIOS`, applied to ``base`` (None: the
    defaults) with these hypotheses, cage test and sampling; the sampled starts use
    ``seed``."""
    defaults = override(base or Procedure1Config(), max_hypotheses=max_hypotheses, cage=cage,
                       sampling=sampling or SamplingParams(), **PAPER_STEPS_ONLY)
    configs = {m: load_config(SCENARIOS, Procedure1Config, scenario_name=m, defaults=defaults)
               for m in PROCEDURE_METHODS}
    configs["sampled-power"] = override(configs["sampled-power"], start_seed=seed)
    return configs


def spent_simulated_time(records: list[dict]) -> float:
    """Simulated seconds a Procedure 1 run spent on its grasps and their escape loads."""
    return float(sum(r.spent_sim_time
                     + (r.escape_load.simulated_time if r.escape_load is not None else 0.0)
                     for r in records if r.simulated))


#: Hypotheses per object and method (evenly spaced), as the committed run has them.
BASELINE_HYPOTHESES = 10


def baselines_experiment(out: str | Path, *, objects=BUILTIN_SET + tuple(THIRD_PARTY_OBJECTS),
                         max_hypotheses: int | None = BASELINE_HYPOTHESES, cage: bool = True,
                         workers: int = 2, points: int = DEFAULT_POINTS,
                         noise: float = PAPER_NOISE, seed: int = 0, methods=METHODS,
                         base: Procedure1Config | None = None) -> Path:
    """Run ``methods`` on ``objects``; writes ``<method>/<object>/``, plots,
    ``baselines.json`` and ``report.md``. Returns the report's path.

    ``graspit`` gets ours' simulated time on each object as its budget, so ``ours`` runs
    whenever ``graspit`` is asked for. ``base``: the settings every method starts from."""
    unknown = sorted(set(methods) - set(METHODS))
    if unknown:
        raise ValueError(f"unknown method(s) {', '.join(unknown)}; the methods are "
                         f"{', '.join(METHODS)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    configs = method_configs(max_hypotheses, cage, seed, SamplingParams(points, noise, seed),
                             base=base)
    procedure = [m for m in PROCEDURE_METHODS
                 if m in methods or (m == "ours" and "graspit" in methods)]
    for name in objects:
        mesh = load_third_party(name) if name in THIRD_PARTY_OBJECTS else make_object(name)
        pts = sample_surface(mesh, points, noise, seed)
        results = {m: run_procedure1(pts, mesh, out / m / name, config=configs[m], workers=workers,
                                     label=f"{m} {name}") for m in procedure}
        if "graspit" in methods and results["ours"].loop_set is not None \
                and results["ours"].loop_set.loops:
            run_graspit(pts, mesh, results["ours"].loop_set,
                        spent_simulated_time(results["ours"].records), out=out / "graspit" / name,
                        config=configs["ours"].grasp, seed=seed, label=f"graspit {name}")
    shown = [m for m in METHODS if m in methods or (m == "ours" and "graspit" in methods)]
    simulated = [m for m in shown if m != "graspit"]
    records = read_records(out, objects, simulated)  # every result file read once
    table = read_baselines(out, objects, shown, records)
    write_atomically(out / "baselines.json", json.dumps({**table, "provenance": provenance()},
                                                   indent=1, allow_nan=False))
    _plots(out, objects, simulated, records)
    scores = score_comparison(out, objects, simulated, records)
    write_atomically(out / "scores.json", json.dumps(scores, indent=1, allow_nan=False))
    lines = ["# Is topology worth it? Variants and baselines on the same objects", "",
             f"{points} points, noise {noise} m, seed {seed}; "
             + (f"the same {max_hypotheses} evenly spaced hypotheses per object"
                if max_hypotheses else "every accepted hypothesis")
             + (", each cage-tested" if cage else "") + ". See "
             "`drake_holegrasp/experiments/baselines.py` for the methods. Cage rates with "
             "Wilson 95 % intervals.", "",
             provenance_line(), "",
             *baselines_table(table, objects, shown), "", *conclusion(table, objects, shown),
             "", *graspit_lines(table, objects), "", *score_lines(scores), "",
             *escape_lines(escaped_grasps(out, objects, [m for m in shown if m != "graspit"])),
             "", "![max linking by method](gli_by_method.png)", ""]
    write_atomically(out / "report.md", "\n".join(lines) + "\n")
    return out / "report.md"


def _records(out: Path, method: str, name: str) -> list[HypothesisRecord]:
    path = Path(out) / method / name / "hypotheses.json"
    if not path.exists():
        return []
    return [h for h in read_run_records(path) if h.simulated]


def read_records(out: Path, objects,
                 methods) -> dict[tuple[str, str], list[HypothesisRecord]]:
    """{(method, object): its simulated hypotheses' records}, each result file read once."""
    return {(m, n): _records(out, m, n) for m in methods for n in objects}


def read_baselines(out: Path, objects, methods=METHODS, records: dict | None = None) -> dict:
    """Per method and object (and pooled): the figures, the failure breakdown, the cage
    rate's Wilson interval and whether the top-ranked grasp holds, read from the result
    files (or ``records``, :func:`read_records`'s); ``graspit`` from its plans."""
    procedure = [m for m in methods if m != "graspit"]
    records = records if records is not None else read_records(out, objects, procedure)
    table = read_ablation(out, procedure, objects)
    for method in procedure:
        per_object = {n: records[(method, n)] for n in objects}
        per_object["all"] = [h for n in objects for h in per_object[n]]
        for name, sims in per_object.items():
            f = table[method].get(name)
            if f is None:
                continue
            caged = [bool(h.caged_without_friction) for h in sims if h.cage is not None]
            f["caged"], f["cage_tested"] = int(sum(caged)), len(caged)
            f["cage_interval"] = wilson_interval(int(sum(caged)), len(caged))
            f["simulated_time"] = spent_simulated_time(sims)
            if name != "all":
                f.update(failure_breakdown(sims))
                top = ranked(sims)[:1]
                f["top"] = top[0].key if top else None
                f["top_holds"] = bool(top and top[0].caged_without_friction)
        tops = [table[method][n]["top_holds"] for n in objects if n in table[method]]
        if "all" in table[method]:
            table[method]["all"]["top_holds"] = int(sum(tops))
            table[method]["all"]["objects"] = len(tops)
    if "graspit" in methods:
        table["graspit"] = read_graspit(out, objects)
    return table


def read_graspit(out: Path, objects) -> dict:
    """Per object: attempts, simulated time, the best grasp's epsilon, GLI and cage."""
    rows = {}
    for name in objects:
        path = Path(out) / "graspit" / name / "graspit.json"
        if not path.exists():
            continue
        doc = json.loads(path.read_text())
        judged = doc.get("judged") or {}
        scored = [a for a in doc["attempts"] if a.get("result")]
        rows[name] = {
            "attempts": len(doc["attempts"]), "simulated": len(scored),
            "budget": doc["budget"], "simulated_time": doc["simulated_time"],
            "force_closure": sum(a["epsilon"] > 0 for a in scored),
            "best_epsilon": judged.get("epsilon"), "best_linking": judged.get("max_linking"),
            "top_holds": bool(judged and CageTest.from_json(judged["cage"]).caged_without_friction),
            "wall_time": doc["wall_time"]}
    tops = [r["top_holds"] for r in rows.values()]
    rows["all"] = {"top_holds": int(sum(tops)), "objects": len(tops),
                   "attempts": sum(r["attempts"] for r in rows.values()),
                   "simulated_time": sum(r["simulated_time"] for r in rows.values())}
    return rows


def _pct_ci(f: dict) -> str:
    if not f.get("cage_tested"):
        return ""
    lo, hi = f["cage_interval"]
    return f"{fmt(f['cage_rate'], True)} [{100 * lo:.0f}, {100 * hi:.0f}]"


def baselines_table(table: dict, objects, methods=METHODS) -> list[str]:
    """The report's table: per object and pooled, each method's caged share and whether its top-
    ranked grasp holds."""
    lines = ["| object | method | simulated | GLI >= 1.0 | caged [95 % CI] | top-ranked holds "
             "| simulated s | median wall s / attempt |", "|---|---|---|---|---|---|---|---|"]
    for name in [*objects, "all"]:
        for method in methods:
            if method == "graspit":
                continue
            f = table[method].get(name)
            if f is None:
                continue
            top = (f"{f['top_holds']}/{f['objects']}" if name == "all"
                   else ("yes" if f["top_holds"] else "no"))
            lines.append(f"| {name} | {method} | {f['simulated']} | {fmt(f['share_100'], True)} "
                         f"| {_pct_ci(f)} | {top} | {f['simulated_time']:.0f} "
                         f"| {fmt(f['median_wall'])} |")
    return lines


def cage_margin(table: dict, objects, ours: str = "ours",
                against: str = "approach-and-close") -> tuple[float | None, list]:
    """(``ours``' pooled cage rate minus ``against``'s, in points; per object the
    difference)."""
    per = []
    for name in objects:
        a, b = ((table.get(m) or {}).get(name, {}).get("cage_rate") for m in (ours, against))
        if a is not None and b is not None:
            per.append((name, 100 * (a - b)))
    pooled = [(table.get(m) or {}).get("all", {}).get("cage_rate") for m in (ours, against)]
    if None in pooled:
        return None, per
    return 100 * (pooled[0] - pooled[1]), per


def conclusion(table: dict, objects, methods=METHODS) -> list[str]:
    """The report's conclusion, read from the pooled figures: which method cages most, and by how
    much."""
    if "ours" not in methods or "approach-and-close" not in methods:
        return []
    margin, per = cage_margin(table, objects)
    if margin is None:
        return ["No object has cage results for both ours and approach-and-close."]
    ahead = [n for n, d in per if d > 0]
    level = [n for n, d in per if d == 0]
    behind = [n for n, d in per if d < 0]
    a = table["ours"]["all"]
    lines = ["## What the numbers say", "",
             f"Pooled, ours cages {fmt(a['cage_rate'], True)} and approach-and-close "
             f"{fmt(table['approach-and-close']['all']['cage_rate'], True)}: {margin:+.0f} "
             "points (our goal: >= +10, and level or ahead on every object). Ours' "
             f"top-ranked grasp holds on {a['top_holds']} of {a['objects']} objects "
             "(goal: >= 95 %).", "",
             f"- ahead on {len(ahead)}: {', '.join(ahead) or 'none'};",
             f"- level on {len(level)}: {', '.join(level) or 'none'};",
             f"- behind on {len(behind)}: {', '.join(behind) or 'none'}."]
    shown = [m for m in methods if m != "graspit"]
    for name in ahead + behind:
        lines.append(f"  - {name}: " + "; ".join(
            f"{m}: caged {fmt(table[m][name]['cage_rate'], True)}, "
            f"{_why(table[m][name])}" for m in shown if name in table[m]) + ".")
    failing = [n for n in objects if n in table["ours"] and not table["ours"][n]["top_holds"]]
    if failing:
        lines.append(f"- ours' top-ranked grasp does not hold on: {', '.join(failing)}.")
    return lines


def graspit_lines(table: dict, objects) -> list[str]:
    """The GraspIt!-style baseline beside ours' top-ranked grasp, per object."""
    rows = table.get("graspit")
    if not rows or "ours" not in table:
        return []
    lines = ["## GraspIt!-style search at the same simulated time", "",
             "Sampled approaches and pre-shapes until ours' simulated time on the object "
             "is spent (grasps and escape-load tests), each scored by its epsilon quality at "
             "friction 0.6; its best-scored grasp is cage-tested by the same test.", "",
             "| object | budget s | attempts | force closure (epsilon > 0) | best epsilon | "
             "its GLI | it holds | ours' top-ranked holds |", "|---|---|---|---|---|---|---|---|"]
    ahead = behind = 0
    for name in objects:
        r, o = rows.get(name), table["ours"].get(name)
        if r is None or o is None:
            continue
        ahead += o["top_holds"] and not r["top_holds"]
        behind += r["top_holds"] and not o["top_holds"]
        lines.append(f"| {name} | {r['budget']:.0f} | {r['attempts']} | {r['force_closure']} "
                     f"| {fmt(r['best_epsilon'])} | {fmt(r['best_linking'])} "
                     f"| {'yes' if r['top_holds'] else 'no'} "
                     f"| {'yes' if o['top_holds'] else 'no'} |")
    a = rows["all"]
    lines += ["", f"GraspIt!-style's best grasp holds on {a['top_holds']} of {a['objects']} "
              f"objects, ours' top-ranked on {table['ours']['all']['top_holds']}; ours holds "
              f"where it does not on {ahead}, the reverse on {behind}."]
    return lines


def graded_scores(records: list[HypothesisRecord]) -> dict[str, np.ndarray]:
    """The scores compared against the cage test, each (n,) over ``records``: the ranking
    Procedure 1 uses (escape load, ties broken by GLI), the escape load alone, and GLI."""
    return {"escape load, then GLI": lexicographic_scores([hold_rank(r) for r in records]),
            "escape load": np.array([r.load_g for r in records]),
            "max GLI": np.array([r.max_linking for r in records])}


def score_comparison(out: Path, objects, methods, records: dict | None = None) -> dict:
    """The graded scores and epsilon against the frictionless cage test, over every
    cage-tested grasp of ``methods``, and over the linked ones (GLI >= 1): AUROC of each,
    and the ROC plot (``roc.png``). ``records``: :func:`read_records`'s (None reads them)."""
    from ..grasping.grasp_quality import grasp_epsilon, object_centre_and_radius

    by_method = records if records is not None else read_records(out, objects, methods)
    records, eps = [], []
    for name in objects:
        mesh = None
        for method in methods:
            for h in by_method[(method, name)]:
                if h.cage is None or h.escape_load is None:
                    continue
                if mesh is None:
                    mesh = (load_third_party(name) if name in THIRD_PARTY_OBJECTS
                            else make_object(name))
                    object_frame = object_centre_and_radius(mesh)
                eps.append(grasp_epsilon(mesh, h.contact_points or [],
                                         centre_and_radius=object_frame))
                records.append(h)
    caged = np.array([bool(h.caged_without_friction) for h in records], bool)
    linked = np.array([h.max_linking >= 1.0 for h in records], bool)
    scores = {**graded_scores(records), "epsilon (mu 0.6)": np.array(eps)} if records else {}
    doc = {"grasps": len(records), "caged": int(caged.sum()), "linked": int(linked.sum()),
           "linked_caged": int((caged & linked).sum()),
           "auroc": {k: auroc(v, caged) for k, v in scores.items()},
           "auroc_linked": {k: auroc(v[linked], caged[linked]) for k, v in scores.items()}}
    if records:
        roc_plot(scores, caged, Path(out) / "roc.png",
                 "Telling caged grasps: ROC against the frictionless cage test")
    return doc


def score_lines(doc: dict) -> list[str]:
    """The report's section on which score tells grasps that hold: each score's AUROC against the
    cage test."""
    if not doc["grasps"]:
        return []
    lines = ["## Which score tells grasps that hold", "",
             "AUROC against the frictionless cage test (1 is a perfect ranking, 0.5 a coin). "
             "Procedure 1 ranks by the escape load, ties broken by GLI (the first row).", "",
             f"| score | all {doc['grasps']} cage-tested grasps ({doc['caged']} caged) "
             f"| the {doc['linked']} linked ones, GLI >= 1 ({doc['linked_caged']} caged) |",
             "|---|---|---|"]
    lines += [f"| {k} | {_auroc(v)} | {_auroc(doc['auroc_linked'][k])} |"
              for k, v in doc["auroc"].items()]
    return lines + ["", "![ROC](roc.png)"]


def _auroc(x) -> str:
    return "-" if x is None else f"{x:.3f}"


def failure_breakdown(sims: list[HypothesisRecord]) -> dict:
    """Why the simulated attempts of one method on one object did not cage: the palm
    stopped more than 10 cm short of the target (blocked on the way), it reached the target
    without a linking of 1, or it linked but the object escaped the cage test."""
    from ..reports.report import BLOCKED_DISTANCE

    out = {"blocked": 0, "reached_unlinked": 0, "linked_escaped": 0}
    for h in sims:
        if h.caged_without_friction:
            continue
        if (h.palm_to_target_m or 0.0) > BLOCKED_DISTANCE:
            out["blocked"] += 1
        elif h.max_linking < 1.0:
            out["reached_unlinked"] += 1
        else:
            out["linked_escaped"] += 1
    return out


def _why(f: dict) -> str:
    return (f"not caged: {f.get('blocked', 0)} blocked short of the target, "
            f"{f.get('reached_unlinked', 0)} reached it unlinked, "
            f"{f.get('linked_escaped', 0)} linked but escaped")


def _plots(out: Path, objects, methods, records: dict) -> None:
    labels, data = [], []
    for name in objects:
        for method in methods:
            gli = [h.max_linking for h in records[(method, name)]]
            if gli:
                labels.append(f"{name[:8]}\n{method[:6]}")
                data.append(gli)
    if data:
        box_plot(labels, data, out / "gli_by_method.png",
                 "Max linking per method", xlabel="object / method")
