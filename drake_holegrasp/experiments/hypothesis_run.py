"""Procedure 1's worker side: one object's diagrams and validator, kept per worker
process, and the run of one hypothesis (its grasp or grasps, escape load, cage test and
validations). The executors call :func:`init_worker` once per object and
:func:`run_hypothesis` per task; :mod:`.procedure1` plans and orchestrates."""

from __future__ import annotations

import logging

import numpy as np
import trimesh

from ..config import straight_finish
from ..grasping.hypotheses import hypothesis_key
from .ranking import hold_rank

_WORKER: dict = {}


def init_worker(points, vertices, faces, loops, config) -> None:
    """Set up a worker process for one object's hypotheses (its cloud, mesh, loops and config)."""
    logging.getLogger("drake").setLevel(logging.WARNING)
    for key in [k for k in _WORKER if k.startswith("diagram_")]:
        _WORKER[key].release()  # a new object: free the last one's diagram data
    _WORKER.clear()
    _WORKER.update(points=points, mesh=trimesh.Trimesh(vertices, faces, process=False),
                   loops=loops, config=config)


def _diagram(finish: str):
    """The worker's grasp diagram of this object for a finish ("controller": the run's
    config, "straight": its approach-and-close), built once and reused."""
    from ..sim.grasp_diagram import build_grasp_diagram

    w = _WORKER
    key = f"diagram_{finish}"
    if key not in w:
        grasp = w["config"].grasp
        w[key] = build_grasp_diagram(w["points"], w["mesh"], loops=w["loops"],
                                     config=grasp if finish == "controller"
                                     else straight_finish(grasp))
    return w[key]


def _grasp(loop: int, segment: int, approach: float, finish: str) -> tuple:
    """(GraspResult, its record) of one finish; the record holds its escape load when the
    run scores grasps."""
    from ..sim.grasp_run import run_grasp

    w = _WORKER
    result = run_grasp(loop=loop, segment=segment, diagram=_diagram(finish),
                       approach=approach)
    doc = result.to_json()
    doc.update(key=hypothesis_key(loop, segment), accepted=True, reason=None, finish=finish)
    if w["config"].score:
        doc["escape_load"] = _escape_load(result, w["loops"].loops[loop].points)
    return result, doc


def run_hypothesis(task: tuple[int, int, float]) -> dict:
    """Run one (loop, segment, approach) hypothesis on this worker's object; returns its JSON
    record."""
    loop, segment, approach = task
    w = _WORKER
    cfg = w["config"]
    result, doc = _grasp(loop, segment, approach, "controller")
    if cfg.finish == "best-of" and doc["escape_load"]["g"] < cfg.validation.escape_max_load:
        other, other_doc = _grasp(loop, segment, approach, "straight")
        tried = [doc, other_doc]
        if hold_rank(other_doc) > hold_rank(doc):
            result, doc, other_doc = other, other_doc, doc
        doc["alternative"] = {k: other_doc[k] for k in
                              ("finish", "max_linking", "escape_load", "sim_time",
                               "wall_time", "phase")}
        doc["grasp_sim_time"] = sum(d["sim_time"] for d in tried)
    else:
        doc["grasp_sim_time"] = doc["sim_time"]
    if cfg.cage:
        from ..sim.cage_diagram import cage_test_of

        extra = {}
        if cfg.object_mass is not None and w["mesh"].volume > 0:
            extra["density"] = cfg.object_mass / w["mesh"].volume
        doc["cage"] = cage_test_of(result, w["mesh"], w["loops"].loops[loop].points,
                                   **extra).to_json()
    if cfg.validate:
        doc["validation"] = _validate(result, w["loops"].loops[loop].points)
    return doc


def _validator():
    """The worker's validator of this object (shared by the score and the protocols)."""
    from ..sim.validation import GraspValidator

    w, cfg = _WORKER, _WORKER["config"]
    if "validator" not in w:
        w["validator"] = GraspValidator(w["mesh"], cfg.density, cfg.object_mass)
    return w["validator"]


def _escape_load(result, loop_points: np.ndarray) -> dict:
    """The graded cage score of a finished grasp (JSON-ready): the escape load in g, and
    the ramps run."""
    from ..hand.plant import final_grasp

    start, p_final, distal = final_grasp(result)
    protocol = _WORKER["config"].validation.escape_load()
    load, runs = _validator().escape_load(protocol, start, p_final, distal, loop_points)
    doc = runs.to_json()
    return {"g": load, "outcomes": doc["outcomes"], "simulated_time": doc["simulated_time"],
            "wall_time": doc["wall_time"]}


def _validate(result, loop_points: np.ndarray) -> dict:
    """Both benchmark protocols on a finished grasp, on the worker's shared validator."""
    from ..grasping.cage import cage_protocol, dexgraspbench_protocol
    from ..sim.validation import validate_grasp

    w = _WORKER
    if "protocols" not in w:
        rule = w["config"].validation.rule
        w["protocols"] = (rule(cage_protocol(_validator().mass)),
                          rule(dexgraspbench_protocol()))
    found = validate_grasp(_validator(), result, loop_points, w["protocols"])
    return {name: r.to_json() for name, r in found.items()}
