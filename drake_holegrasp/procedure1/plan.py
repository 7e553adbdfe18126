"""Procedure 1 up to the simulations: the loops of the cloud, the hand-size rule, and every
segment's start pose and obstruction test (cheap: a batch plans all its objects first)."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np

from ..evaluation.records import HypothesisRecord
from ..grasping.distance import delaunay_surface
from ..grasping.hypotheses import (
    HoleResolution,
    graspable_loops,
    hole_resolution,
    hypothesis_key,
)
from ..topology import compute_loop_set, port_points
from ..topology.holes import mean_spacing
from ..topology.scale import median_spacing
from .config import Procedure1Config

log = logging.getLogger(__name__)

#: One hypothesis to simulate: (loop, segment, approach angle in rad; 0 is the paper's); a
#: grasp-search variant adds its key, whether it is rolled and its pre-shape spread
#: (procedure1.search).
Task = tuple[int, int, float]


def task_key(task: tuple) -> str:
    """The record key of a task: its (loop, segment), the approach planned from them; a
    grasp-search variant carries its own key."""
    return task[3] if len(task) > 3 else hypothesis_key(task[0], task[1])


def _evenly(items: list, n: int | None) -> list:
    if n is None or n >= len(items):
        return items
    idx = np.unique(np.linspace(0, len(items) - 1, n).round().astype(int))
    return [items[i] for i in idx]



@dataclass
class Procedure1Plan:
    """Procedure 1 up to the simulations: the loops, their verdicts, the rejected
    records, the accepted (loop, segment, approach) tasks, and a note for each loop
    approached otherwise than the paper does."""

    loops: object
    verdicts: list
    records: list[HypothesisRecord]
    tasks: list[Task]
    plan_time: float
    resolution: HoleResolution | None = None
    approach_notes: dict[int, str] = field(default_factory=dict)
    not_run: int = 0  # accepted hypotheses left out by max_hypotheses
    surface: tuple | None = None  # the obstruction test's (vertices, triangles)



def loop_verdicts(points: np.ndarray, loops, planning) -> list:
    """The hand-size rule on each loop of ``loops`` (a LoopSet of ``points``), with the
    planning settings' finger: a LoopVerdict each, in order."""
    return graspable_loops([lp.length for lp in loops.loops], planning.min_loop_length,
                           apertures=[lp.hole.aperture if lp.hole is not None else np.inf
                                      for lp in loops.loops],
                           spacing=mean_spacing(points), num_points=len(points),
                           finger_thickness=planning.finger_thickness)


def plan_procedure1(points: np.ndarray, config: Procedure1Config,
                    label: str = "hypotheses") -> Procedure1Plan:
    """The loops of the cloud, the hand-size rule, and every segment's start pose and
    obstruction test (cheap: a batch plans all its objects first).

    Example:
        >>> from drake_holegrasp.objects import make_object, sample_surface
        >>> from drake_holegrasp.procedure1 import Procedure1Config
        >>> points = sample_surface(make_object("torus"), 2100, noise=0.003, seed=0)
        >>> plan = plan_procedure1(points, Procedure1Config())
        >>> len(plan.tasks) > 0  # the accepted hypotheses: each a task to simulate
        True
        >>> len(plan.loops.loops)  # the ring's one hole a finger passes
        1
    """
    t0 = time.perf_counter()
    planning = config.grasp.planning
    loops = compute_loop_set(points, config.grasp.loops)
    verdicts = loop_verdicts(points, loops, planning)
    surface = delaunay_surface(points, loops.max_edge)
    records, every_task, notes = _plan_hypotheses(points, loops, verdicts, config, surface)
    tasks = _evenly(every_task, config.run.max_hypotheses)
    resolution = hole_resolution(loops.edge_cut, median_spacing(port_points(points)),
                                 len(points), finger_thickness=planning.finger_thickness)
    log.info("%s: %d loops, %d accepted hypotheses, %d rejected", label, len(loops.loops),
             len(tasks), len(records))
    if resolution.note:
        log.info("%s: %s", label, resolution.note)
    for loop, note in notes.items():
        log.info("%s: loop %d: %s", label, loop, note)
    return Procedure1Plan(loops, verdicts, records, tasks, time.perf_counter() - t0,
                          resolution, notes, not_run=len(every_task) - len(tasks),
                          surface=surface)



def _plan_hypotheses(points: np.ndarray, loops, verdicts, config: Procedure1Config,
                     surface) -> tuple[list[dict], list[Task], dict[int, str]]:
    """(records of the rejected loops and segments, the accepted (loop, segment, approach)
    tasks, a note per loop approached otherwise than the paper does): the hand-size rule,
    then the start pose and obstruction test of every segment (with the turned approaches
    where the config asks for them)."""
    from ..hand.planning import plan_loop_segments  # the hand's kinematics: Drake

    planning = config.grasp.planning
    records: list[HypothesisRecord] = []
    tasks: list[Task] = []
    notes: dict[int, str] = {}
    for v in verdicts:
        if not v.accepted:
            records.append(HypothesisRecord(f"L{v.loop:02d}S---", v.loop, None, False,
                                            reason=v.reason))
            continue
        plans = plan_loop_segments(points, loops, v.loop, surface,
                                   clearance=planning.clearance, standoff=planning.standoff,
                                   footprint=planning.footprint, params=config.grasp.controller,
                                   approach_fallback=planning.approach_fallback,
                                   approach_search=planning.approach_search,
                                   table=config.grasp.scene.table,
                                   hand=config.grasp.scene.hand)
        turned = sum(1 for p in plans if p.approach != 0.0)
        if turned:
            blocked = turned + sum(1 for p in plans if p.obstructed)
            notes[v.loop] = (f"{blocked} of {len(plans)} paper approaches obstructed: "
                             f"{turned} segment(s) approached turned in their plane")
        for plan in plans:
            if plan.obstructed:
                records.append(HypothesisRecord(
                    hypothesis_key(v.loop, plan.segment), v.loop, plan.segment, False,
                    reason=plan.reason,
                    start_pose=plan.start.matrix().tolist()))
            else:
                tasks.append((v.loop, plan.segment, plan.approach))
    return records, tasks, notes
