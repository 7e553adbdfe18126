"""The controller ablation: the paper's controller, ours, and ours with each of its
changes taken out, on the five objects, with the physics cage test.

Every row runs Procedure 1 on the same evenly spaced hypotheses of each object (the
plans do not depend on the controller), so the rows differ in the controller alone.
The table is read back from the result files.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..config import load_config, override
from ..evaluation.records import HypothesisRecord
from ..objects import make_object, sample_surface
from ..objects.cache import write_atomically
from ..objects.sampling import DEFAULT_POINTS, PAPER_NOISE, SamplingParams
from ..procedure1 import Procedure1Config, run_procedure1
from ..procedure1.config import PAPER_STEPS_ONLY
from ..provenance import provenance, provenance_line
from ..reports.report import fmt
from ..runs.store import read_records
from .methods import SCENARIOS

#: The rows, in the table's order (names of grasping.task_map.CONTROLLERS).
ABLATION_ROWS = ("paper", "paper-eq5", "ours", "ours-with-band", "ours-no-clamp")
ROW_LABELS = {
    "paper": "paper = ours without W (plain J^T, goal 0 for d, c, r, step clamp)",
    "paper-eq5": "paper, Eq. 5 as printed (d, c, r carry no error)",
    "ours": "ours (the paper + W)",
    "ours-with-band": "ours with a tracking band (2 cm / 0.15 rad)",
    "ours-no-clamp": "ours without the step clamp",
}


#: Hypotheses per object of the ablation (evenly spaced), as the committed run has them.
ABLATION_HYPOTHESES = 8


def row_config(row: str, defaults: Procedure1Config) -> Procedure1Config:
    """A row's settings: its named scenario ``ablation-ROW`` of :data:`~.methods.SCENARIOS`
    (the controller's grasp alone, so that the rows differ in the controller only) applied to
    ``defaults``."""
    if row not in ABLATION_ROWS:
        raise ValueError(f"unknown ablation row {row!r}; the rows are {', '.join(ABLATION_ROWS)}")
    return load_config(SCENARIOS, Procedure1Config, scenario_name=f"ablation-{row}",
                       defaults=defaults)


def controller_ablation(out: str | Path, *, objects=("chair", "scissors", "double_torus", "toy",
                                                  "cup"),
                        rows=ABLATION_ROWS, max_hypotheses: int | None = ABLATION_HYPOTHESES,
                        cage: bool = True, workers: int = 2, points: int = DEFAULT_POINTS,
                        noise: float = PAPER_NOISE, seed: int = 0,
                        base: Procedure1Config | None = None) -> Path:
    """Run the ablation; writes ``<row>/<object>/hypotheses.json``, ``ablation.json``
    and ``report.md`` under ``out``. Returns the report's path. ``base``: the settings every
    row starts from (None: the defaults)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    clouds = {}
    for name in objects:
        mesh = make_object(name)
        clouds[name] = (sample_surface(mesh, points, noise, seed), mesh)
    defaults = override(base or Procedure1Config(), max_hypotheses=max_hypotheses, cage=cage,
                       sampling=SamplingParams(points, noise, seed), **PAPER_STEPS_ONLY)
    for row in rows:
        config = row_config(row, defaults)
        for name, (pts, mesh) in clouds.items():
            run_procedure1(pts, mesh, out / row / name, config=config, workers=workers,
                           label=f"{row} {name}")
    table = read_ablation(out, rows, objects)
    write_atomically(out / "ablation.json", json.dumps({**table, "provenance": provenance()},
                                                  indent=1))
    settings = (f"{points} points, noise {noise} m, seed {seed}; "
                + (f"the same {max_hypotheses} evenly spaced accepted hypotheses per object"
                   if max_hypotheses else "every accepted hypothesis")
                + (", each cage-tested" if cage else "") + "; each row the controller's "
                "grasp alone (`--finish controller`), so the rows differ in the controller "
                "only.")
    write_atomically(out / "report.md", "\n".join(
        ["# Controller ablation", "", settings, "", provenance_line(), "",
         *ablation_table(table), ""]) + "\n")
    return out / "report.md"


def read_ablation(out: Path, rows, objects) -> dict:
    """Per row and object (and pooled): the figures of the table, from the result files."""
    table: dict = {}
    for row in rows:
        table[row] = {}
        pooled: list[HypothesisRecord] = []
        for name in objects:
            path = Path(out) / row / name / "hypotheses.json"
            if not path.exists():
                continue
            sims = [h for h in read_records(path) if h.simulated]
            table[row][name] = row_figures(sims)
            pooled += sims
        table[row]["all"] = row_figures(pooled)
    return table


def row_figures(sims: list[HypothesisRecord]) -> dict:
    """The figures of simulated hypotheses: GLI shares, cage rate, time, penetration."""
    gli = np.array([h.max_linking for h in sims])
    caged = [h.caged_without_friction for h in sims if h.cage is not None]
    return {
        "simulated": len(sims),
        "share_075": float((gli >= 0.75).mean()) if len(gli) else None,
        "share_100": float((gli >= 1.0).mean()) if len(gli) else None,
        "cage_rate": float(np.mean(caged)) if caged else None,
        "wall_per_hypothesis": float(np.mean([h.wall_time for h in sims])) if sims else None,
        "median_wall": float(np.median([h.wall_time for h in sims])) if sims else None,
        "penetration_mm": float(np.median([h.penetration_estimate_mm for h in sims]))
        if sims else None,
    }


def ablation_table(table: dict) -> list[str]:
    """Markdown: one line per row, pooled over the objects, then per object."""
    objects = [k for k in next(iter(table.values())) if k != "all"]
    head = ("| controller | GLI >= 0.75 | GLI >= 1.0 | caged | wall s / hypothesis | "
            "median penetration mm | " + " | ".join(f"{n} (0.75 / 1.0 / caged)"
                                                     for n in objects) + " |")
    lines = [head, "|" + "---|" * (6 + len(objects))]
    for row, per in table.items():
        a = per["all"]
        cells = [ROW_LABELS.get(row, row), fmt(a["share_075"], True), fmt(a["share_100"], True),
                 fmt(a["cage_rate"], True), fmt(a["wall_per_hypothesis"]),
                 fmt(a["penetration_mm"])]
        cells += [f"{fmt(per[n]['share_075'], True)} / {fmt(per[n]['share_100'], True)} / "
                  f"{fmt(per[n]['cage_rate'], True)}" for n in objects]
        lines.append("| " + " | ".join(cells) + " |")
    return lines
