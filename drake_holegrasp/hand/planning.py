"""Planning for a hand: the Drake-free planning of ``grasping.planning`` given the hand's
control curves as it starts (pre-shaped as the controller has it) and its palm height (each
function's ``hand``: a name of ``spec.HANDS``, the BH8-280 by default).

The curves come from the hand's forward kinematics in a plant of its own (:func:`hand_curves`);
nothing here builds a diagram.
"""

from __future__ import annotations

import functools

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant

from ..grasping import planning
from ..grasping.frames import SegmentFrame
from ..grasping.planning import DEFAULT_CLEARANCE, SegmentPlan
from ..grasping.start_pose import DEFAULT_STANDOFF, StartPose, start_pose
from ..grasping.task_map import ControllerParams
from ..topology.loop_set import LoopSet
from .assembly import add_hand
from .spec import DEFAULT_HAND, hand_spec


@functools.cache
def hand_alone(hand: str = DEFAULT_HAND):
    """(Hand, a context of its plant): one plant of the hand alone, made on first use, for
    its forward kinematics. Each caller sets the start frame and state it needs."""
    plant = MultibodyPlant(0.001)
    handles = add_hand(plant, hand=hand)
    plant.Finalize()
    return handles, plant.CreateDefaultContext()


def hand_curves(p, hand: str = DEFAULT_HAND) -> np.ndarray:
    """(2, n, 3) control curves at p (10,) in the start frame (p's base part is usually 0)."""
    handles, ctx = hand_alone(hand)
    handles.set_start(ctx, RigidTransform())
    handles.set_positions(ctx, p)
    return handles.control_curves(ctx)


def hand_outline(params: ControllerParams | None = None, hand: str = DEFAULT_HAND) -> np.ndarray:
    """(2 n + 8, 3) points bounding the hand as it starts, in its base frame: the control
    curves' points (fingertips, joints, palm centre) and the corners of the body behind the
    palm (the BH8-280's base housing)."""
    (bx, by, bz), centre = hand_spec(hand).outline_box
    corners = np.array([[sx * bx / 2, sy * by / 2, sz * bz / 2] for sx in (-1, 1)
                        for sy in (-1, 1) for sz in (-1, 1)]) + centre
    return np.vstack([start_curves(params, hand).reshape(-1, 3), corners])


def start_curves(params: ControllerParams | None = None,
                 hand: str = DEFAULT_HAND) -> np.ndarray:
    """(2, n, 3) the hand's control curves as it starts (pre-shaped), in its base frame."""
    return hand_curves((params or ControllerParams()).initial_state(), hand)


def palm_height(hand: str = DEFAULT_HAND) -> float:
    """Height of the hand's palm surface above its base frame (m)."""
    return hand_spec(hand).palm_height


def plan_start(frame: SegmentFrame, standoff: float = DEFAULT_STANDOFF,
               params: ControllerParams | None = None, *, rolled: bool = False,
               hand: str = DEFAULT_HAND) -> StartPose:
    """The start pose of a segment, with the hand in the controller's pre-shape
    (``rolled``: half a turn about the approach from the paper's, see start_pose)."""
    return start_pose(frame, start_curves(params, hand), palm_height(hand), standoff,
                      rolled=rolled)


def plan_loop_segments(points: np.ndarray, loops: LoopSet, loop: int,
                       surface: tuple[np.ndarray, np.ndarray], *,
                       clearance: float = DEFAULT_CLEARANCE,
                       standoff: float = DEFAULT_STANDOFF, refined: bool = False,
                       footprint: tuple[float, float] | None = None,
                       params: ControllerParams | None = None,
                       approach_fallback: bool = False,
                       approach_search: bool = False,
                       table: float | None = None,
                       hand: str = DEFAULT_HAND) -> list[SegmentPlan]:
    """:func:`~drake_holegrasp.grasping.planning.plan_segments` for loop ``loop`` of a LoopSet,
    with our hand pre-shaped as ``params`` has it; ``surface`` is the obstruction test's (vertices,
    triangles), as ``grasping.distance.delaunay_surface`` gives them (see that function for
    the other arguments)."""
    vertices, triangles = surface
    return planning.plan_segments(points, loops.loop_points(loop, refined), loop, vertices,
                                  surface_triangles=triangles,
                                  curves_in_hand=start_curves(params, hand),
                                  palm_height=palm_height(hand),
                                  clearance=clearance, standoff=standoff, footprint=footprint,
                                  approach_fallback=approach_fallback,
                                  approach_search=approach_search, table=table,
                                  hand_outline=None if table is None
                                  else hand_outline(params, hand))


def plan_loop_approaches(points: np.ndarray, loops: LoopSet, loop: int,
                         surface: tuple[np.ndarray, np.ndarray], *,
                         pairs: list[tuple[int, float, bool]],
                         clearance: float = DEFAULT_CLEARANCE,
                         standoff: float = DEFAULT_STANDOFF,
                         footprint: tuple[float, float] | None = None,
                         params: ControllerParams | None = None,
                         table: float | None = None,
                         hand: str = DEFAULT_HAND) -> list[SegmentPlan]:
    """:func:`~drake_holegrasp.grasping.planning.plan_approaches` for loop ``loop``: the plan
    of each (segment, approach angle, rolled) of ``pairs``, with our hand pre-shaped as ``params``
    has it (the other arguments as :func:`plan_loop_segments`'s)."""
    vertices, triangles = surface
    return planning.plan_approaches(
        points, loops.loop_points(loop), loop, vertices, pairs=pairs,
        surface_triangles=triangles, curves_in_hand=start_curves(params, hand),
        palm_height=palm_height(hand), clearance=clearance, standoff=standoff,
        footprint=footprint, table=table,
        hand_outline=None if table is None else hand_outline(params, hand))
