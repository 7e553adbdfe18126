"""The caging benchmark's report: its words, the per-object table, plots and ``report.md`` /
``summary.json`` / ``index.html`` of a benchmark folder (:mod:`.caging` runs it, its pooled
figures are :mod:`.caging_figures`')."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..config import override  # noqa: E402
from ..objects.cache import write_atomically  # noqa: E402
from ..procedure1 import Procedure1Config  # noqa: E402
from ..provenance import provenance, provenance_line  # noqa: E402
from ..reports.escape_analysis import escape_lines, escaped_grasps  # noqa: E402
from ..reports.index_page import write_index  # noqa: E402
from ..reports.report import roc_plot  # noqa: E402
from ..runs.store import changed_settings  # noqa: E402
from .budget_curve import budget_lines, budget_plot  # noqa: E402
from .caging_figures import (  # noqa: E402
    PICK,
    PROTOCOLS,
    cage_scores,
    pooled,
    protocols_of,
)


def thumbnail(name: str, mesh, out: Path) -> None:
    """A small picture of ``mesh`` for the report's table (``thumbnails/NAME.png``)."""
    if mesh is None:
        return
    path = out / "thumbnails" / f"{name}.png"
    path.parent.mkdir(exist_ok=True)
    fig = plt.figure(figsize=(1.6, 1.6))
    ax = fig.add_subplot(projection="3d")
    faces = mesh.faces if len(mesh.faces) <= 6000 else mesh.faces[
        np.random.default_rng(0).choice(len(mesh.faces), 6000, replace=False)]
    v = mesh.vertices
    ax.plot_trisurf(v[:, 0], v[:, 1], v[:, 2], triangles=faces, color="#d98c40",
                    linewidth=0, shade=True)
    ax.set_box_aspect(np.maximum(mesh.extents, 1e-3 * mesh.extents.max()))
    ax.set_axis_off()
    fig.subplots_adjust(0, 0, 1, 1)
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _pct(share: dict) -> str:
    if not share["n"]:
        return "n/a"
    return (f"{share['k']}/{share['n']} = {100 * share['share']:.0f} % "
            f"[{100 * share['low']:.0f}, {100 * share['high']:.0f}]")


def _cloud_words(rows: list[dict], points: int | None) -> str:
    """How the clouds were sampled, in words."""
    if points is not None:
        return f"{points} points"
    counts = [r["points"] for r in rows if r.get("points")]
    if not counts:
        return "points by the resolution rule"
    return (f"points by the resolution rule (enough that the cloud's scale shows every "
            f"finger-sized hole, at most the cap: median {int(np.median(counts))}, "
            f"{min(counts)}-{max(counts)} per object, the table's points column)")


def settings_words(config: Procedure1Config) -> str:
    """"Procedure 1 at default settings", or the settings a run changed, each with its
    default (the benchmark's own choices, its hypotheses per object, its cloud and the
    validation it always runs, are stated elsewhere and not counted)."""
    run = config.run
    reference = override(Procedure1Config(), max_hypotheses=run.max_hypotheses, validate=True,
                         retry_failed=run.retry_failed,
                         hypothesis_timeout=run.hypothesis_timeout,
                         sampling=config.grasp.sampling)
    changed = [f"{name} {value} (default {default})" for name, default, value
               in changed_settings(reference.to_json(), config.to_json())]
    if not changed:
        return "Procedure 1 at default settings"
    return "Procedure 1 with " + ", ".join(changed) + ", the rest at defaults"


def _hypotheses_words(max_hypotheses: int | None) -> str:
    if max_hypotheses is None:
        return "every accepted hypothesis of each object"
    return f"at most {max_hypotheses} hypothes{'is' if max_hypotheses == 1 else 'es'} per object"


def write_benchmark_report(out: Path, rows: list[dict], config: Procedure1Config,
                           points: int | None, *, noise: float, seed: int,
                           source: Path | None = None, wall_s: float | None = None) -> Path:
    """summary.json, report.md, plots and index.html of a benchmark folder (``points``
    None: each object sampled by the resolution rule, its count in its row; ``source``: the
    manifest of a user's object set, None for the built-in set; ``wall_s``: the wall seconds
    of the invocation that wrote it, None if unknown)."""
    summary = pooled(rows)
    write_atomically(out / "summary.json", json.dumps(
        {"config": config.to_json(), "cloud": {"points": points, "noise": noise, "seed": seed},
         "provenance": provenance(), "wall_s": wall_s, "pooled": summary, "objects": rows},
        indent=1))
    plot = _solved_plot(out, rows)
    curve = budget_plot(out, rows)
    scores, caged = cage_scores([r for r in rows if r["status"] == "done"])
    if len(caged):
        roc_plot({k: scores[k] for k in ("escape load", "max GLI") if k in scores}, caged,
                 out / "roc.png", "Benchmark: ROC against the frictionless cage test")
    c, d = summary["cage"], summary["dexgraspbench"]
    k = summary.get(PICK)  # with --table only
    title = (f"{summary['objects']} objects of {source.name}" if source is not None else
             f"{summary['objects']} third-party objects from {len(summary['packages'])} "
             "packages")
    lines = [f"# Caging benchmark: {title}", "",
             provenance_line(), "",
             f"{settings_words(config)}; {_cloud_words(rows, points)} with "
             f"{noise * 100:.1f} cm noise (seed {seed}), "
             f"{_hypotheses_words(config.run.max_hypotheses)}; "
             f"{summary['simulated']} grasps simulated{_wall_words(wall_s, rows)}. Each is "
             "validated by our frictionless cage test (fingers locked) and by "
             "DexGraspBench's protocol in Drake (friction 0.6, motors holding, +-x, +-y, "
             "+-z at 10 m/s^2 x mass for 2 s, fail at >= 10 cm, every object 100 g as "
             "DexGraspBench sets it); the cage test's mass: "
             f"{config.test.density:g} kg/m^3 of the solid (voxel solid for open meshes) "
             "unless the object gives its own. Shares with Wilson 95 % intervals.", "",
             *_pose_lines(rows),
             *_table_lines(c, d, k, out),
             f"GLI >= 1.0 predicts the frictionless cage with precision "
             f"{_pct(summary['gli_precision']['share'])}.", "",
             *_auroc_lines(summary["auroc"]), "",
             *_first_hold_lines(summary["first_hold"]),
             *budget_lines(rows, curve),
             *_search_lines(summary["search"]),
             *_confirmation_lines(summary["confirmation"]),
             *_grip_lines(summary["grip"], summary["confirmation"].get("test", "cage")),
             "Failures by mode (simulated grasps): "
             + "; ".join(f"{p}: " + ", ".join(f"{k} {v}" for k, v in summary[p]["modes"].items())
                         for p in protocols_of(rows)) + ".", "",
             f"![solved by object]({plot.name})", "",
             *_object_lines(out, rows)]
    lines += ["", *escape_lines(escaped_grasps(out, [r["object"] for r in rows
                                                    if r.get("simulated")], [""]))]
    lines += _appendix_lines(summary, rows)
    write_atomically(out / "report.md", "\n".join(lines) + "\n")
    write_index(out, "Caging benchmark")
    return out / "report.md"


def _pose_lines(rows: list[dict]) -> list[str]:
    """The objects turned into the world before anything else (``--object-pose``), if any."""
    turned = [f"{r['object']} by {r['object_pose']['how']}" for r in rows
              if r.get("object_pose") and not np.allclose(r["object_pose"]["X_WO"], np.eye(4))]
    if not turned:
        return []
    return [f"Objects turned about their file's origin before sampling (--object-pose; every "
            f"grasp exported in the file's frame with X_WO): {'; '.join(turned)}.", ""]


def _wall_words(wall_s: float | None, rows: list[dict]) -> str:
    """The run's time: this invocation's wall time, and the simulations' own."""
    spent = sum(r.get("grasp_wall_s", 0.0) + sum(r[p].get("wall_s", 0.0)
                                                 for p in PROTOCOLS if p in r)
                for r in rows if r["status"] == "done")
    own = f"the grasps and their validations {spent / 60:.1f} min of worker time"
    if wall_s is None:
        return f" ({own})"
    return f" in {wall_s / 60:.1f} min wall (this invocation; {own})"


def _appendix_lines(summary: dict, rows: list[dict]) -> list[str]:
    """The report's closing sections: objects with nothing simulated, loops not tried or
    turned, and every object's source."""
    lines: list[str] = []
    lines += ["", "## Objects with nothing simulated", ""]
    lines += [f"- {k}: {v}" for k, v in summary["not_run"].items()] or ["- none"]
    lines += ["", "## Loops not tried, or not approached as the paper does", ""]
    lines += [f"- {r['object']}, {note}" for r in rows for note in r.get("loop_notes", [])
              ] or ["- none"]
    lines += ["", "## Sources", "",
              "| object | package | version | path | licence | scale | cage test's mass (rule) |",
              "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['object']} | {r['package']} | {r['version']} | {r['path']} "
              f"| {r['licence']} | {r['scale']} | "
              + (f"{r['mass_kg']:.3g} kg ({r['mass_rule']})" if r["mass_kg"] else "-") + " |"
              for r in rows]
    return lines


def _search_lines(search: dict) -> list[str]:
    """The report's line on the grasp search (objects none of whose hypotheses held)."""
    if not search["objects"]:
        return []
    after = search.get("after_confirmation", 0)
    return [f"The grasp search (the hand rolled half a turn, spread to its widest pre-shape, "
            f"and approaches turned in the segment's plane; {search['budget']:g} simulated s "
            f"per object at most) ran on "
            f"{search['objects']} objects: {search['objects'] - after} none of whose planned "
            f"hypotheses held the full escape load (it found one that holds the full load on "
            f"{search['stopped_held']}), and {after} whose full-load grasps the confirmation "
            f"did not cage (their whole budget, then their best variants confirmed); "
            f"{search['run']} variants, {search['spent_s']:.0f} simulated s in all. Its "
            "variants are hypotheses like the others (keys LxxSyyyAzzz, R when rolled, Pppp "
            "when spread ppp degrees), counted in every figure here.", ""]


def _confirmation_lines(confirmation: dict) -> list[str]:
    """The report's line on the confirmation of the top grasps by the run's reference test
    (the cage test, or on a table the pick test)."""
    if not confirmation["objects"]:
        return []
    if confirmation.get("test") == "pick":
        return [f"The confirmation (on a table, the pick test on each object's top grasps by "
                f"score, in order until one is picked; a grasp it picks is ranked first) "
                f"tested {confirmation['tested']} grasps on {confirmation['objects']} objects "
                f"({confirmation['sim_s']:.0f} simulated s) and picked a grasp on "
                f"{confirmation['caged']} of them. The picked column is therefore not "
                "independent of the ranking where it found one (the validation runs the same "
                "pick again); the frictionless-cage and DexGraspBench columns are.", ""]
    return [f"The confirmation (the reference cage test on each object's top grasps by "
            f"score, in order until one cages; a grasp it cages is ranked first) tested "
            f"{confirmation['tested']} grasps on {confirmation['objects']} objects "
            f"({confirmation['sim_s']:.0f} simulated s) and caged a grasp on "
            f"{confirmation['caged']} of them. The frictionless-cage column is therefore not "
            "independent of the ranking where it found one (the validation runs the same "
            "perturbations again); DexGraspBench's column is.", ""]


def _grip_lines(grip: dict, test: str = "cage") -> list[str]:
    """The report's line on the force-closure grips (never counted as cages); ``test``: the
    confirmation's ("cage", or "pick" on a table)."""
    if not grip["objects"]:
        return []
    which = ("no cage on (no linked grasp, or none its confirmation cages)" if test == "cage"
             else "no grasp to stand behind on (none its confirmation picks from the table)")
    return [f"Objects the run finds {which} get the force-closure grip of a GraspIt!-style "
            f"search (`kind: force-closure`, ranked first there, never counted as a cage): "
            f"{grip['objects']} objects ({grip.get('with_hypotheses', 0)} of them with "
            f"simulated hypotheses), {grip['simulated']} with a grip (median "
            f"{grip['median_sim_s']:.1f} simulated s of search); it holds DexGraspBench's "
            f"test on {grip['dexgraspbench_held']}. DexGraspBench solved with them (the grip "
            f"judged where it ran, else the best-ranked grasp): "
            f"{_pct(grip['dexgraspbench_solved_with_grips_share'])}"
            + ("" if "pick_held" not in grip else
               f"; it is picked from the table on {grip['pick_held']} ("
               f"{grip.get('top_down', 0)} grips are top-down, {grip.get('top_down_picked', 0)}"
               f" of them picked), picked with them: "
               f"{_pct(grip['pick_solved_with_grips_share'])}")
            + " (the cage column above never counts them).", ""]


def _first_hold_lines(first: dict) -> list[str]:
    """The report's line on the time to the first grasp that holds."""
    if not first["objects"]:
        return []
    return [f"Time to the first grasp that holds (frictionless cage), in the run's order, "
            f"one core, the plan included: median {first['median_wall_s']:.1f} s wall "
            f"({first['median_sim_s']:.1f} s simulated) over the {first['objects']} objects "
            "with one (`first_hold` per object in summary.json; other orders: "
            "`benchmarks/first_hold.py`).", ""]


def _auroc_lines(a: dict) -> list[str]:
    """The report's AUROC table (Procedure 1's ranking, escape load, GLI)."""
    def cell(x):
        return "-" if x is None else f"{x:.3f}"

    cells = [*a["all"].values(), *a["linked_only"].values()]
    undefined = (["A - is undefined: among those grasps all held, or none did.", ""]
                 if any(v is None for v in cells) else [])
    return ["AUROC against the frictionless cage test ([ROC](roc.png)); Procedure 1 ranks by "
            "the first row:", "", *undefined,
            f"| score | all {a['grasps']} grasps | the {a['linked']} linked ones (GLI >= 1) |",
            "|---|---|---|"] + [f"| {k} | {cell(v)} | {cell(a['linked_only'][k])} |"
                                for k, v in a["all"].items()]


def _table_lines(c: dict, d: dict, k: dict | None, out: Path) -> list[str]:
    """The pooled table: the two protocols, and the pick test in a run with the table."""
    cols = [c, d] + ([k] if k else [])

    def row(label: str, key: str) -> str:
        return f"| {label} | " + " | ".join(_pct(x[key]) for x in cols) + " |"

    head = "| | frictionless cage | DexGraspBench |" + (" picked from the table |" if k else "")
    lines = [head, "|---|---|---|" + ("---|" if k else ""),
             row("solved (best-ranked grasp holds)", "solved_share"),
             row("any grasp holds", "any_share"), row("simulated grasps that hold", "held_share"),
             "", row("solved, ranked by max GLI alone", "solved_by_gli_share"), ""]
    if k:
        lines += ["The object rests on a table under its lowest point; start poses whose hand "
                  "reaches below it are rejected, the grasp simulation has it, and the pick "
                  "test lifts the hand 20 cm, holds 2 s and shakes (the cage and DexGraspBench "
                  "protocols still hold the object in the air).", ""]
    return lines


def _object_lines(out: Path, rows: list[dict]) -> list[str]:
    """The report's per-object table."""
    pick = PICK in protocols_of(rows)
    lines = ["| | object | package | kind | genus | points | loops | poses | rejected "
             "| simulated | cage solved / any / held | DGB solved / any / held | "
             + ("picked solved / any / held | " if pick else "") + "best grasp |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if pick else "")]
    for r in rows:
        thumb = f"![](thumbnails/{r['object']}.png)" if (
            out / "thumbnails" / f"{r['object']}.png").exists() else ""
        if r["status"] != "done" or not r["simulated"]:
            grip = r.get("grip")
            why = r.get("why_nothing") if not grip else (
                f"{r.get('why_nothing')}; force-closure grip "
                + ("none" if not grip["simulated"] else
                   f"epsilon {grip['epsilon']:.3f}, DGB "
                   f"{'held' if grip['held'].get('dexgraspbench') else 'not held'}"))
            lines.append(f"| {thumb} | {r['object']} | {r['package']} | {r['kind']} "
                         f"| {r['genus_voxel']} | {r.get('points', '-')} | {r.get('loops', '-')} "
                         f"| {r.get('initial_poses', '-')} | {r.get('rejected', '-')} | 0 "
                         f"| nothing simulated: {why} | | |"
                         + (" |" if pick else ""))
            continue
        cells = [f"{'yes' if r[p]['solved'] else 'no'} / {'yes' if r[p]['any'] else 'no'} / "
                 f"{r[p]['held']}" for p in protocols_of(rows)]
        rec = r.get("recording") or []
        best = f"[{r['best']}]({rec[0]})" if rec else (r["best"] or "")
        lines.append(f"| {thumb} | {r['object']} | {r['package']} | {r['kind']} "
                     f"| {r['genus_voxel']} | {r.get('points', '-')} | {r['loops']} "
                     f"| {r['initial_poses']} "
                     f"| {r['rejected']} | {r['simulated']} | {' | '.join(cells)} | {best} |")
    return lines


def _solved_plot(out: Path, rows: list[dict]) -> Path:
    names = [r["object"] for r in rows]
    fig, ax = plt.subplots(figsize=(max(7.0, 0.3 * len(names) + 2), 3.4))
    x = np.arange(len(names))
    protocols = protocols_of(rows)
    width = 0.8 / len(protocols)
    for k, (p, colour) in enumerate(zip(protocols, ("#2a6fb0", "#d98c40", "#4a9a4a"))):
        shift = (k - (len(protocols) - 1) / 2) * width
        held = [r[p]["held"] / r["simulated"] if r.get("simulated") else 0.0 for r in rows]
        ax.bar(x + shift, held, width, color=colour, label=f"{p}: share held")
        solved = [i for i, r in enumerate(rows) if r.get("simulated") and r[p]["solved"]]
        ax.plot(x[solved] + shift, np.full(len(solved), 1.04), "v", color=colour,
                markersize=4)
    ax.set_xticks(x, names, rotation=60, ha="right", fontsize=7)
    ax.set_ylim(0, 1.1)
    ax.set_ylabel("share of simulated grasps held\n(triangle: best-ranked holds)")
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    path = out / "held_by_object.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
