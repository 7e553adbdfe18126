"""The force-closure grip: the best grasp of a GraspIt!-style search, for an object on which
Procedure 1 finds no cage (issue 35: no linked grasp, or none its own tests cage; it ranks
first there). It is a grip, not a cage: its record has ``kind: force-closure`` and no cage
test or escape load, and no count of cages includes it.

The search (the same one the GraspIt!-style baseline runs, ``experiments.graspit``): each
attempt draws a surface point of the object's mesh (area-uniform), an approach direction
over the hemisphere outside it and a roll about it; the open hand starts ``STANDOFF`` from
the surface in one of the Barrett pre-shapes (spread 0, 45 or 90 deg; a start whose open
hand is inside the object is drawn again), approaches until contact and closes with the
auto-grasp. Each final grasp is scored by the Ferrari-Canny epsilon of its contacts at
friction 0.6 (grasping.grasp_quality, GraspIt!'s default measure); ties (most often no force
closure at all) go to more contacts.

On a table the search also makes top-down attempts (``procedure1.top_down``), what a
robot tries first on an object lying there: one task per curl, in the tight pre-shape
(spread 0), each a share of the budget like a pre-shape's.

The diagram needs a loop to measure linking against; an object without one is given its
*girth circle* (:func:`girth_loops`), far outside it, and its grip's linking is recorded as
0 (there is no loop to link).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import trimesh

from ..config import GraspConfig, straight_finish
from ..grasping.grasp_quality import DEFAULT_FRICTION, grasp_epsilon
from ..grasping.sampled_grasps import sampled_start_pose
from ..grasping.start_pose import StartPose
from ..hand.spec import BARRETT, hand_spec
from ..topology.homology import Loop
from ..topology.linking import curves_linking
from ..topology.loop_set import LoopSet
from .top_down import (
    MAX_REDRAWS,
    TOP_DOWN_CLOSE,
    clear_start,
    top_down_auto_grasp,
    top_down_start,
)

#: The Barrett pre-shapes the search draws from: spread angles (rad), fingers open (another
#: hand's: its HandSpec's ``preshape_spreads``, as many).
PRESHAPE_SPREADS = BARRETT.preshape_spreads
#: Palm-to-surface distance of a sampled start (m): the approach is short, as GraspIt!'s
#: planner starts the hand near the object.
STANDOFF = 0.08
#: Attempts in a row whose open hand found no clear start end a search (an object the hand
#: cannot stand off from anywhere), so that a budget is not waited on forever.
MAX_BLOCKED = 5


def grip_config(config: GraspConfig, spread: float, curl: float = 0.0, *,
                mesh: trimesh.Trimesh | None = None) -> GraspConfig:
    """The search's grasp run for one pre-shape: the straight approach-and-close of
    ``config`` from an open hand at ``spread`` (rad), its fingers at ``curl`` (rad; 0: flat
    open, GraspIt!'s pre-shape). A curled pre-shape is a top-down attempt's: with the
    object's ``mesh`` on the config's table, its approach stops ``TOP_DOWN_HOVER`` above the
    table and its fingers close together, kept level (``top_down.top_down_auto_grasp``)."""
    straight = straight_finish(config)
    controller = replace(straight.controller, preshape_spread=spread, preshape_fingers=curl)
    auto = replace(straight.auto_grasp, max_travel=STANDOFF + 0.1)
    if curl > 0.0 and mesh is not None and config.scene.table is not None:
        auto = top_down_auto_grasp(auto, mesh, config.scene.table)
    return replace(straight, controller=controller, auto_grasp=auto)


def girth_loops(mesh: trimesh.Trimesh, samples: int = 64) -> LoopSet:
    """A LoopSet of one circle round the object (its centroid, in the plane of its two
    longest principal axes, radius twice its bounding sphere's): what the grasp diagram
    measures linking against on an object with no loop. It is never a hypothesis."""
    centre = np.asarray(mesh.vertices, float).mean(axis=0)
    spread = np.asarray(mesh.vertices, float) - centre
    _, _, axes = np.linalg.svd(spread, full_matrices=False)
    radius = 2.0 * float(np.linalg.norm(spread, axis=1).max())
    t = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    points = centre + radius * (np.cos(t)[:, None] * axes[0] + np.sin(t)[:, None] * axes[1])
    length = float(np.linalg.norm(np.roll(points, -1, axis=0) - points, axis=1).sum())
    loop = Loop(np.arange(samples), points, length, 0.0)
    return LoopSet([loop], [points], (1, 1, 0))


def draw_start(g, mesh: trimesh.Trimesh, rng: np.random.Generator, *, p0: np.ndarray,
               scratch):
    """A sampled start pose whose open hand is clear of the object, or None after
    MAX_REDRAWS draws."""
    from pydrake.math import RigidTransform, RotationMatrix

    for _ in range(MAX_REDRAWS):
        point, face = trimesh.sample.sample_surface(mesh, 1, seed=rng)
        start = sampled_start_pose(point[0], mesh.face_normals[face[0]],
                                   hand_spec(g.config.scene.hand).palm_height,
                                   STANDOFF, rng=rng)
        if clear_start(g, RigidTransform(RotationMatrix(start.rotation), start.base_position),
                       p0, scratch):
            return start
    return None


def attempt_grasp(g, mesh: trimesh.Trimesh, rng: np.random.Generator, scratch, *,
                  object_frame, mu: float = DEFAULT_FRICTION, top_down: bool = False):
    """One sampled attempt on a grip diagram: (GraspResult, epsilon), or (None, 0.0) when no
    clear start was found. ``object_frame``: grasp_quality.object_centre_and_radius's;
    ``top_down``: a top-down start (``top_down.top_down_start``) instead of a sampled one."""
    from ..diagrams.grasp_run import run_grasp

    draw = top_down_start if top_down else draw_start
    start = draw(g, mesh, rng, p0=g.config.controller.initial_state(), scratch=scratch)
    if start is None:
        return None, 0.0
    result = run_grasp(g, 0, 0, start=start)
    return result, grasp_epsilon(mesh, result.contact_points, mu, object_frame)


def grip_rank(epsilon: float, contact_points) -> tuple[float, int]:
    """The search's order, best last: epsilon, then the number of contact patches."""
    return (float(epsilon), len(contact_points))


def loop_linking(curves: np.ndarray, loops: list[np.ndarray]) -> np.ndarray:
    """(L, 2) each control curve's GLI with each loop (curves (2, 8, 3), loops (k_i, 3))."""
    if not loops:
        return np.zeros((0, len(curves)))
    return np.array([curves_linking(curves, loop) for loop in loops])


@dataclass
class SpreadSearch:
    """One pre-shape's part of the search (what a worker returns).

    Attributes:
        spread: the pre-shape's spread (rad).
        curl: the fingers' curl (rad): 0 for the sampled approaches of the flat open hand,
            a top-down part's otherwise (``top_down``).
        attempts: attempts made; blocked: those with no clear start, or whose simulation
            failed (``failed`` of them, each said in a warning).
        with_force_closure: attempts whose contacts are in force closure (epsilon > 0).
        simulated_time, wall_time: seconds of this part.
        best: the best attempt's GraspResult (None if every attempt was blocked) and
            epsilon; linking: (L, 2) its curves' GLI with each of the object's loops.
    """

    spread: float
    curl: float = 0.0
    top_down: bool = False
    attempts: int = 0
    blocked: int = 0
    failed: int = 0
    with_force_closure: int = 0
    simulated_time: float = 0.0
    wall_time: float = 0.0
    best: object = None
    epsilon: float = 0.0
    linking: np.ndarray | None = None


def grip_record(parts: list[SpreadSearch], *, budget: float, seed: int,
                table: float | None = None):
    """The force-closure record of a finished search (its parts, one per pre-shape): the
    best attempt of all, keyed FORCE_CLOSURE_KEY, with the search's summary in ``grip``.

    Its ``loop`` is the object's loop the final hand links most and ``linking`` the curves'
    GLI with it; on an object with no loop, ``loop`` is None and the linking 0. The fields
    that are the diagram's target segment's (windings, gamma, palm to target, approach) are
    None: the search aims at no segment. When every attempt was blocked, the record is not
    simulated and says why.
    """
    from ..evaluation.records import FORCE_CLOSURE, FORCE_CLOSURE_KEY, HypothesisRecord

    summary = {"budget": budget, "seed": seed, "table": table, "friction": DEFAULT_FRICTION,
               "standoff": STANDOFF,
               "attempts": sum(p.attempts for p in parts),
               "blocked": sum(p.blocked for p in parts),
               "with_force_closure": sum(p.with_force_closure for p in parts),
               "simulated_time": sum(p.simulated_time for p in parts),
               "wall_time": sum(p.wall_time for p in parts)}
    if any(p.failed for p in parts):
        summary["failed"] = sum(p.failed for p in parts)
    if any(p.top_down for p in parts):
        summary["top_down_attempts"] = sum(p.attempts for p in parts if p.top_down)
        summary["top_down_close"] = TOP_DOWN_CLOSE
    done = [p for p in parts if p.best is not None]
    if not done:
        return HypothesisRecord(FORCE_CLOSURE_KEY, None, None, False, kind=FORCE_CLOSURE,
                                reason=f"no start of the open hand clear of the object in "
                                       f"{summary['attempts']} attempt(s)", grip=summary)
    best = max(done, key=lambda p: grip_rank(p.epsilon, p.best.contact_points))
    record = HypothesisRecord.of_grasp(best.best, key=FORCE_CLOSURE_KEY, finish="straight")
    record.kind, record.segment = FORCE_CLOSURE, None
    record.windings = record.gamma = record.palm_to_target_m = record.approach_deg = None
    if best.linking is None:
        record.loop, record.linking, record.max_linking = None, None, 0.0
    else:
        loop = int(np.argmax(np.abs(best.linking).max(axis=1)))
        record.loop, record.linking = loop, [float(v) for v in best.linking[loop]]
        record.max_linking = float(np.abs(best.linking[loop]).max())
    record.grasp_sim_time = summary["simulated_time"]
    record.grip = {"epsilon": float(best.epsilon),
                   "spread_deg": float(np.rad2deg(best.spread)), **summary}
    if best.top_down:  # its pre-shape: what a replay of the grip needs
        record.grip["curl_deg"] = float(np.rad2deg(best.curl))
    return record


def record_grip(points: np.ndarray, mesh: trimesh.Trimesh, grip, loops: LoopSet, *,
                path, config: GraspConfig):
    """Re-run a force-closure grip (its record ``grip``) from its start pose with a Meshcat
    recording at ``path`` (offline HTML); returns the rerun's GraspResult. ``loops``: the
    object's (its girth circle stands in where it has none); ``config``: the run's grasp
    settings the grip's pre-shape is applied to."""
    from ..diagrams.grasp_run import grasp_object

    X = np.asarray(grip.start_pose, float)
    palm = hand_spec(config.scene.hand).palm_height
    start = StartPose(X[:3, :3], X[:3, 3], X[:3, 3] + palm * X[:3, 2], 1, np.zeros(2))
    return grasp_object(points, mesh, 0, 0, loops=loops if loops.loops else girth_loops(mesh),
                        record_html=path, log_period=0.05, start=start, extract_loops=False,
                        config=grip_config(config, *grip_preshape(grip.grip), mesh=mesh))


def grip_preshape(summary: dict) -> tuple[float, float]:
    """(spread, curl) in rad of a grip record's best grasp (its ``grip`` summary): its
    pre-shape, curl 0 (flat open) unless it was a top-down attempt."""
    return (float(np.deg2rad(summary["spread_deg"])),
            float(np.deg2rad(summary.get("curl_deg", 0.0))))
