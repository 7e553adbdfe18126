"""The caging benchmark: Procedure 1 at default settings on every third-party object of
objects/benchmark (see objects.caging_set), every simulated grasp validated twice.

- ``cage``: our cage test without friction, fingers locked (evaluation.protocols.cage_protocol);
- ``dexgraspbench``: DexGraspBench's protocol in Drake (friction 0.6, the hand holding with
  its motors, +-x, +-y, +-z at 10 m/s^2 x mass for 2 s, fail at >= 10 cm).

Mass rule: for the cage test, 600 kg/m^3 of the object's solid (the closed mesh, or the
voxel solid of an open one: objects.mass); for DexGraspBench, 100 g whatever the object, as
DexGraspBench sets it, the inertia following the same solid. Per object: *solved* = the
best-ranked grasp (highest escape load, then max GLI: the ranking Procedure 1 gives a user)
passes; *any* = at least one passes. Shares come with Wilson 95 % intervals. Every
object's results are resumable, like a batch's.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..config import override, table_under
from ..errors import UnknownObjectError, one_line
from ..evaluation.ranking import ranked
from ..evaluation.records import HypothesisRecord
from ..objects.caging_set import benchmark_objects, load_benchmark_mesh
from ..objects.mass import mass_properties
from ..objects.object_pose import FILE_POSE, POSE_FILE, ObjectPose, object_pose
from ..objects.sampling import (
    PAPER_NOISE,
    SamplingParams,
    sample_mesh,
)
from ..procedure1 import (
    Procedure1Config,
    Procedure1Result,
    plan_procedure1,
    record_best,
    run_planned,
)
from ..reports.report import BLOCKED_DISTANCE
from ..runs.executors import Executor
from ..topology.linking import LINKED_GLI
from .budget_curve import anytime_points
from .caging_figures import PICK, PROTOCOLS
from .caging_report import thumbnail, write_benchmark_report
from .user_objects import UserObject, read_user_object, user_objects

log = logging.getLogger(__name__)

BENCHMARK_HYPOTHESES = 30  # per object, evenly spaced over its accepted hypotheses


@dataclass
class _Planned:
    name: str
    obj: object
    mesh: object
    points: np.ndarray
    plan: object
    mass: object
    config: Procedure1Config
    pose: ObjectPose = FILE_POSE


def grasp_outcome(record: HypothesisRecord, protocol: str) -> str:
    """Why a simulated grasp passed or failed ``protocol``: "held", "blocked" (the hand
    stopped short of its target), "unlinked" (it reached it, max GLI < 0.75) or "escaped"
    (linked, yet the object got away)."""
    if record.held(protocol):
        return "held"
    if record.max_linking < LINKED_GLI:
        return "blocked" if (record.palm_to_target_m or 0.0) > BLOCKED_DISTANCE \
            else "unlinked"
    return "escaped"


def object_row(name: str, obj, result: Procedure1Result | None, error: str | None,
               *, mass=None) -> dict:
    """One object's figures (JSON-ready); ``result`` None when nothing could run;
    ``mass`` its objects.mass.MassProperties."""
    row = {"object": name, "package": obj.dist, "version": obj.version, "path": obj.path,
           "licence": obj.licence, "kind": obj.kind, "scale": obj.scale,
           "genus_voxel": obj.genus_voxel, "procedural": obj.procedural,
           "extents_m": list(obj.extents_m), "error": error,
           "mass_kg": None if mass is None else mass.mass,
           "mass_rule": None if mass is None else mass.rule}
    if result is None:
        return {**row, "status": "not run", "simulated": 0, "why_nothing": error}
    hyps = [r for r in result.records if r.segment is not None]
    sim = [r for r in result.simulated if r.validation]
    row.update(status="done", loops=len(result.loops), resolution=result.resolution,
               graspable_loops=sum(1 for lp in result.loops if lp.accepted),
               initial_poses=len(hyps), rejected=sum(1 for r in hyps if not r.accepted),
               simulated=len(sim), failed=sum(1 for r in hyps if r.failed),
               gli=[r.max_linking for r in sim],
               loop_notes=[f"loop {lp.loop}: {lp.reason if not lp.accepted else lp.approach}"
                           for lp in result.loops if not lp.accepted or lp.approach])
    if not sim:
        row["why_nothing"] = result.why_nothing()
    best = ranked(sim)[0] if sim else None
    by_gli = max(sim, key=lambda r: r.max_linking) if sim else None
    row["best"] = best.key if best else None
    ran_pick = bool(sim) and all(PICK in r.validation for r in sim)
    for p in PROTOCOLS + ((PICK,) if ran_pick else ()):
        outcomes = [grasp_outcome(r, p) for r in sim]
        row[p] = {"solved": bool(best and best.held(p)),
                  "solved_by_gli": bool(by_gli and by_gli.held(p)),
                  "any": "held" in outcomes, "held": outcomes.count("held"),
                  "modes": {m: outcomes.count(m)
                            for m in ("held", "blocked", "unlinked", "escaped")},
                  "wall_s": float(sum(r.validation[p].wall_time for r in sim))}
    row["grasp_wall_s"] = float(sum(r.wall_time for r in sim))
    row["gli_caged"] = [[r.max_linking, r.held("cage")] for r in sim]
    row["load_caged"] = [[r.load_g, r.held("cage")] for r in sim]
    row["grasp_sim_s"] = float(sum(r.spent_sim_time for r in sim))
    row["score_sim_s"] = float(sum(r.escape_load.simulated_time if r.escape_load else 0.0
                                   for r in sim))
    row["first_hold"] = first_hold(sim, result.timings.get("plan", 0.0))
    if result.grip is not None:
        row["grip"] = grip_row(result.grip)
    if result.search is not None:
        row["search"] = result.search
    tested = [r for r in sim if r.confirmed is not None]
    row["confirmation"] = {"tested": len(tested), "caged": sum(bool(r.confirmed) for r in tested),
                           "sim_s": float(sum(r.confirmation_cost() for r in tested)),
                           "test": "pick" if any(r.pick_check for r in tested) else "cage"}
    by_key = {r.key: r for r in sim}
    row["anytime"] = anytime_points([by_key[k] for k in result.run_order if k in by_key],
                                    result.grip)
    return row


def grip_row(grip: HypothesisRecord) -> dict:
    """What a benchmark row says of an object's force-closure grip (no cage)."""
    search = grip.grip or {}
    return {"key": grip.key, "simulated": grip.simulated, "reason": grip.reason,
            "epsilon": search.get("epsilon"), "attempts": search.get("attempts"),
            "sim_s": search.get("simulated_time"), "wall_s": search.get("wall_time"),
            "max_linking": grip.max_linking, "top_down": "curl_deg" in search,
            "held": {name: r.held for name, r in (grip.validation or {}).items()}}


def first_hold(records: list[HypothesisRecord], plan_time: float) -> dict | None:
    """The time to the first grasp that holds (frictionless cage), walking the hypotheses in
    the run's order (loop by loop, segment by segment) and summing what Procedure 1 spent on
    each (:meth:`~drake_holegrasp.evaluation.records.HypothesisRecord.run_cost`), serially
    on one core, the plan included; None if none holds. Returns {"sim_s", "wall_s",
    "hypotheses"} (how many it took)."""
    sim, wall = 0.0, plan_time
    for k, r in enumerate(records, 1):
        cost = r.run_cost()
        sim, wall = sim + cost[0], wall + cost[1]
        if r.held("cage"):
            return {"sim_s": sim, "wall_s": wall, "hypotheses": k}
    return None


def _plan_objects(objects, config: Procedure1Config, out: Path, rows: dict, *,
                  table: bool, pose: str | tuple = POSE_FILE) -> list[_Planned]:
    """Read, turn (the set's objects, as ``pose`` says; a manifest's entry says its own),
    sample (as ``config.grasp.sampling`` says) and plan every object (each on its table with
    ``table``), with its thumbnail; an object that cannot be read or planned gets its row in
    ``rows``."""
    sampling = config.grasp.sampling
    planned = []
    for obj in objects:
        mesh = None
        try:
            if isinstance(obj, UserObject):  # read as a batch reads its manifest
                obj, mesh, points, own, mass = read_user_object(
                    obj, config, table_under=table_under if table else None)
                planned.append(_Planned(obj.name, obj, mesh, points,
                                        plan_procedure1(points, own, obj.name), mass, own,
                                        obj.pose))
                thumbnail(obj.name, mesh, out)
                continue
            mesh = load_benchmark_mesh(obj)
            turned = object_pose(pose, mesh)
            turned.turn(mesh)
            points = sample_mesh(mesh, config.grasp.planning.finger_thickness,
                                 points=sampling.points, noise=sampling.noise,
                                 seed=sampling.seed, cap=sampling.points_cap).points
            own = (override(config, table=table_under(mesh.vertices), pick=True) if table
                   else config)
            planned.append(_Planned(obj.name, obj, mesh, points,
                                    plan_procedure1(points, own, obj.name),
                                    mass_properties(mesh, config.test.density), own, turned))
        except Exception as exc:  # noqa: BLE001  (recorded with its reason; the run goes on)
            log.warning("%s: not run: %s", obj.name, one_line(exc))
            rows[obj.name] = object_row(obj.name, obj, None, one_line(exc))
        thumbnail(obj.name, mesh, out)
    return planned


def _chosen(names: list[str] | None, objects_from: str | Path | None) -> list:
    """The objects of the set (or the manifest) a run names, in the set's order.

    Raises:
        UnknownObjectError: a name not in it, with the names there are (and, for what looks
            like a file, where files go).
    """
    every = user_objects(objects_from) if objects_from else benchmark_objects()
    objects = [o for o in every if names is None or o.name in names]
    unknown = sorted(set(names or ()) - {o.name for o in objects})
    if unknown:
        files = [n for n in unknown if Path(n).suffix or Path(n).exists()]
        hint = ("; a file of your own goes in a manifest (file, units, mass each), run with "
                "--objects-from MANIFEST.yaml" if files and not objects_from else "")
        raise UnknownObjectError(f"not in the {'manifest' if objects_from else 'benchmark'}: "
                                 f"{', '.join(unknown)}; its objects are: "
                                 f"{', '.join(o.name for o in every)}{hint}")
    return objects


def benchmark_experiment(out: str | Path, executor: Executor,
                         *, max_hypotheses: int | None = BENCHMARK_HYPOTHESES,
                         points: int | None = None, noise: float = PAPER_NOISE, seed: int = 0,
                         names: list[str] | None = None, record: bool = True,
                         progress: bool = True, retry_failed: bool = False,
                         hypothesis_timeout: float | None = None,
                         base: Procedure1Config | None = None, table: bool = False,
                         objects_from: str | Path | None = None,
                         object_pose: str | tuple = POSE_FILE) -> Path:
    """Run the benchmark into ``out`` (resumable); returns the path of ``report.md``.

    Args:
        executor: the engine (process pool or Dask) that simulates the hypotheses.
        max_hypotheses: per object (None: all of them).
        points: points per cloud; None (the default, as for any mesh input): as many as
            show every finger-sized hole (objects.sampling.sample_to_show_holes).
        names: a subset of the manifest's objects (default: all).
        record: write the best grasp's Meshcat recording and plot per object.
        retry_failed, hypothesis_timeout: as for a batch (Procedure1Config).
        base: the settings to start from (None: the defaults).
        table: every object on a table under its lowest point, and the pick test
            (``pick_protocol``) beside the two protocols.
        objects_from: a manifest of objects of your own (procedure1.manifest) to run
            instead of the built-in set (experiments.user_objects).
        object_pose: how the set's objects are turned into the world
            (``objects.object_pose``; "settled": each in the resting pose nearest its
            file's); a manifest's entries say their own.
    """
    started = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    config = override(base or Procedure1Config(), max_hypotheses=max_hypotheses, validate=True,
                     retry_failed=retry_failed, hypothesis_timeout=hypothesis_timeout,
                     sampling=SamplingParams(points, noise, seed))
    objects = _chosen(names, objects_from)
    rows: dict[str, dict] = {}
    planned = _plan_objects(objects, config, out, rows, table=table, pose=object_pose)
    total = sum(len(p.plan.tasks) for p in planned)
    with tqdm(total=total, desc=f"benchmark, {len(planned)} objects", unit="grasp",
              disable=not progress) as bar:
        for p in planned:
            try:
                result = run_planned(p.plan, p.points, p.mesh, out / p.name, config=p.config,
                                     executor=executor, progress=bar, label=p.name,
                                     X_WO=p.pose.X_WO)
            except Exception as exc:  # noqa: BLE001
                log.warning("%s: not run: %s", p.name, one_line(exc))
                rows[p.name] = object_row(p.name, p.obj, None, one_line(exc))
                continue
            rows[p.name] = object_row(p.name, p.obj, result, None, mass=p.mass)
            rows[p.name]["points"] = len(p.points)
            rows[p.name]["object_pose"] = p.pose.to_json()
            if record and (result.simulated or (result.grip and result.grip.simulated)):
                rows[p.name]["recording"] = [
                    str(path.relative_to(out)) for path in
                    record_best(p.points, p.mesh, result, out / p.name, count=1,
                                config=p.config)]
    ordered = [rows[o.name] for o in objects if o.name in rows]
    return write_benchmark_report(out, ordered, config, points, noise=noise, seed=seed,
                                  source=None if objects_from is None else Path(objects_from),
                                  wall_s=time.perf_counter() - started)

