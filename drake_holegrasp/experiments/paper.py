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
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from ..config import override  # noqa: E402
from ..grasping.task_map import CONTROLLERS, ControllerParams  # noqa: E402
from ..objects import (  # noqa: E402
    THIRD_PARTY_OBJECTS,
    load_third_party,
    make_object,
    sample_surface,
)
from ..objects.cache import write_atomically  # noqa: E402
from ..objects.sampling import DEFAULT_POINTS, PAPER_NOISE, SamplingParams
from ..procedure1 import Procedure1Config, record_best, run_procedure1  # noqa: E402
from ..procedure1.config import PAPER_STEPS_ONLY
from ..provenance import provenance, provenance_line  # noqa: E402
from ..reports.report import (  # noqa: E402
    box_plot,
    cage_section,
    common_notes,
    linking_vs_caging,  # noqa: F401  (re-exported)
    pose_bars,
    results_table,
    shortfall_lines,
    summarise,
)

log = logging.getLogger(__name__)

# At ~1000 points the larger cups' surfaces tear; the default empty-disc test drops the
# tears (topology.holes), so the run needs no filter of its own.
CUP_SCALES = (0.4, 0.6, 0.8, 1.0, 1.2, 1.4)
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


def _run_specs(specs: list[ExperimentSpec], out: Path, workers: int, config: Procedure1Config,
               seed: int, recordings: int) -> dict[str, dict]:
    summaries = {}
    for spec in specs:
        sub = out / spec.label
        mesh = spec.mesh()
        pts = sample_surface(mesh, spec.points, spec.noise, seed)
        t0 = time.perf_counter()
        run = override(config, sampling=SamplingParams(spec.points, spec.noise, seed))
        result = run_procedure1(pts, mesh, sub, config=run, workers=workers, label=spec.label)
        if recordings:
            record_best(pts, mesh, result, sub, count=recordings, config=run)
        summaries[spec.label] = summarise(sub)
        log.info("%s done in %.1f s", spec.label, time.perf_counter() - t0)
    return summaries


@dataclass
class ObjectSet:
    """An experiment over a set of objects: what to run and how to present it.

    Attributes:
        title: the report's heading; short: the plots' title prefix.
        axis: what the rows are ("object", "scale"); plot_name: the plots' file stem.
        specs: the objects.
        paper: per label, the paper's figures as text (see reporting.results_table).
        settings: the sentence that states the run's settings.
        intro: lines before the settings; figure: the paper's figure, for the plots.
    """

    title: str
    short: str
    axis: str
    plot_name: str
    specs: list[ExperimentSpec]
    paper: dict
    settings: str
    intro: list[str] = field(default_factory=list)
    figure: str = ""
    sections: list[str] = field(default_factory=list)


def run_object_set(out: str | Path, objects: ObjectSet, config: Procedure1Config,
                   workers: int, *, seed: int, recordings: int) -> Path:
    """Procedure 1 on every object of the set: results, box plots and report.md."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    summaries = _run_specs(objects.specs, out, workers, config, seed, recordings)
    write_atomically(out / "summary.json", json.dumps({**summaries, "provenance": provenance()},
                                                 indent=1))
    names = [s.label for s in objects.specs]
    cf = f" ({objects.figure})" if objects.figure else ""
    box_plot(names, [summaries[n]["gli"] for n in names],
             out / f"gli_by_{objects.plot_name}.png",
             f"{objects.short}: max linking of the final grasps{cf}", xlabel=objects.axis)
    pose_bars(names, [summaries[n]["initial_poses"] for n in names],
              [summaries[n]["rejected"] for n in names],
              out / f"poses_by_{objects.plot_name}.png",
              title=f"{objects.short}: initial poses and rejections{cf}")
    report = [
        f"# {objects.title}", "", *objects.intro, objects.settings,
        _controller_line(config.grasp.controller), "", provenance_line(), "",
        *results_table(objects.axis, names, summaries, objects.paper), "",
        f"![max linking by {objects.axis}](gli_by_{objects.plot_name}.png)", "",
        f"![initial poses by {objects.axis}](poses_by_{objects.plot_name}.png)", "",
        *shortfall_lines(summaries, names),
        *cage_section(summaries, names, out),
        *objects.sections,
        common_notes(),
    ]
    write_atomically(out / "report.md", "\n".join(report) + "\n")
    return out / "report.md"


def _controller_line(params: ControllerParams) -> str:
    """The controller's settings, named, for a report."""
    name = next((k for k, v in CONTROLLERS.items() if v == params), "custom")
    band = ("none" if params.tracking_band is None
            else f"{params.tracking_band[0]} m / {params.tracking_band[1]} rad")
    clamp = (f"{params.max_translation} m / {params.max_rotation} rad / {params.max_joint} rad"
             if params.clamp else "none")
    return (f"Controller `{name}`: alpha {params.gain}, delta {params.delta}, "
            f"W = {tuple(params.weights)}, goal of d, c, r: {params.goal}, step clamp {clamp}, "
            f"tracking band {band}, stop after {params.window} iterations with a winding "
            f"increase below {params.min_increase}.")


def _settings(points: int, noise: float, seed: int, config: Procedure1Config,
              max_hypotheses: int | None, what: str = "object") -> str:
    loops, planning = config.grasp.loops, config.grasp.planning
    voids = ("enclosed voids filled" if loops.fill_voids else "enclosed voids kept (raw complex)")
    persistence = ("" if loops.min_persistence is None else
                   f", loops with death / birth below {loops.min_persistence} dropped (tears; "
                   "the most persistent is kept)")
    scale = (f"{loops.max_edge} m" if not isinstance(loops.max_edge, str) else
             "2.5 x the median distance to the 6th nearest neighbour"
             if loops.max_edge == "spacing"
             else "2.5 x each edge's own distance to the 6th nearest neighbour"
             if loops.max_edge == "local"
             else "chosen from H1 persistence")
    return (f"{points} points, Gaussian noise sigma {noise} m, seed {seed}; max edge "
            f"{scale}, {voids}{persistence}; obstruction clearance "
            f"{planning.clearance} m; hand-size rule: loops shorter than "
            f"{planning.min_loop_length:.3f} m rejected"
            + (f"; at most {max_hypotheses} hypotheses per {what} (evenly spaced)"
               if max_hypotheses else "") + ".")


def cup_scale(out: str | Path, *, workers: int = 2, points: int = 1000, seed: int = 0,
              max_hypotheses: int | None = None, recordings: int = 1,
              scales=CUP_SCALES, cage: bool = False,
              controller: ControllerParams | None = None, finish: str = "best-of",
              base: Procedure1Config | None = None) -> Path:
    """Figs. 6-7: the cup at 40 %..140 %, ~1000 points, no noise. ``base``: the settings to
    start from (None: the defaults), as every experiment takes them."""
    config = override(base or Procedure1Config(), max_hypotheses=max_hypotheses, cage=cage,
                     **PAPER_STEPS_ONLY, controller=controller or ControllerParams(), finish=finish)
    specs = [ExperimentSpec(f"cup_{int(round(100 * s))}", "cup", s, points, 0.0) for s in scales]
    paper = {spec.label: {"loops": PAPER_CUP_SCALE["loops"][s],
                          "initial_poses": PAPER_CUP_SCALE["initial_poses"].get(s, "11-15"),
                          "rejected": PAPER_CUP_SCALE["rejected"][s],
                          "notes": PAPER_CUP_SCALE["notes"].get(s, "")}
             for s, spec in zip(scales, specs)}
    objects = ObjectSet("Cup scale (paper Figs. 6-7)", "Cup scale", "scale", "scale", specs,
                        paper, _settings(points, 0.0, seed, config, max_hypotheses, "size"),
                        [f"The cup at {', '.join(f'{100 * s:.0f} %' for s in scales)}."],
                        "cf. paper Fig. 7")
    return run_object_set(out, objects, config, workers, seed=seed, recordings=recordings)


def five_objects(out: str | Path, *, workers: int = 2, points: int = DEFAULT_POINTS,
                 noise: float = PAPER_NOISE,
                 seed: int = 0, max_hypotheses: int | None = None, recordings: int = 2,
                 objects=FIVE_OBJECTS, cage: bool = False,
                 controller: ControllerParams | None = None, finish: str = "best-of",
                 ablation: str | Path | None = None,
                 base: Procedure1Config | None = None) -> Path:
    """Figs. 5, 8, 9: chair, scissors, double torus, toy, cup; 2100 points, 0.3 cm noise.

    Args:
        ablation: a controller-ablation folder (experiments.ablation) whose table, read
            back from its result files, goes into the report.
    """
    config = override(base or Procedure1Config(), max_hypotheses=max_hypotheses, cage=cage,
                     **PAPER_STEPS_ONLY, controller=controller or ControllerParams(), finish=finish)
    specs = [ExperimentSpec(n, n, 1.0, points, noise) for n in objects]
    paper = {n: {"loops": PAPER_FIVE["loops"][n], "initial_poses": PAPER_FIVE["initial_poses"][n],
                 "notes": f"GLI > 1.0: {PAPER_FIVE['gli_above_1'][n]}"} for n in objects}
    return run_object_set(out, ObjectSet(
        "Five objects (paper Figs. 5, 8, 9)", "Five objects", "object", "object", specs, paper,
        _settings(points, noise, seed, config, max_hypotheses), figure="cf. paper Fig. 9",
        sections=_ablation_section(ablation)), config, workers, seed=seed, recordings=recordings)


def _ablation_section(folder: str | Path | None) -> list[str]:
    """The controller ablation's table, read back from its result files, for a report."""
    from .ablation import ABLATION_ROWS, ablation_table, read_ablation

    if folder is None:
        return []
    folder = Path(folder)
    rows = [r for r in ABLATION_ROWS if (folder / r).is_dir()]
    if not rows:
        raise FileNotFoundError(f"{folder}: no controller-ablation results (run "
                                "`holegrasp experiment controller-ablation` first)")
    objects = sorted({p.parent.name for p in folder.glob(f"{rows[0]}/*/hypotheses.json")})
    table = read_ablation(folder, rows, objects)
    count = table[rows[0]]["all"]["simulated"]
    return ["## Controller ablation", "",
            f"The same {count} hypotheses (evenly spaced over the five objects) under each "
            f"controller configuration, cage-tested (from `{folder.name}/`):", "",
            *ablation_table(table), ""]


def real_objects(out: str | Path, *, workers: int = 2, points: int = DEFAULT_POINTS,
                 noise: float = PAPER_NOISE,
                 seed: int = 0, max_hypotheses: int | None = None, recordings: int = 2,
                 objects=REAL_OBJECTS, cage: bool = False,
                 controller: ControllerParams | None = None, finish: str = "best-of",
                 approach_fallback: bool = False,
                 base: Procedure1Config | None = None) -> Path:
    """Procedure 1 on the third-party meshes (objects.third_party), as they come, at the
    five-objects settings: 2100 points, 0.3 cm noise, the default complex scale; with
    ``approach_fallback``, obstructed approaches turned in the segment's plane (see
    GraspConfig)."""
    config = override(base or Procedure1Config(), max_hypotheses=max_hypotheses, cage=cage,
                     **PAPER_STEPS_ONLY, controller=controller or ControllerParams(), finish=finish,
                     approach_fallback=approach_fallback)
    specs = [ExperimentSpec(n, n, THIRD_PARTY_OBJECTS[n].scale, points, noise, True)
             for n in objects]
    intro = ["Meshes made by no one here, read from the packages that ship them, each at one "
             "uniform scale and otherwise as they come:", "",
             "| object | source | licence | scale |", "|---|---|---|---|",
             *[f"| {n} | {THIRD_PARTY_OBJECTS[n].source} (`{THIRD_PARTY_OBJECTS[n].path}`) "
               f"| {THIRD_PARTY_OBJECTS[n].licence} | x{THIRD_PARTY_OBJECTS[n].scale:g} |"
               for n in objects], ""]
    return run_object_set(out, ObjectSet(
        "Third-party objects", "Third-party objects", "object", "object", specs, {},
        _settings(points, noise, seed, config, max_hypotheses), intro), config, workers, seed=seed,
        recordings=recordings)
