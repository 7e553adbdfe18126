"""A finished grasp as a robot reads it: the hand's poses in the object's frame, its joint
angles by name, the pre-grasp and the approach (as GraspIt! saves a hand's pose and DOF
values, and MoveIt's grasp messages carry the pre-grasp posture and the approach); and back.

Frames (every pose a translation in m, a unit quaternion (w, x, y, z, Drake's order) and the
same as a 4 x 4):

- the object frame ``O``: the input file's frame after ``--units`` and ``--scale``. Every
  simulation here holds the object at the world origin, so ``X_WO`` is the identity;
- the hand's ``base`` frame: its root link ``bh_palm``, where an arm's flange mounts it;
  z is the palm normal and the approach direction;
- ``palm_centre``: the palm surface's centre, ``PALM_SURFACE_Z`` along the base's z.
"""

from __future__ import annotations

import hashlib
import math
from functools import cache

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from ..errors import InputFileError
from .barrett_sdf import MODEL_PATH, PALM_SURFACE_Z
from .layout import BASE_JOINTS, DISTAL_JOINTS, STATE_NAMES
from .planning import hand_alone
from .plant import final_grasp

#: The version of the exported grasp's layout.
GRASP_FORMAT = "drake_holegrasp.grasp/1"
#: The hand's joints in an exported grasp, by their names in the model.
JOINT_NAMES = ("f1_spread", "f2_spread", "f1_proximal", "f2_proximal", "f3_proximal",
               *DISTAL_JOINTS)
#: Points on the approach from the pre-grasp to the grasp, both included.
APPROACH_WAYPOINTS = 5


@cache
def hand_model() -> dict:
    """The hand an exported grasp is for: its model file, digest and frame conventions."""
    return {"name": "Barrett BH8-280", "model": MODEL_PATH.name,
            "sha256": hashlib.sha256(MODEL_PATH.read_bytes()).hexdigest(),
            "base_frame": "bh_palm",
            "palm_frame": "palm_centre",
            "convention": f"z of the base frame is the palm normal and the approach "
                          f"direction; the palm surface is {PALM_SURFACE_Z:g} m along it "
                          "(palm_centre); joint angles in rad, zero the flat open hand"}


def pose_doc(X: RigidTransform) -> dict:
    """A pose as translation (m), quaternion (w, x, y, z) and 4 x 4."""
    q = X.rotation().ToQuaternion()
    return {"translation": X.translation().tolist(),
            "quaternion_wxyz": [q.w(), q.x(), q.y(), q.z()],
            "matrix": X.GetAsMatrix4().tolist()}


def pose_from_doc(doc: dict, where: str = "the grasp") -> RigidTransform:
    """A pose read back from :func:`pose_doc`'s form (its translation and quaternion).

    Raises:
        InputFileError: missing, not finite, or a quaternion far from unit length.
    """
    try:
        t = np.asarray(doc["translation"], float).reshape(3)
        q = np.asarray(doc["quaternion_wxyz"], float).reshape(4)
    except (KeyError, TypeError, ValueError):
        raise InputFileError(f"{where}: a pose needs translation [x, y, z] and "
                             "quaternion_wxyz [w, x, y, z]") from None
    if not (np.isfinite(t).all() and np.isfinite(q).all()):
        raise InputFileError(f"{where}: the pose has numbers that are not finite")
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > 1e-3:
        raise InputFileError(f"{where}: the quaternion has length {norm:.4g}, not 1")
    from pydrake.common.eigen_geometry import Quaternion

    return RigidTransform(RotationMatrix(Quaternion(q / norm)), t)


def _hand_at(X_WS: RigidTransform, p, distal) -> dict:
    """The hand's base and palm poses (world) and joint angles at a state."""
    hand, context = hand_alone()
    hand.set_start(context, X_WS)
    hand.set_positions(context, np.asarray(p, float), distal)
    plant = hand.plant
    base = plant.GetBodyByName("bh_palm", hand.instance).EvalPoseInWorld(context)
    joints = {name: float(plant.GetJointByName(name, hand.instance).get_angle(context))
              for name in JOINT_NAMES}
    return {"base": base, "palm": hand.palm_pose(context), "joints": joints}


def export_grasp(grasp, *, p_start, X_WO: RigidTransform | None = None) -> dict:
    """A finished grasp (a GraspResult or its record) as a robot reads it.

    Args:
        grasp: has ``start_pose`` (X_WS, 4 x 4), ``final_state`` (p by name) and
            ``final_distal``.
        p_start: (10,) the hand's state as the simulation started (the controller's
            pre-shape, ``ControllerParams.initial_state()``): the pre-grasp.
        X_WO: the object's pose in the world (None: the identity, as simulated here).

    Returns:
        {"hand", "grasp", "pre_grasp", "approach"}: poses of the base and palm in the
        object frame (and the world), the joint angles by name, and the approach from the
        pre-grasp's base to the grasp's (direction, distance, waypoints).
    """
    X_WO = RigidTransform() if X_WO is None else X_WO
    X_OW = X_WO.inverse()
    X_WS, p, distal = final_grasp(grasp)
    held, before = _hand_at(X_WS, p, distal), _hand_at(X_WS, p_start, None)

    def frames(state: dict) -> dict:
        return {"base": pose_doc(X_OW @ state["base"]), "palm": pose_doc(X_OW @ state["palm"]),
                "base_in_world": pose_doc(state["base"]), "joints": state["joints"]}

    start, end = X_OW @ before["base"], X_OW @ held["base"]
    travel = end.translation() - start.translation()
    distance = float(np.linalg.norm(travel))
    return {"hand": hand_model(), "grasp": frames(held), "pre_grasp": frames(before),
            "approach": {"direction": (travel / distance).tolist() if distance > 0 else None,
                         "distance": distance,
                         "waypoints": [pose_doc(_between(start, end, s)) for s in
                                       np.linspace(0.0, 1.0, APPROACH_WAYPOINTS)],
                         "note": "the base's straight path from the pre-grasp to the grasp, "
                                 "rotation interpolated (slerp); the simulated hand closed "
                                 "its fingers along it"}}


def _between(a: RigidTransform, b: RigidTransform, s: float) -> RigidTransform:
    qa, qb = a.rotation().ToQuaternion(), b.rotation().ToQuaternion()
    q = qa.slerp(s, qb)
    return RigidTransform(RotationMatrix(q),
                          (1 - s) * a.translation() + s * b.translation())


def held_state(doc: dict, *, X_WO: RigidTransform | None = None,
               where: str = "the grasp") -> tuple[RigidTransform, np.ndarray, np.ndarray]:
    """(X_WS, p (10,), distal (3,)) that put the hand where an exported grasp's ``grasp``
    block says, around the object at ``X_WO`` (None: the identity): the start frame at the
    base's pose, the base joints at zero, the fingers at their angles.

    Raises:
        InputFileError: for another hand model, or a missing or impossible pose or joint.
    """
    if doc.get("hand", {}).get("sha256") != hand_model()["sha256"]:
        raise InputFileError(f"{where} is for another hand model "
                             f"({doc.get('hand', {}).get('model', 'unknown')}); this is "
                             f"{hand_model()['name']} ({hand_model()['model']})")
    block = doc.get("grasp") or {}
    X_OB = pose_from_doc(block.get("base") or {}, f"{where}: grasp.base")
    joints = block.get("joints") or {}
    missing = [n for n in JOINT_NAMES if n not in joints]
    if missing:
        raise InputFileError(f"{where}: joint angle(s) missing: {', '.join(missing)}")
    angles = {n: float(joints[n]) for n in JOINT_NAMES}
    if not all(math.isfinite(v) for v in angles.values()):
        raise InputFileError(f"{where}: joint angles that are not finite")
    p = np.zeros(len(STATE_NAMES))
    p[len(BASE_JOINTS):] = [angles["f1_spread"], angles["f1_proximal"], angles["f2_proximal"],
                            angles["f3_proximal"]]
    distal = np.array([angles[n] for n in DISTAL_JOINTS])
    X_WO = RigidTransform() if X_WO is None else X_WO
    return X_WO @ X_OB, p, distal
