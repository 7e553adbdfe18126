"""Procedure 1's worker side: one object's diagrams and grasp tester, kept per worker
process, and the run of one hypothesis (its grasp or grasps, escape load, cage test and
validations). The executors call :func:`init_worker` once per object and
:func:`run_hypothesis` per task; :mod:`.run` plans and orchestrates."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
import trimesh

from ..evaluation.ranking import hold_rank
from ..evaluation.records import AlternativeFinish, EscapeLoad, HypothesisRecord
from ..evaluation.results import ProtocolResult
from ..hand.spec import hand_spec
from .finishes import finish_config
from .grip import (
    MAX_BLOCKED,
    SpreadSearch,
    attempt_grasp,
    girth_loops,
    grip_config,
    grip_rank,
    loop_linking,
)
from .plan import task_key
from .top_down import TOP_DOWN_CURLS, hand_deepest_reach

log = logging.getLogger(__name__)
_WORKER: dict = {}


@dataclass(frozen=True)
class WorkerSetup:
    """What a worker process needs of one object (plain arrays: it is pickled to each).

    Attributes:
        points: (N, 3) the object's cloud.
        vertices, faces: (V, 3) and (F, 3) its contact mesh.
        loops: its LoopSet.
        config: the run's Procedure1Config.
    """

    points: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray
    loops: object
    config: object


def init_worker(setup: WorkerSetup) -> None:
    """Set up a worker process for one object's hypotheses (its cloud, mesh, loops and config)."""
    logging.getLogger("drake").setLevel(logging.WARNING)
    for key in [k for k in _WORKER if k.startswith("diagram_")]:
        _WORKER[key].release()  # a new object: free the last one's diagram data
    _WORKER.clear()
    _WORKER.update(points=setup.points,
                   mesh=trimesh.Trimesh(setup.vertices, setup.faces, process=False),
                   loops=setup.loops, config=setup.config)
    from ..systems.loop_extractor import remember_loops  # Drake: not at import

    remember_loops(setup.points, setup.loops)


def _diagram(finish: str, spread: float | None = None):
    """The worker's grasp diagram of this object for a finish ("controller": the run's
    config, "straight": its approach-and-close) and a pre-shape spread (None: the run's),
    built once and reused."""
    from ..diagrams.grasp_diagram import build_grasp_diagram

    w = _WORKER
    key = f"diagram_{finish}_{spread}"
    if key not in w:
        w[key] = build_grasp_diagram(w["points"], w["mesh"], loops=w["loops"],
                                     config=finish_config(w["config"].grasp, finish, spread))
    return w[key]


def _grasp(task: tuple, finish: str) -> tuple:
    """(GraspResult, its record) of one finish of a task (loop, segment, approach[, key,
    rolled[, spread]]); the record holds its escape load when the run scores grasps."""
    from ..diagrams.grasp_run import run_grasp

    w = _WORKER
    loop, segment, approach = task[:3]
    key = task_key(task)
    rolled = bool(task[4]) if len(task) > 4 else False
    spread = task[5] if len(task) > 5 else None
    result = run_grasp(_diagram(finish, spread), loop, segment, approach=approach, rolled=rolled)
    record = HypothesisRecord.of_grasp(result, key=key, finish=finish)
    if w["config"].test.score:
        record.escape_load = _escape_load(result, loop)
    return result, record


def run_hypothesis(task: tuple) -> HypothesisRecord:
    """Run one (loop, segment, approach) hypothesis on this worker's object (a grasp-search
    variant has its key, whether it is rolled and its pre-shape spread or None as a fourth,
    fifth and sixth element); returns its record."""
    loop = task[0]
    w = _WORKER
    cfg = w["config"]
    result, record = _grasp(task, "controller")
    tests = cfg.test
    if cfg.finish == "best-of" and record.load_g < tests.validation.escape_max_load:
        other, other_record = _grasp(task, "straight")
        tried = [record, other_record]
        if hold_rank(other_record) > hold_rank(record):
            result, record, other_record = other, other_record, record
        record.alternative = AlternativeFinish(
            other_record.finish, other_record.max_linking, other_record.escape_load,
            other_record.sim_time, other_record.wall_time, other_record.phase)
        record.grasp_sim_time = sum(r.sim_time for r in tried)
    else:
        record.grasp_sim_time = record.sim_time
    if tests.cage or tests.validate or tests.pick:
        held = _held(result, loop)
    if tests.cage:
        record.cage = _tester().cage_test(held, params=tests.validation)
    if tests.validate:
        record.validation = _validate(held)
    if tests.pick:
        record.validation = {**(record.validation or {}), "pick": _pick(held)}
    return record


def _pick(held) -> ProtocolResult:
    """The pick test of a finished grasp, from the run's table."""
    from ..evaluation.protocols import pick_protocol

    cfg = _WORKER["config"]
    protocol = cfg.test.validation.rule(pick_protocol(cfg.grasp.scene.table))
    return _tester().run(protocol, held)


def _held(result, loop: int):
    """A finished grasp as the tests hold it, around its loop."""
    from ..evaluation.tester import HeldGrasp

    return HeldGrasp.of(result, _WORKER["loops"].loops[loop].points,
                        _WORKER["config"].grasp.scene.hand)


def _tester():
    """The worker's grasp tester of this object (shared by the score, the cage test and the
    protocols)."""
    from ..evaluation.tester import GraspTester

    w, tests = _WORKER, _WORKER["config"].test
    if "tester" not in w:
        w["tester"] = GraspTester(w["mesh"], density=tests.density, mass=tests.object_mass)
    return w["tester"]


def _escape_load(result, loop: int) -> EscapeLoad:
    """The graded cage score of a finished grasp: the escape load in g, and the ramps run."""
    protocol = _WORKER["config"].test.validation.escape_load()
    load, runs = _tester().escape_load(protocol, _held(result, loop))
    return EscapeLoad(load, runs.outcomes, runs.simulated_time, runs.wall_time)


def _validate(held) -> dict[str, ProtocolResult]:
    """Both benchmark protocols on a finished grasp, on the worker's shared tester."""
    from ..evaluation.protocols import cage_protocol, dexgraspbench_protocol

    w = _WORKER
    if "protocols" not in w:
        rule = w["config"].test.validation.rule
        w["protocols"] = (rule(cage_protocol(_tester().mass)), rule(dexgraspbench_protocol()))
    return _tester().run_all(w["protocols"], held)


# -- the force-closure grip (procedure1.grip) ------------------------------------------
def _grip_diagram(spread_index: int, curl_index: int | None = None):
    """(diagram, a scratch plant context) of this object's grip search in one pre-shape
    (its fingers flat open, or curled as top-down curl ``curl_index`` has them), built once
    and reused; an object with no loop measures linking against its girth."""
    from ..diagrams.grasp_diagram import build_grasp_diagram

    w = _WORKER
    key = f"diagram_grip_{spread_index}_{curl_index}"
    if key not in w:
        loops = w["loops"] if w["loops"].loops else girth_loops(w["mesh"])
        grasp = w["config"].grasp
        spread = hand_spec(grasp.scene.hand).preshape_spreads[spread_index]
        curl = 0.0 if curl_index is None else _top_down_curl(curl_index)
        w[key] = build_grasp_diagram(w["points"], w["mesh"], loops=loops,
                                     config=grip_config(grasp, spread, curl, mesh=w["mesh"]),
                                     extract_loops=False)
        w[f"scratch_{key}"] = w[key].scene.plant.CreateDefaultContext()
    return w[key], w[f"scratch_{key}"]


def _top_down_curl(curl_index: int) -> float:
    """Top-down curl ``curl_index``'s finger angle (rad): its fraction of the hand's deepest
    reach (top_down.hand_deepest_reach, found once per process on the hand alone)."""
    return TOP_DOWN_CURLS[curl_index] * hand_deepest_reach(_WORKER["config"].grasp.scene.hand)


def search_grip(task: tuple) -> SpreadSearch:
    """One part of the grip search on this worker's object: attempts until ``budget``
    simulated seconds are spent. ``task``: (pre-shape index, budget, seed), and for a
    top-down part its curl's index (top_down.TOP_DOWN_CURLS) fourth; attempt k's generator is
    seeded (seed, pre-shape, k) (a top-down part's with 100 + its curl's index after), so the
    search does not depend on the number of workers."""
    from ..grasping.grasp_quality import object_centre_and_radius

    spread_index, budget, seed = task[:3]
    curl_index = task[3] if len(task) > 3 else None
    t0 = time.perf_counter()
    w = _WORKER
    g, scratch = _grip_diagram(spread_index, curl_index)
    part = SpreadSearch(hand_spec(w["config"].grasp.scene.hand).preshape_spreads[spread_index],
                        curl=g.config.controller.preshape_fingers,
                        top_down=curl_index is not None)
    stream = [] if curl_index is None else [100 + curl_index]
    centre = object_centre_and_radius(w["mesh"])
    blocked_in_a_row = 0
    while part.simulated_time < budget and blocked_in_a_row < MAX_BLOCKED:
        rng = np.random.default_rng([seed, spread_index, part.attempts, *stream])
        try:
            result, epsilon = attempt_grasp(g, w["mesh"], rng, scratch, object_frame=centre,
                                            top_down=part.top_down)
        except RuntimeError as exc:  # a simulation that fails spoils one attempt, not the part
            log.warning("grip attempt %d (pre-shape %d%s) failed: %s", part.attempts,
                        spread_index, "" if curl_index is None else f", curl {curl_index}",
                        str(exc).splitlines()[0])
            result, epsilon = None, 0.0
            part.failed += 1
        part.attempts += 1
        if result is None:
            part.blocked, blocked_in_a_row = part.blocked + 1, blocked_in_a_row + 1
            continue
        blocked_in_a_row = 0
        part.simulated_time += result.sim_time
        part.with_force_closure += int(epsilon > 0)
        if part.best is None or grip_rank(epsilon, result.contact_points) > \
                grip_rank(part.epsilon, part.best.contact_points):
            part.best, part.epsilon = result, epsilon
    if part.best is not None and w["loops"].loops:
        g.scene.hand.set_final_grasp(scratch, part.best)
        part.linking = loop_linking(g.scene.hand.control_curves(scratch),
                                    [lp.points for lp in w["loops"].loops])
    part.wall_time = time.perf_counter() - t0
    return part


def confirm_grasp(record: HypothesisRecord) -> HypothesisRecord:
    """The run's confirmation of one top-ranked grasp on its final posture: on a table the
    pick test (what a robot does with it; in ``pick_check``), in the air the reference cage
    test (as ``--cage`` runs it; in ``cage``). Returns the record with ``confirmed`` set."""
    tests = _WORKER["config"].test
    held = _held(record, record.loop)
    if _WORKER["config"].grasp.scene.table is not None:
        record.pick_check = _pick(held)
        record.confirmed = record.pick_check.held
    else:
        record.cage = _tester().cage_test(held, params=tests.validation)
        record.confirmed = bool(record.cage.caged_without_friction)
    return record


def judge_grip(record: HypothesisRecord) -> HypothesisRecord:
    """The run's physics tests of a force-closure grip: DexGraspBench's protocol (with
    ``validate``) and the pick test (with ``pick``); no cage test or escape load (it is no
    cage). Returns the record with ``validation`` set."""
    from ..evaluation.protocols import dexgraspbench_protocol
    from ..evaluation.tester import HeldGrasp

    tests = _WORKER["config"].test
    loop = (np.zeros((0, 3)) if record.loop is None
            else _WORKER["loops"].loops[record.loop].points)
    held = HeldGrasp.of(record, loop, _WORKER["config"].grasp.scene.hand)
    validation = {}
    if tests.validate:
        protocol = tests.validation.rule(dexgraspbench_protocol())
        validation["dexgraspbench"] = _tester().run(protocol, held)
    if tests.pick:
        validation["pick"] = _pick(held)
    record.validation = validation or None
    return record
