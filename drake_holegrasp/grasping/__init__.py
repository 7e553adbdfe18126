"""Grasp maths: segment frames, start poses, obstruction, task map, control step.

Plain numpy; no Drake import.
"""

from .distance import (
    MeshDistanceField,
    cloud_surface_mesh,
    delaunay_surface,
    mesh_distance_field,
    object_distance,
    potential_field,
    view_surface,
)
from .frames import SegmentFrame, loop_centre, segment_frame, segment_frames
from .planning import SegmentPlan, best_segment, plan_segments
from .start_pose import StartPose, obstruction, start_pose
from .task_map import (
    TASK_NAMES,
    ControllerParams,
    HandKinematics,
    jacobian_transpose_step,
    task_map,
)

__all__ = [
    "TASK_NAMES",
    "ControllerParams",
    "HandKinematics",
    "SegmentFrame",
    "SegmentPlan",
    "MeshDistanceField",
    "StartPose",
    "best_segment",
    "cloud_surface_mesh",
    "delaunay_surface",
    "jacobian_transpose_step",
    "loop_centre",
    "obstruction",
    "plan_segments",
    "segment_frame",
    "segment_frames",
    "mesh_distance_field",
    "object_distance",
    "potential_field",
    "start_pose",
    "task_map",
    "view_surface",
]
