"""The paper's experiments (Sec. IV): cup scale (Figs. 6-7) and five objects (Figs. 5, 8, 9).

Each writes per-object Procedure 1 results, PNG plots styled like the paper's
figures, recordings of the best grasps, and ``report.md`` with the paper's
numbers beside ours. Every number of ours in the report is read back from the
result files, so the report cannot drift from the data.
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..objects import (  # noqa: E402
    THIRD_PARTY_OBJECTS,
    load_third_party,
    make_object,
    sample_surface,
)
from ..objects.shapes import cup_hole_centre  # noqa: E402
from .procedure1 import Procedure1Config, record_best, run_procedure1  # noqa: E402

log = logging.getLogger(__name__)

CUP_SCALES = (0.4, 0.6, 0.8, 1.0, 1.2, 1.4)
# At ~1000 points the larger cups' surfaces tear (loops with death / birth up to 1.56
# at 140 %; the handle's bar is at 2.8 or more from 100 % up): drop those, as the paper
# finds one loop at every size. The filter keeps the most persistent loop, which at
# 40 % is the handle (its bar is short, 1.2-1.3, next to the 4 cm edges).
CUP_SCALE_MIN_PERSISTENCE = 1.6
# A final palm farther than this from the target means the approach was blocked
# (the open fingertips reach 10 cm beyond the palm).
BLOCKED_DISTANCE = 0.10
FIVE_OBJECTS = ("chair", "scissors", "double_torus", "toy", "cup")
REAL_OBJECTS = tuple(THIRD_PARTY_OBJECTS)

# The paper's reported numbers (Sec. IV, Figs. 6-10), as text where it gives no exact figure.
PAPER_CUP_SCALE = {
    "loops": {s: "1" for s in CUP_SCALES},
    "initial_poses": {0.6: "11", 1.0: "15", 1.4: "15"},
    "rejected": {s: "6-8" for s in CUP_SCALES},
    "notes": {0.4: "no near-horizontal grasps (fingers hit the body)",
              0.6: "fits the hand best (highest linking)",
              1.4: "one grasp with linking > 1.0"},
}
PAPER_FIVE = {
    "loops": {"chair": 7, "scissors": 2, "double_torus": 2, "toy": 1, "cup": 1},
    "initial_poses": {"chair": 165, "scissors": 15, "double_torus": 15, "toy": 38, "cup": 16},
    "gli_above_1": {"chair": "large share", "scissors": "large share",
                    "double_torus": "large share", "toy": "small share (complicated geometry)",
                    "cup": "large share"},
}


@dataclass
class ExperimentSpec:
    label: str
    object_name: str
    scale: float
    points: int
    noise: float
    third_party: bool = False

    def mesh(self):
        """The object's mesh: a built-in at ``scale``, or a third-party one at its own scale."""
        if self.third_party:
            return load_third_party(self.object_name)
        return make_object(self.object_name, self.scale)


def _summary(out: Path) -> dict:
    """Numbers of one object's run, read back from its hypotheses.json."""
    doc = json.loads((out / "hypotheses.json").read_text())
    hyps = [h for h in doc["hypotheses"] if h.get("segment") is not None]
    simulated = [h for h in hyps if h.get("max_linking") is not None]
    gli = np.array([h["max_linking"] for h in simulated])
    rejected = [h for h in hyps if not h["accepted"]]
    return {
        "loops": len(doc["loops"]),
        "graspable_loops": sum(1 for lp in doc["loops"] if lp["accepted"]),
        "betti": doc["betti"],
        "initial_poses": len(hyps),
        "rejected": len(rejected),
        "simulated": len(simulated),
        "gli": gli.tolist(),
        "median_gli": float(np.median(gli)) if len(gli) else None,
        "share_075": float((gli >= 0.75).mean()) if len(gli) else None,
        "share_100": float((gli >= 1.0).mean()) if len(gli) else None,
        "count_100": int((gli >= 1.0).sum()),
        # Read from the hypotheses, so a resumed run still reports the work it took:
        # the planning plus each simulated hypothesis's wall time, summed over workers.
        "wall_s": doc["timings"]["plan"] + sum(h["wall_time"] for h in simulated),
        # Why grasps fail: the hand stopped short of the target (blocked by other
        # parts on the way), or reached it but did not wrap around.
        "caged": [(h.get("cage") or {}).get("caged_without_friction") for h in simulated],
        "failures": int((gli < 0.75).sum()),
        "failures_blocked": int(sum(1 for h in simulated if h["max_linking"] < 0.75
                                    and h.get("palm_to_target_m", 0.0) > BLOCKED_DISTANCE)),
        # Reached the target and wound round it (projected windings >= 0.9), yet the
        # linking of the open control curves with the whole loop stayed low.
        "failures_wound": int(sum(1 for h in simulated if h["max_linking"] < 0.75
                                  and h.get("palm_to_target_m", 0.0) <= BLOCKED_DISTANCE
                                  and min(h["windings"]) >= 0.9)),
    }


def _run_specs(specs: list[ExperimentSpec], out: Path, workers: int, config: Procedure1Config,
               seed: int, recordings: int) -> dict[str, dict]:
    summaries = {}
    for spec in specs:
        sub = out / spec.label
        mesh = spec.mesh()
        pts = sample_surface(mesh, spec.points, spec.noise, seed)
        t0 = time.perf_counter()
        result = run_procedure1(pts, mesh, sub, config, workers=workers, label=spec.label)
        if recordings:
            record_best(pts, mesh, result, sub, recordings, config)
        summaries[spec.label] = _summary(sub)
        log.info("%s done in %.1f s", spec.label, time.perf_counter() - t0)
    return summaries


def _box_plot(labels, data, path: Path, title: str, xlabel: str) -> None:
    fig, ax = plt.subplots(figsize=(7, 3.6))
    present = [d if len(d) else [np.nan] for d in data]
    ax.boxplot(present, whis=(0, 100), widths=0.5)
    ax.set_xticks(range(1, len(labels) + 1), labels)
    for i, d in enumerate(data, start=1):
        ax.scatter(np.full(len(d), i) + np.random.default_rng(i).uniform(-0.12, 0.12, len(d)),
                   d, s=8, alpha=0.5, color="tab:blue")
    ax.axhline(0.75, ls="--", color="tab:orange", lw=1, label="0.75 (good)")
    ax.axhline(1.0, ls="--", color="tab:red", lw=1, label="1.0 (caging)")
    ax.set_ylabel("max Gauss linking")
    ax.set_xlabel(xlabel)
    ax.set_title(title)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _pose_bars(labels, generated, rejected, path: Path, title: str) -> None:
    fig, ax = plt.subplots(figsize=(7, 3.2))
    x = np.arange(len(labels))
    ax.bar(x - 0.2, generated, 0.4, label="initial poses")
    ax.bar(x + 0.2, rejected, 0.4, label="rejected (obstructed)")
    ax.set_xticks(x, labels)
    ax.set_ylabel("count")
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _fmt(x, pct=False):
    if x is None:
        return "n/a"
    return f"{100 * x:.0f} %" if pct else (f"{x:.2f}" if isinstance(x, float) else str(x))


def cup_scale(out: str | Path, workers: int = 2, points: int = 1000, seed: int = 0,
              max_hypotheses: int | None = None, recordings: int = 1,
              scales=CUP_SCALES, cage: bool = False) -> Path:
    """Figs. 6-7: the cup at 40 %..140 %, ~1000 points, no noise."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    config = Procedure1Config(max_hypotheses=max_hypotheses, cage=cage,
                              min_persistence=CUP_SCALE_MIN_PERSISTENCE)
    specs = [ExperimentSpec(f"cup_{int(round(100 * s))}", "cup", s, points, 0.0) for s in scales]
    summaries = _run_specs(specs, out, workers, config, seed, recordings)
    (out / "summary.json").write_text(json.dumps(summaries, indent=1))
    labels = [f"{int(round(100 * s))}%" for s in scales]
    _box_plot(labels, [summaries[s.label]["gli"] for s in specs], out / "gli_by_scale.png",
              "Cup scale: max linking of the final grasps (cf. paper Fig. 7)", "cup scale")
    _pose_bars(labels, [summaries[s.label]["initial_poses"] for s in specs],
               [summaries[s.label]["rejected"] for s in specs], out / "poses_by_scale.png",
               "Cup scale: initial poses and rejections (cf. paper Fig. 7 top)")
    rows = []
    for s, spec in zip(scales, specs):
        m = summaries[spec.label]
        rows.append(
            f"| {int(round(100 * s))} % | {m['loops']} | {PAPER_CUP_SCALE['loops'][s]} "
            f"| {m['initial_poses']} | {PAPER_CUP_SCALE['initial_poses'].get(s, '11-15')} "
            f"| {m['rejected']} | {PAPER_CUP_SCALE['rejected'][s]} | {m['simulated']} "
            f"| {_fmt(m['median_gli'])} | {_fmt(m['share_075'], True)} "
            f"| {_fmt(m['share_100'], True)} ({m['count_100']}) "
            f"| {PAPER_CUP_SCALE['notes'].get(s, '')} |")
    report = [
        "# Cup scale (paper Figs. 6-7)", "",
        f"Cup at {', '.join(labels)}; {points} points, no noise, seed {seed}; "
        f"max edge {config.max_edge} m, enclosed voids filled, loops with death / birth "
        f"below {config.min_persistence} dropped (tears; the most persistent is kept); "
        f"obstruction clearance {config.clearance} m; hand-size "
        f"rule: loops shorter than {config.min_loop_length:.3f} m rejected"
        + (f"; at most {max_hypotheses} hypotheses per size (evenly spaced)"
           if max_hypotheses else "") + ".", "",
        "| scale | loops (ours) | loops (paper) | initial poses (ours) | (paper) | rejected "
        "(ours) | (paper) | simulated | median max GLI | GLI >= 0.75 | GLI >= 1.0 | paper notes |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|", *rows, "",
        "![max linking by scale](gli_by_scale.png)", "",
        "![initial poses by scale](poses_by_scale.png)", "",
        *_shortfall_lines(summaries, [s.label for s in specs]),
        *_cage_section(summaries, [s.label for s in specs], out),
        _common_notes(),
    ]
    (out / "report.md").write_text("\n".join(report) + "\n")
    return out / "report.md"


def five_objects(out: str | Path, workers: int = 2, points: int = 2100, noise: float = 0.003,
                 seed: int = 0, max_hypotheses: int | None = None, recordings: int = 2,
                 objects=FIVE_OBJECTS, cage: bool = False) -> Path:
    """Figs. 5, 8, 9: chair, scissors, double torus, toy, cup; 2100 points, 0.3 cm noise."""
    specs = [ExperimentSpec(n, n, 1.0, points, noise) for n in objects]
    paper = {n: (PAPER_FIVE["loops"][n], PAPER_FIVE["initial_poses"][n],
                 PAPER_FIVE["gli_above_1"][n]) for n in objects}
    return _object_set(out, "Five objects (paper Figs. 5, 8, 9)", "Five objects", specs, paper,
                       workers, noise, seed, max_hypotheses, recordings, cage, points,
                       "cf. paper Fig. 9")


def real_objects(out: str | Path, workers: int = 2, points: int = 2100, noise: float = 0.003,
                 seed: int = 0, max_hypotheses: int | None = None, recordings: int = 2,
                 objects=REAL_OBJECTS, cage: bool = False) -> Path:
    """Procedure 1 on the third-party meshes (objects.third_party), as they come, at the
    five-objects settings: 2100 points, 0.3 cm noise, 4 cm edges."""
    specs = [ExperimentSpec(n, n, THIRD_PARTY_OBJECTS[n].scale, points, noise, True)
             for n in objects]
    paper = {n: ("-", "-", "-") for n in objects}
    intro = ["Meshes made by no one here, read from the packages that ship them, each at one "
             "uniform scale and otherwise as they come:", "",
             "| object | source | licence | scale |", "|---|---|---|---|",
             *[f"| {n} | {THIRD_PARTY_OBJECTS[n].source} (`{THIRD_PARTY_OBJECTS[n].path}`) "
               f"| {THIRD_PARTY_OBJECTS[n].licence} | x{THIRD_PARTY_OBJECTS[n].scale:g} |"
               for n in objects], ""]
    return _object_set(out, "Third-party objects", "Third-party objects", specs, paper, workers,
                       noise, seed, max_hypotheses, recordings, cage, points, "", intro)


def _object_set(out, title: str, short: str, specs: list[ExperimentSpec], paper: dict,
                workers: int, noise: float, seed: int, max_hypotheses: int | None,
                recordings: int, cage: bool, points: int, figure: str,
                intro: list[str] | None = None) -> Path:
    """Procedure 1 on a set of objects: results, box plots and report.md.

    Args:
        paper: per label, the paper's (loops, initial poses, share with GLI > 1.0).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    config = Procedure1Config(max_hypotheses=max_hypotheses, cage=cage)
    summaries = _run_specs(specs, out, workers, config, seed, recordings)
    (out / "summary.json").write_text(json.dumps(summaries, indent=1))
    names = [s.label for s in specs]
    cf = f" ({figure})" if figure else ""
    _box_plot(names, [summaries[n]["gli"] for n in names], out / "gli_by_object.png",
              f"{short}: max linking of the final grasps{cf}", "object")
    _pose_bars(names, [summaries[n]["initial_poses"] for n in names],
               [summaries[n]["rejected"] for n in names], out / "poses_by_object.png",
               f"{short}: initial poses and rejections")
    rows = []
    for n in names:
        m = summaries[n]
        p_loops, p_poses, p_gli = paper[n]
        rows.append(
            f"| {n} | {m['loops']} | {p_loops} | {m['initial_poses']} "
            f"| {p_poses} | {m['rejected']} | {m['simulated']} "
            f"| {_fmt(m['median_gli'])} | {_fmt(m['share_075'], True)} "
            f"| {_fmt(m['share_100'], True)} ({m['count_100']}) | {p_gli} "
            f"| {m['wall_s']:.0f} s |")
    report = [
        f"# {title}", "", *(intro or []),
        f"{points} points, Gaussian noise sigma {noise} m, seed {seed}; max edge "
        f"{config.max_edge} m; obstruction clearance {config.clearance} m; hand-size rule: "
        f"loops shorter than {config.min_loop_length:.3f} m rejected"
        + (f"; at most {max_hypotheses} hypotheses per object (evenly spaced)"
           if max_hypotheses else "") + ".", "",
        "| object | loops (ours) | loops (paper) | initial poses (ours) | (paper) | rejected | "
        "simulated | median max GLI | GLI >= 0.75 | GLI >= 1.0 | paper: GLI > 1.0 | "
        "wall (summed) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|", *rows, "",
        "![max linking by object](gli_by_object.png)", "",
        "![initial poses by object](poses_by_object.png)", "",
        *_shortfall_lines(summaries, names),
        *_cage_section(summaries, names, out),
        _common_notes(),
    ]
    (out / "report.md").write_text("\n".join(report) + "\n")
    return out / "report.md"


def _shortfall_lines(summaries: dict, names) -> list[str]:
    """Per object: does a majority reach GLI >= 0.75, and if not, by how much and why."""
    lines = ["## Against the paper's claim", "",
             "The paper reports a majority (\"large share\") of grasps with high linking.",
             "Ours:", ""]
    for n in names:
        m = summaries[n]
        if not m["simulated"]:
            lines.append(f"- {n}: no hypothesis simulated: {m['rejected']} of "
                         f"{m['initial_poses']} initial poses were rejected by the obstruction "
                         "test (the approach line meets the object farther than the clearance "
                         "from the target).")
            continue
        share = m["share_075"]
        if share > 0.5:
            verdict = "majority reached"
        elif share == 0.5:
            verdict = "exactly half: no majority"
        else:
            verdict = f"short of a majority by {100 * (0.5 - share):.0f} points"
        line = (f"- {n}: {100 * share:.0f} % of {m['simulated']} simulated grasps have max GLI "
                f">= 0.75 ({verdict})")
        if m["failures"]:
            wound = m.get("failures_wound", 0)
            rest = m["failures"] - m["failures_blocked"] - wound
            line += (f"; of the {m['failures']} below 0.75, {m['failures_blocked']} stopped with "
                     f"the palm more than {100 * BLOCKED_DISTANCE:.0f} cm from the target "
                     f"(blocked on the way by other parts of the object), {wound} reached it and "
                     "wound round it (projected windings >= 0.9) but kept a low linking with the "
                     f"whole loop (a small loop beside the open control curves), {rest} reached "
                     "it without winding round it")
        lines.append(line + ".")
    return lines + [""]


def linking_vs_caging(gli: np.ndarray, caged: np.ndarray) -> dict:
    """How well GLI thresholds predict a frictionless physics cage.

    Args:
        gli: (n,) max linking per grasp; caged: (n,) bool, caged without friction.
    """
    out = {"grasps": int(len(gli)), "caged": int(caged.sum())}
    for thr in (0.75, 1.0):
        pred = gli >= thr
        tp = int((pred & caged).sum())
        out[f"precision_{thr}"] = tp / pred.sum() if pred.sum() else None
        out[f"recall_{thr}"] = tp / caged.sum() if caged.sum() else None
    return out


def _cage_section(summaries: dict, names, out: Path) -> list[str]:
    gli, caged = [], []
    for n in names:
        for g, c in zip(summaries[n]["gli"], summaries[n]["caged"]):
            if c is not None:
                gli.append(g)
                caged.append(bool(c))
    if not gli:
        return []
    gli, caged = np.array(gli), np.array(caged)
    stats = linking_vs_caging(gli, caged)
    bins = np.array([0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.5])
    idx = np.clip(np.digitize(gli, bins) - 1, 0, len(bins) - 2)
    rate = [caged[idx == k].mean() if (idx == k).any() else np.nan for k in range(len(bins) - 1)]
    count = [int((idx == k).sum()) for k in range(len(bins) - 1)]
    fig, ax = plt.subplots(figsize=(6, 3.2))
    centres = (bins[:-1] + bins[1:]) / 2
    ax.bar(centres, rate, width=np.diff(bins) * 0.9)
    for c, r, k in zip(centres, rate, count):
        ax.text(c, (0 if np.isnan(r) else r) + 0.02, f"n={k}", ha="center", fontsize=8)
    ax.set_xlabel("max Gauss linking")
    ax.set_ylabel("share caged (no friction)")
    ax.set_ylim(0, 1.1)
    ax.set_title("Linking vs a physics cage")
    fig.tight_layout()
    fig.savefig(out / "cage_rate_by_linking.png", dpi=120)
    plt.close(fig)

    def pct(x):
        return "n/a" if x is None else f"{100 * x:.0f} %"

    return ["## Linking vs a physics cage", "",
            f"{stats['grasps']} final grasps were cage-tested (hand frozen, object free, "
            "gravity along six directions, three impulses and a wrist shake, no friction); "
            f"{stats['caged']} held.", "",
            "| predictor | precision | recall |", "|---|---|---|",
            f"| GLI >= 0.75 | {pct(stats['precision_0.75'])} | {pct(stats['recall_0.75'])} |",
            f"| GLI >= 1.0 | {pct(stats['precision_1.0'])} | {pct(stats['recall_1.0'])} |",
            "", "![cage rate by linking](cage_rate_by_linking.png)", ""]


def _common_notes() -> str:
    return "\n".join([
        "## How to read this",
        "",
        "- The built-in objects are procedural stand-ins (the AIM@SHAPE meshes are not "
        "available), built with the paper's loop counts and 2.5 cm bars, rings and handles "
        "(the paper's proportions: a 1 cm mug handle scaled x2.5); the third-party objects "
        "come as their packages ship them, at one stated scale each.",
        "- Initial poses are the segments of the exact shortest loops (our loops are exact, "
        "ShortLoop's approximate; the segment count follows from the 4 cm edges), so counts "
        "differ from the paper's with the stand-ins' sizes.",
        "- The hand is a simulated BH8-280 in Drake (hydroelastic contact, SAP), driven by the "
        "paper's Jacobian-transpose controller in topology coordinates, then auto-grasp. "
        "Linking is the Gauss linking integral of each open control curve with the closed loop; "
        "max GLI is the larger of the two.",
        "- Rejections are the obstruction test with the clearance above (the paper's 30 cm "
        "can never reject on objects of this size).",
    ]) + "\n"


PAPER_PARTIAL = {"points": 3213, "grasps": 13, "gli_ge_1": 9}


# The built-in cup's handle hole: its centre and axis (shapes.cup, 100 % scale).
CUP_HOLE_CENTRE = cup_hole_centre()
CUP_HOLE_AXIS = np.array([0.0, 1.0, 0.0])


def _handle_loop(loops, hole_centre=CUP_HOLE_CENTRE, hole_axis=CUP_HOLE_AXIS) -> int | None:
    """Index of the loop that goes round the handle: it links the hole's axis line."""
    from ..topology.linking import gauss_linking

    line = np.stack([hole_centre - 10 * hole_axis, hole_centre + 10 * hole_axis])
    best, best_link = None, 0.5
    for i, lp in enumerate(loops.loops):
        link = abs(gauss_linking(lp.points, line, True, False))
        if link > best_link:
            best, best_link = i, link
    return best


def partial_view_experiment(out: str | Path, workers: int = 2, seed: int = 0,
                            max_hypotheses: int | None = None, cage: bool = False,
                            azimuth: float = -30.0, elevation: float = 35.0) -> Path:
    """Fig. 10 with a simulated sensor: one depth view of the cup, its loops and grasps,
    and a sweep over view angles showing when the handle's hole is lost."""
    from ..sim.depth_view import partial_view, view_pose

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    mesh = make_object("cup")  # already the paper's "mug x 2.5" scale
    target = mesh.bounds.mean(axis=0)
    view = partial_view(mesh, view_pose(target, 0.7, azimuth, elevation), seed=seed)
    np.save(out / "view_points.npy", view.points)
    config = Procedure1Config(max_hypotheses=max_hypotheses, cage=cage)
    handle = _handle_loop(view.loops)
    summary = {"azimuth": azimuth, "elevation": elevation, "points": len(view.points),
               "betti": list(view.loops.betti), "loops": len(view.loops.loops),
               "handle_loop": handle}
    if view.loops.loops:
        result = run_procedure1(view.points, mesh, out / "hypotheses", config, workers=workers,
                                label="partial view")
        record_best(view.points, mesh, result, out / "hypotheses", 1, config)
        summary.update(_summary(out / "hypotheses"))
    sweep = []
    for el in (0.0, 30.0, 60.0, 85.0):
        for az in range(0, 360, 30):
            v = partial_view(mesh, view_pose(target, 0.7, az, el), seed=seed)
            sweep.append({"azimuth": az, "elevation": el, "points": len(v.points),
                          "betti": list(v.loops.betti),
                          "handle_found": _handle_loop(v.loops) is not None})
    summary["sweep"] = sweep
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    els = sorted({s["elevation"] for s in sweep})
    azs = sorted({s["azimuth"] for s in sweep})
    grid = np.array([[next(s["handle_found"] for s in sweep
                           if s["azimuth"] == a and s["elevation"] == e) for a in azs]
                     for e in els], dtype=float)
    fig, ax = plt.subplots(figsize=(7, 2.6))
    ax.imshow(grid, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
    ax.set_xticks(range(len(azs)), [f"{a}" for a in azs])
    ax.set_yticks(range(len(els)), [f"{e:.0f}" for e in els])
    ax.set_xlabel("camera azimuth (deg; the handle points to 0)")
    ax.set_ylabel("elevation (deg)")
    ax.set_title("Is the handle loop found in the view? (green = yes)")
    fig.tight_layout()
    fig.savefig(out / "handle_found_by_view.png", dpi=120)
    plt.close(fig)
    found = sum(s["handle_found"] for s in sweep)
    lines = ["# Partial view from a simulated depth camera (paper Fig. 10)", "",
             "A rendered depth image (RenderEngineVtk, 320 x 240, 45 deg) of the built-in cup, "
             f"from azimuth {azimuth:.0f} deg, elevation {elevation:.0f} deg, 0.7 m away; "
             "0.3 cm noise; at most 3000 points. The paper used one real RGB-D view of a mug "
             "(scaled x2.5 for simulation); our cup is built at that scale.", "",
             "| | ours | paper |", "|---|---|---|",
             f"| points | {summary['points']} | {PAPER_PARTIAL['points']} |",
             f"| loops (handle found) | {summary['loops']} "
             f"({'yes' if handle is not None else 'no'}) | 1 |",
             f"| grasps simulated | {summary.get('simulated', 0)} | {PAPER_PARTIAL['grasps']} |",
             f"| with GLI >= 1.0 | {summary.get('count_100', 0)} | {PAPER_PARTIAL['gli_ge_1']} |",
             "", f"View sweep: the handle loop is found in {found} of {len(sweep)} views.", "",
             "![handle found by view](handle_found_by_view.png)", ""]
    if "caged" in summary:
        lines += _cage_section({"view": summary}, ["view"], out)
    lines.append(_common_notes())
    (out / "report.md").write_text("\n".join(lines) + "\n")
    return out / "report.md"
