"""Planning for our hand: the Drake-free planning of ``grasping.planning`` given the
BH8-280's control curves as it starts (pre-shaped as the controller has it) and its palm
height.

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
from .barrett_sdf import BASE_BOX
from .layout import palm_height
from .plant import add_barrett_hand


@functools.cache
def hand_alone():
    """(BarrettHand, a context of its plant): one plant of the hand alone, made on first use,
    for its forward kinematics. Each caller sets the start frame and state it needs."""
    plant = MultibodyPlant(0.001)
    hand = add_barrett_hand(plant)
    plant.Finalize()
    return hand, plant.CreateDefaultContext()


def hand_curves(p) -> np.ndarray:
    """(2, 8, 3) control curves at p (10,) in the start frame (p's base part is usually 0)."""
    hand, ctx = hand_alone()
    hand.set_start(ctx, RigidTransform())
    hand.set_positions(ctx, p)
    return hand.control_curves(ctx)


def hand_outline(params: ControllerParams | None = None) -> np.ndarray:
    """(24, 3) points bounding the hand as it starts, in its base frame: the control curves'
    points (fingertips, joints, palm centre) and the corners of the base housing."""
    bx, by, bz = BASE_BOX
    corners = np.array([[sx * bx / 2, sy * by / 2, z] for sx in (-1, 1) for sy in (-1, 1)
                        for z in (0.0, bz)])
    return np.vstack([start_curves(params).reshape(-1, 3), corners])


def start_curves(params: ControllerParams | None = None) -> np.ndarray:
    """(2, 8, 3) our hand's control curves as it starts (pre-shaped), in its base frame."""
    return hand_curves((params or ControllerParams()).initial_state())


def plan_start(frame: SegmentFrame, standoff: float = DEFAULT_STANDOFF,
               params: ControllerParams | None = None, *, rolled: bool = False) -> StartPose:
    """The start pose of a segment, with the hand in the controller's pre-shape
    (``rolled``: half a turn about the approach from the paper's, see start_pose)."""
    return start_pose(frame, start_curves(params), palm_height(), standoff, rolled=rolled)


def plan_loop_segments(points: np.ndarray, loops: LoopSet, loop: int,
                       surface: tuple[np.ndarray, np.ndarray], *,
                       clearance: float = DEFAULT_CLEARANCE,
                       standoff: float = DEFAULT_STANDOFF, refined: bool = False,
                       footprint: tuple[float, float] | None = None,
                       params: ControllerParams | None = None,
                       approach_fallback: bool = False,
                       approach_search: bool = False,
                       table: float | None = None) -> list[SegmentPlan]:
    """:func:`~drake_holegrasp.grasping.planning.plan_segments` for loop ``loop`` of a LoopSet,
    with our hand pre-shaped as ``params`` has it; ``surface`` is the obstruction test's (vertices,
    triangles), as ``grasping.distance.delaunay_surface`` gives them (see that function for
    the other arguments)."""
    vertices, triangles = surface
    return planning.plan_segments(points, loops.loop_points(loop, refined), loop, vertices,
                                  surface_triangles=triangles,
                                  curves_in_hand=start_curves(params), palm_height=palm_height(),
                                  clearance=clearance, standoff=standoff, footprint=footprint,
                                  approach_fallback=approach_fallback,
                                  approach_search=approach_search, table=table,
                                  hand_outline=None if table is None else hand_outline(params))


def plan_loop_approaches(points: np.ndarray, loops: LoopSet, loop: int,
                         surface: tuple[np.ndarray, np.ndarray], *,
                         pairs: list[tuple[int, float, bool]],
                         clearance: float = DEFAULT_CLEARANCE,
                         standoff: float = DEFAULT_STANDOFF,
                         footprint: tuple[float, float] | None = None,
                         params: ControllerParams | None = None,
                         table: float | None = None) -> list[SegmentPlan]:
    """:func:`~drake_holegrasp.grasping.planning.plan_approaches` for loop ``loop``: the plan
    of each (segment, approach angle, rolled) of ``pairs``, with our hand pre-shaped as ``params``
    has it (the other arguments as :func:`plan_loop_segments`'s)."""
    vertices, triangles = surface
    return planning.plan_approaches(
        points, loops.loop_points(loop), loop, vertices, pairs=pairs,
        surface_triangles=triangles, curves_in_hand=start_curves(params),
        palm_height=palm_height(), clearance=clearance, standoff=standoff, footprint=footprint,
        table=table, hand_outline=None if table is None else hand_outline(params))
