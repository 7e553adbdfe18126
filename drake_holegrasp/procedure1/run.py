"""Procedure 1: every grasp hypothesis of an object, in parallel and resumable.

For each loop that passes the hand-size rule and each of its segments: the
starting pose, the obstruction test (:mod:`.plan`), then (if accepted) the full diagram run
(controller + auto-grasp) and its score (:mod:`.worker`); then, as the run's settings ask,
the grasp search, the confirmation of the top-ranked grasps and the force-closure grip
(:mod:`.steps`). Each finished hypothesis is stored
in the folder's database at once (:mod:`drake_holegrasp.runs.store`), so an interrupted run loses at
most the hypotheses in flight; a rerun skips what is there (if it asks for the
set-up the folder was run with, see :mod:`drake_holegrasp.runs.folder`). Results are sorted by
(loop, segment), so they do not depend on the number of workers.
"""

from __future__ import annotations

import csv
import io
import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh
from tqdm import tqdm

from ..config import check_table
from ..errors import SettingError
from ..evaluation.loop_record import LoopRecord
from ..evaluation.ranking import ranked
from ..evaluation.records import HypothesisRecord
from ..evaluation.rest import warn_unless_at_rest
from ..objects.cache import write_atomically
from ..provenance import provenance
from ..runs.executors import Executor, closed_after, make_executor
from ..runs.folder import run_setup
from ..runs.store import RunStore
from .config import Procedure1Config
from .export import write_grasps
from .finishes import record_config
from .grip import record_grip
from .plan import Procedure1Plan, plan_procedure1, task_key
from .search import run_keys
from .steps import simulate_plan
from .worker import WorkerSetup

log = logging.getLogger(__name__)


CSV_FIELDS = ("key", "loop", "segment", "accepted", "failed", "reason", "finish",
              "escape_load_g", "max_linking", "linking_1",
              "linking_2", "winding_1", "winding_2", "fingers_in_contact",
              "penetration_estimate_mm", "controller_iterations", "sim_time", "wall_time",
              "caged_without_friction", "caged_with_friction", "kind")


@dataclass
class Procedure1Result:
    """Procedure 1's records, and the loops they were planned on.

    Attributes:
        records: one per hypothesis.
        loops: per loop, its verdict and points.
        betti: the complex's Betti numbers.
        timings: seconds.
        loop_set: the LoopSet itself, computed once and passed on (recordings reuse it).
        resolution: the complex's scale against the finger (grasping.hypotheses.
            HoleResolution, JSON-ready).
        not_run: accepted hypotheses the run left out (``max_hypotheses``).
        grip: the force-closure grip (procedure1.grip), when no grasp was linked and the
            config asks for it; never one of ``records``, never a cage.
        search: the grasp search's summary (procedure1.search.SearchSummary), None if it
            did not run; its variants are among ``records``.
        run_order: the keys of the hypotheses run, in the order the run took them (the
            planned ones, then the search's variants); ``records`` are sorted by key.
        table_rest: with a table, whether the object rests on it as placed
            (evaluation.rest.RestCheck, JSON-ready); None without one.
    """

    records: list[HypothesisRecord]
    loops: list[LoopRecord]
    betti: tuple
    timings: dict = field(default_factory=dict)
    loop_set: object = None
    resolution: dict | None = None
    not_run: int = 0
    grip: HypothesisRecord | None = None
    search: dict | None = None
    run_order: list[str] = field(default_factory=list)
    table_rest: dict | None = None

    def why_nothing(self) -> str | None:
        """Why no grasp was simulated, in words (None if one was): no loop, no loop a hand
        can use (the hand-size rule's reasons, with the numbers), every approach obstructed,
        or every simulation failed."""
        if self.simulated:
            return None
        if not self.loops:
            note = (self.resolution or {}).get("note")
            return "no loop" + (f" ({note})" if note else "")
        if not any(lp.accepted for lp in self.loops):
            reasons = sorted({lp.reason for lp in self.loops if lp.reason})
            return "no loop a hand can use: " + "; ".join(reasons)
        hyps = [r for r in self.records if r.segment is not None]
        if hyps and all(not r.accepted for r in hyps):
            return f"every approach obstructed ({len(hyps)} of {len(hyps)})"
        return "every simulated hypothesis failed (error or timeout)"

    @property
    def accepted(self) -> list[dict]:
        return [r for r in self.records if r.accepted]

    @property
    def simulated(self) -> list[dict]:
        return [r for r in self.records if r.simulated]


# -- orchestration -----------------------------------------------------------------
def run_procedure1(
    points: np.ndarray,
    mesh: trimesh.Trimesh,
    out_dir: str | Path,
    *,
    config: Procedure1Config | None = None,
    workers: int = 2,
    executor: Executor | None = None,
    progress: bool = True,
    label: str = "hypotheses",
    X_WO: np.ndarray | None = None,
) -> Procedure1Result:
    """All grasp hypotheses of an object (Procedure 1).

    Args:
        points: (N, 3) the object's cloud; mesh: its watertight mesh (same frame).
        out_dir: where ``hypotheses.jsonl``, ``hypotheses.json`` and ``.csv`` go.
        config: parameters.
        workers: processes (1 = in this process).
        executor: an engine to use instead of the default for ``workers``.
        progress: show a progress bar.
        X_WO: (4, 4) the pose in this world of the frame the grasps are exported in (the
            input file's, where ``points`` and ``mesh`` were turned from it, as
            ``objects.resolve_input``'s ``pose`` does; None: the identity).

    Example:
        >>> import tempfile
        >>> from drake_holegrasp.config import override
        >>> from drake_holegrasp.evaluation.ranking import ranked
        >>> from drake_holegrasp.objects import make_object, sample_surface
        >>> mesh = make_object("torus")
        >>> points = sample_surface(mesh, 2100, noise=0.003, seed=0)
        >>> config = override(Procedure1Config(), max_hypotheses=1)
        >>> result = run_procedure1(points, mesh, tempfile.mkdtemp(), config=config, workers=1,
        ...                         progress=False)
        >>> ranked(result.records)[0].load_g  # the best holds the full escape load, 4 x g
        4.0
    """
    config = config or Procedure1Config()
    plan = plan_procedure1(points, config, label)
    if executor is not None:
        return run_planned(plan, points, mesh, out_dir, config=config, executor=executor,
                           progress=progress, label=label, X_WO=X_WO)
    with closed_after(make_executor(workers)) as own:
        return run_planned(plan, points, mesh, out_dir, config=config, executor=own,
                           progress=progress, label=label, X_WO=X_WO)


def run_planned(plan: Procedure1Plan, points: np.ndarray, mesh: trimesh.Trimesh,
                out_dir: str | Path, *, config: Procedure1Config, executor: Executor,
                progress: bool | tqdm = True, label: str = "hypotheses",
                X_WO: np.ndarray | None = None) -> Procedure1Result:
    """Simulate a plan's tasks (resuming from ``hypotheses.jsonl``) and write the results.

    Args:
        progress: show a progress bar, or a tqdm bar to advance (a batch's, over all
            its objects).
        X_WO: as :func:`run_procedure1`'s.
    """
    t0 = time.perf_counter()
    check_table(config.grasp.scene.table, mesh.vertices)
    if config.test.pick and config.grasp.scene.table is None:
        raise SettingError("the pick test lifts the object from its table: set the table "
                           "(--table, or scene.table) or leave pick off")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    loops, tasks = plan.loops, plan.tasks
    tests = config.test
    rest = warn_unless_at_rest(mesh, config.grasp.scene.table, density=tests.density,
                               label=label)
    setup = run_setup(config.grasp.to_json(), tests.cage, tests.object_mass, points,
                      vertices=mesh.vertices, faces=mesh.faces,
                      loops=[lp.vertices for lp in loops.loops],
                      validation=tests.density if tests.validate else None,
                      procedure=config.procedure_settings())
    initargs = (WorkerSetup(np.asarray(points), np.asarray(mesh.vertices),
                            np.asarray(mesh.faces), loops, config),)
    with RunStore(out, setup, retry_failed=config.run.retry_failed,
                  keys=run_keys([task_key(t) for t in tasks])) as store:
        try:
            hypotheses, search, grip = simulate_plan(
                plan, points, store, executor=executor, initargs=initargs, config=config,
                progress=progress, label=label)
        finally:
            store.export()
    records = plan.records + hypotheses
    records.sort(key=lambda r: (r.loop, -1 if r.segment is None else r.segment, r.key))
    loop_docs = [LoopRecord(v.loop, v.length, v.accepted, v.graspable,
                            (loops.loops[v.loop].hole.to_json()
                             if loops.loops[v.loop].hole is not None else None),
                            v.reason, list(loops.loops[v.loop].persistence),
                            loops.loops[v.loop].points.tolist(),
                            plan.approach_notes.get(v.loop)) for v in plan.verdicts]
    timings = {"plan": plan.plan_time, "total": plan.plan_time + time.perf_counter() - t0}
    result = Procedure1Result(records, loop_docs, loops.betti, timings, loops,
                              plan.resolution.to_json() if plan.resolution else None,
                              not_run=plan.not_run, grip=grip,
                              search=None if search is None else search.to_json(),
                              run_order=[r.key for r in hypotheses],
                              table_rest=None if rest is None else rest.to_json())
    write_results(out, result, config, X_WO=X_WO)
    write_grasps(out, result.records + ([grip] if grip is not None else []), config, mesh,
                 label=label, X_WO=X_WO)
    return result


def _csv_row(r: HypothesisRecord) -> dict:
    lk = r.linking or [None, None]
    wd = r.windings or [None, None]
    return {"key": r.key, "loop": r.loop, "segment": r.segment,
            "accepted": r.accepted, "failed": r.failed, "reason": r.reason,
            "finish": r.finish, "escape_load_g": r.load_g,
            "max_linking": r.max_linking, "linking_1": lk[0], "linking_2": lk[1],
            "winding_1": wd[0], "winding_2": wd[1],
            "fingers_in_contact": r.fingers_in_contact,
            "penetration_estimate_mm": r.penetration_estimate_mm,
            "controller_iterations": r.controller_iterations,
            "sim_time": r.sim_time, "wall_time": r.wall_time,
            "caged_without_friction": r.caged_without_friction,
            "caged_with_friction": r.caged_with_friction, "kind": r.kind or "cage"}


def write_results(out: Path, result: Procedure1Result, config: Procedure1Config, *,
                  X_WO: np.ndarray | None = None) -> None:
    """Write a run's ``hypotheses.json`` and ``hypotheses.csv`` (atomically); ``X_WO``, the
    turn of an object turned into the world (``--object-pose``), goes in beside the records,
    which are in the world."""
    doc = {"config": config.to_json(), "provenance": provenance(),
           "betti": list(result.betti), "resolution": result.resolution,
           "loops": [lp.to_json() for lp in result.loops],
           "hypotheses": [r.to_json() for r in result.records], "timings": result.timings}
    if result.table_rest is not None:
        doc["table_rest"] = result.table_rest
    if X_WO is not None and not np.allclose(X_WO, np.eye(4)):
        doc["X_WO"] = np.asarray(X_WO, float).tolist()
    if result.grip is not None:
        doc["force_closure"] = result.grip.to_json()
    if result.search is not None:
        doc["search"] = result.search
    # Replaced atomically: a crash or a full disk leaves the last complete files.
    write_atomically(out / "hypotheses.json", json.dumps(doc, indent=1, allow_nan=False))
    table = io.StringIO(newline="")
    writer = csv.DictWriter(table, CSV_FIELDS)
    writer.writeheader()
    for r in result.records + ([result.grip] if result.grip is not None else []):
        writer.writerow(_csv_row(r))
    write_atomically(out / "hypotheses.csv", table.getvalue())


def record_best(points, mesh, result: Procedure1Result, out: Path, *, count: int = 3,
                config: Procedure1Config | None = None) -> list[Path]:
    """Re-run the ``count`` best-ranked hypotheses
    (:func:`~drake_holegrasp.evaluation.ranking.ranked`), and the force-closure grip if the
    run has one, with a Meshcat recording and a plot of the run over time (``best_KEY.html``,
    ``best_KEY.png``), on the loops, approaches and finishes Procedure 1 ran them with.
    Returns the recordings' paths."""
    from ..diagrams.grasp_run import grasp_object
    from ..reports.report import trace_plot

    config = config or Procedure1Config()
    best = ranked(result.simulated)[:count]
    loops = result.loop_set
    paths = []
    for r in best:
        path = out / f"best_{r.key}.html"
        rerun = grasp_object(points, mesh, r.loop, r.segment, loops=loops,
                          record_html=path, log_period=0.05,
                          config=record_config(r, config.grasp, mesh),
                          approach=float(np.deg2rad(r.approach_deg or 0.0)),
                          rolled=r.rolled)
        trace_plot(rerun.traces, path.with_suffix(".png"),
                   f"{r.key}: max GLI {rerun.max_linking:.2f}")
        if abs(rerun.max_linking - r.max_linking) > 1e-6:
            log.warning("the recording of %s does not replay its record: max GLI %.4f, "
                        "recorded %.4f", r.key, rerun.max_linking, r.max_linking)
        paths.append(path)
    grip = result.grip
    if count and grip is not None and grip.simulated:
        path = out / f"best_{grip.key}.html"
        rerun = record_grip(points, mesh, grip, loops, path=path, config=config.grasp)
        trace_plot(rerun.traces, path.with_suffix(".png"),
                   f"{grip.key}: force-closure grip, epsilon {grip.grip['epsilon']:.3f}")
        if rerun.final_state != grip.final_state:
            log.warning("the recording of the force-closure grip does not replay its record")
        paths.append(path)
    return paths
