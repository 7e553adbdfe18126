"""Planning the hypotheses of a loop before any simulation: each segment's start pose,
obstruction verdict and approach clearance, and the default segment to grasp.

Plain numpy: the hand enters only as its control curves at the start (in its base
frame) and the palm's height above that frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .frames import SegmentFrame, segment_frame
from .start_pose import (
    DEFAULT_STANDOFF,
    StartPose,
    approach_clearance,
    obstruction,
    start_pose,
)

DEFAULT_CLEARANCE = 0.05  # m: obstruction hits nearer the target are its own surface


@dataclass
class SegmentPlan:
    """A segment's start pose and a priori verdict."""

    loop: int
    segment: int
    frame: SegmentFrame
    start: StartPose
    obstructed: bool
    blocking_distance: float | None
    clearance: float
    below_table: float | None = None

    @property
    def reason(self) -> str | None:
        """Why the segment is not tried (None if it is)."""
        if self.below_table is not None:
            return (f"the hand would start {self.below_table:.3f} m below the table top (its "
                    "approach crosses the table)")
        if self.obstructed:
            return f"approach obstructed {self.blocking_distance:.3f} m from the target"
        return None

    @property
    def approach(self) -> float:
        """The approach angle (rad) about T: 0 for the paper's (see segment_frame)."""
        return self.frame.approach


#: The approaches tried, with ``approach_fallback`` or ``approach_search``, when the paper's is
#: obstructed: V1 turned about T by a quarter turn either way, then reversed (rad).
FALLBACK_APPROACHES = (np.pi / 2, -np.pi / 2, np.pi)


def plan_segments(points: np.ndarray, loop_points: np.ndarray, loop: int,
                  surface_vertices: np.ndarray, *, surface_triangles: np.ndarray,
                  curves_in_hand: np.ndarray, palm_height: float,
                  clearance: float = DEFAULT_CLEARANCE, standoff: float = DEFAULT_STANDOFF,
                  footprint: tuple[float, float] | None = None,
                  approach_fallback: bool = False,
                  approach_search: bool = False, table: float | None = None,
                  hand_outline: np.ndarray | None = None) -> list[SegmentPlan]:
    """Start pose, obstruction test and approach clearance of every segment of a loop.

    Args:
        points: (N, 3) the cloud (for the approach clearance).
        loop_points: (k, 3) the loop's vertices in order; loop: its index (for the records).
        surface_vertices, surface_triangles: the filtered Delaunay surface
            (``grasping.distance.delaunay_surface``) for the obstruction test.
        curves_in_hand: (2, 8, 3) the control curves of the hand as it starts (pre-shaped),
            in the hand's base frame.
        palm_height: height of the palm centre in that frame (m).
        clearance: hits nearer than this to M do not obstruct (m).
        standoff: start distance from the palm centre to M (m).
        footprint: also test lines offset by the hand's half-widths (see obstruction).
        approach_fallback: where the paper's approach is obstructed, plan the unobstructed
            one of FALLBACK_APPROACHES (in the same plane Pi_i) with the freest approach
            instead; the paper's plan stays if all are obstructed.
        approach_search: the same, but only where the paper's approach to every segment of
            the loop is obstructed (so that a loop with a free approach keeps the paper's
            plan exactly, and a loop it would leave untried gets the turned approaches).
        table: the height (m, along z) of a table the object rests on, or None: a start
            pose with any point of ``hand_outline`` below it is obstructed (the hand would
            come through the table), so the turned approaches consider it too.
        hand_outline: (M, 3) points bounding the hand as it starts, in its base frame.
    """

    def plan(i: int, approach: float) -> SegmentPlan:
        return _plan_one(points, loop_points, loop, i, approach, surface_vertices,
                         surface_triangles=surface_triangles, curves_in_hand=curves_in_hand,
                         palm_height=palm_height, clearance=clearance, standoff=standoff,
                         footprint=footprint, table=table, hand_outline=hand_outline)

    def freest(paper: SegmentPlan) -> SegmentPlan:
        free = [p for p in (plan(paper.segment, a) for a in FALLBACK_APPROACHES)
                if not p.obstructed]
        return max(free, key=lambda p: p.clearance) if free else paper

    plans = [plan(i, 0.0) for i in range(len(loop_points))]
    every_blocked = all(p.obstructed for p in plans)
    if approach_fallback or (approach_search and every_blocked):
        plans = [freest(p) if p.obstructed else p for p in plans]
    return plans


def plan_approaches(points: np.ndarray, loop_points: np.ndarray, loop: int,
                    surface_vertices: np.ndarray, *, pairs: list[tuple[int, float, bool]],
                    **options) -> list[SegmentPlan]:
    """The plan of each (segment, approach angle in rad, rolled) of ``pairs`` on one loop,
    as :func:`plan_segments` plans one (the same keyword ``options``, without the approach
    fallback or search): the grasp search's turned and rolled approaches to segments
    already tried (``rolled``: the hand half a turn about its approach, see start_pose)."""
    return [_plan_one(points, loop_points, loop, i, approach, surface_vertices,
                      rolled=rolled, **options) for i, approach, rolled in pairs]


def _plan_one(points, loop_points, loop: int, i: int, approach: float, surface_vertices, *,
              surface_triangles, curves_in_hand, palm_height: float,
              clearance: float = DEFAULT_CLEARANCE, standoff: float = DEFAULT_STANDOFF,
              footprint=None, table: float | None = None, hand_outline=None,
              rolled: bool = False) -> SegmentPlan:
    """Segment ``i`` of a loop approached at ``approach``: its frame, start pose, obstruction
    verdict (the table's included) and approach clearance (see :func:`plan_segments`)."""
    frame = segment_frame(loop_points, i, approach)
    start = start_pose(frame, curves_in_hand, palm_height, standoff, rolled=rolled)
    blocked, where = obstruction(frame, start.palm_centre, surface_vertices,
                                 surface_triangles, clearance=clearance, footprint=footprint)
    free = approach_clearance(frame, start.palm_centre, points)
    below = None
    if table is not None:
        lowest = float((start.matrix()[:3, :3] @ np.asarray(hand_outline).T)[2].min()
                       + start.matrix()[2, 3])
        below = table - lowest if lowest < table else None
    return SegmentPlan(loop, i, frame, start, blocked or below is not None, where, free, below)


def best_segment(plans: list[SegmentPlan]) -> SegmentPlan:
    """The unobstructed segment with the freest approach (any segment if all are blocked)."""
    free = [p for p in plans if not p.obstructed] or plans
    return max(free, key=lambda p: p.clearance)
