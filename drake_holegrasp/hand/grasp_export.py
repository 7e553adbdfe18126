"""A finished grasp as a robot reads it: the hand's poses in the object's frame, its joint
angles by name, the pre-grasp and the approach (as GraspIt! saves a hand's pose and DOF
values, and MoveIt's grasp messages carry the pre-grasp posture and the approach); and back.

Frames (every pose a translation in m, a unit quaternion (w, x, y, z, Drake's order) and the
same as a 4 x 4):

- the object frame ``O``: the input file's frame after ``--units`` and ``--scale``. Every
  simulation here holds the object at the world origin, turned by ``--object-pose``
  (:mod:`drake_holegrasp.objects.object_pose`) or not: ``X_WO`` is that turn (the identity
  when none);
- the hand's ``base`` frame: its root link (the BH8-280's ``bh_palm``, the Shadow hand's
  ``sh_palm``), where an arm's flange mounts it; z is the palm normal and the approach
  direction;
- ``palm_centre``: the palm surface's centre, the hand's palm height along the base's z.

The ``hand`` block names the hand (``id``, as ``--hand`` does) and its model's digest.
"""

from __future__ import annotations

import hashlib
import math
from functools import cache

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from ..errors import InputFileError
from .layout import BASE_JOINTS, STATE_NAMES
from .planning import hand_alone
from .plant import final_grasp
from .spec import DEFAULT_HAND, HANDS, HandSpec, hand_spec

#: The version of the exported grasp's layout.
GRASP_FORMAT = "drake_holegrasp.grasp/1"
#: Points on the approach from the pre-grasp to the grasp, both included.
APPROACH_WAYPOINTS = 5


def joint_names(hand: str | HandSpec = DEFAULT_HAND) -> tuple[str, ...]:
    """A hand's joints in an exported grasp, by their names in the model: the spread and
    the joints mimicking it, the proximals, the distals, then the other mimicking joints."""
    spec = hand_spec(hand)
    spread = spec.hand_joints[0]
    return (spread, *[f for f, lead, _ in spec.followers if lead == spread],
            *spec.hand_joints[1:], *spec.distal_joints,
            *[f for f, lead, _ in spec.followers if lead != spread])


#: The BH8-280's joints in an exported grasp.
JOINT_NAMES = joint_names()


@cache
def hand_model(hand: str = DEFAULT_HAND) -> dict:
    """The hand an exported grasp is for: its name, model file, digest and frame conventions."""
    spec = hand_spec(hand)
    return {"name": "Barrett BH8-280" if spec.name == DEFAULT_HAND else spec.title,
            "id": spec.name, "model": spec.model_path.name,
            "sha256": hashlib.sha256(spec.model_path.read_bytes()).hexdigest(),
            "base_frame": spec.palm_body,
            "palm_frame": "palm_centre",
            "convention": f"z of the base frame is the palm normal and the approach "
                          f"direction; the palm surface is {spec.palm_height:g} m along it "
                          "(palm_centre); joint angles in rad, zero the flat open hand"}


def hand_of(doc: dict, where: str = "the grasp") -> str:
    """The name of the hand an exported grasp (or grasp list) is for, by its model's digest.

    Raises:
        InputFileError: the digest is none of this package's hands'.
    """
    digest = (doc.get("hand") or {}).get("sha256")
    for name in HANDS:
        if hand_model(name)["sha256"] == digest:
            return name
    raise InputFileError(f"{where} is for another hand model "
                         f"({(doc.get('hand') or {}).get('model', 'unknown')}); the hands "
                         "here are " + ", ".join(
                             f"{hand_model(n)['name']} ({hand_model(n)['model']})"
                             for n in HANDS))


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


def _hand_at(X_WS: RigidTransform, p, distal, name: str) -> dict:
    """The hand's base and palm poses (world) and joint angles at a state."""
    hand, context = hand_alone(name)
    hand.set_start(context, X_WS)
    hand.set_positions(context, np.asarray(p, float), distal)
    plant = hand.plant
    base = plant.GetBodyByName(hand.spec.palm_body, hand.instance).EvalPoseInWorld(context)
    joints = {j: float(plant.GetJointByName(j, hand.instance).get_angle(context))
              for j in joint_names(name)}
    return {"base": base, "palm": hand.palm_pose(context), "joints": joints}


def export_grasp(grasp, *, p_start, X_WO: RigidTransform | None = None,
                 hand: str | None = None) -> dict:
    """A finished grasp (a GraspResult or its record) as a robot reads it.

    Args:
        grasp: has ``start_pose`` (X_WS, 4 x 4), ``final_state`` (p by name) and
            ``final_distal``.
        p_start: (10,) the hand's state as the simulation started (the controller's
            pre-shape, ``ControllerParams.initial_state()``): the pre-grasp.
        X_WO: the object's pose in the world (None: the identity, an object not turned).
        hand: the hand (None: the grasp's own, the BH8-280 for a record that names none).

    Returns:
        {"hand", "grasp", "pre_grasp", "approach"}: poses of the base and palm in the
        object frame (and the world), the joint angles by name, and the approach from the
        pre-grasp's base to the grasp's (direction, distance, waypoints): the hand's
        simulated path where the grasp has one (``path``: each waypoint the base's pose, the
        joint angles and the time), else the straight path between the two.
    """
    X_WO = RigidTransform() if X_WO is None else X_WO
    X_OW = X_WO.inverse()
    X_WS, p, distal = final_grasp(grasp)
    hand = hand or getattr(grasp, "hand", None) or DEFAULT_HAND
    held, before = _hand_at(X_WS, p, distal, hand), _hand_at(X_WS, p_start, None, hand)

    def frames(state: dict) -> dict:
        return {"base": pose_doc(X_OW @ state["base"]), "palm": pose_doc(X_OW @ state["palm"]),
                "base_in_world": pose_doc(state["base"]), "joints": state["joints"]}

    start, end = X_OW @ before["base"], X_OW @ held["base"]
    travel = end.translation() - start.translation()
    distance = float(np.linalg.norm(travel))
    approach = {"direction": (travel / distance).tolist() if distance > 0 else None,
                "distance": distance}
    path = getattr(grasp, "path", None)
    if path:
        approach["waypoints"] = [
            {**pose_doc(X_OW @ state["base"]), "joints": state["joints"], "t": float(t)}
            for t, state in ((t, _hand_at(X_WS, p_k, d_k, hand))
                             for t, p_k, d_k in zip(path["t"], path["p"], path["distal"]))]
        approach["note"] = ("the hand's simulated path from the pre-grasp to the grasp: the "
                            "base's pose and the joint angles at each waypoint's time (s)")
    else:
        approach["waypoints"] = [pose_doc(_between(start, end, s))
                                 for s in np.linspace(0.0, 1.0, APPROACH_WAYPOINTS)]
        approach["note"] = ("the base's straight path from the pre-grasp to the grasp, "
                            "rotation interpolated (slerp); the simulated hand closed its "
                            "fingers along it (this record holds no simulated path)")
    return {"hand": hand_model(hand), "grasp": frames(held), "pre_grasp": frames(before),
            "approach": approach}


def _between(a: RigidTransform, b: RigidTransform, s: float) -> RigidTransform:
    qa, qb = a.rotation().ToQuaternion(), b.rotation().ToQuaternion()
    q = qa.slerp(s, qb)
    return RigidTransform(RotationMatrix(q),
                          (1 - s) * a.translation() + s * b.translation())


def held_state(doc: dict, *, X_WO: RigidTransform | None = None,
               where: str = "the grasp") -> tuple[RigidTransform, np.ndarray, np.ndarray]:
    """(X_WS, p (10,), distal (3,)) that put the hand where an exported grasp's ``grasp``
    block says, around the object at ``X_WO`` (None: the identity): the start frame at the
    base's pose, the base joints at zero, the fingers at their angles (the hand is the one
    :func:`hand_of` finds).

    Raises:
        InputFileError: for another hand model, or a missing or impossible pose or joint.
    """
    spec = hand_spec(hand_of(doc, where))
    names = joint_names(spec)
    block = doc.get("grasp") or {}
    X_OB = pose_from_doc(block.get("base") or {}, f"{where}: grasp.base")
    joints = block.get("joints") or {}
    missing = [n for n in names if n not in joints]
    if missing:
        raise InputFileError(f"{where}: joint angle(s) missing: {', '.join(missing)}")
    angles = {n: float(joints[n]) for n in names}
    if not all(math.isfinite(v) for v in angles.values()):
        raise InputFileError(f"{where}: joint angles that are not finite")
    p = np.zeros(len(STATE_NAMES))
    p[len(BASE_JOINTS):] = [angles[n] for n in spec.hand_joints]
    distal = np.array([angles[n] for n in spec.distal_joints])
    X_WO = RigidTransform() if X_WO is None else X_WO
    return X_WO @ X_OB, p, distal
