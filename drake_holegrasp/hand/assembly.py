"""Adding a hand to a MultibodyPlant: its model, a PD-driven 6-DoF base from a start frame,
the finger drives, and its default posture (``add_hand``; ``add_barrett_hand`` for the
BH8-280)."""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    PdControllerGains,
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
    UnitInertia,
)

from ..errors import SettingError
from .layout import BASE_JOINTS, MOTOR_INDEX, STATE_SIZE
from .plant import Hand
from .spec import BARRETT, HandSpec, check_model, hand_spec

# Default PD gains: (kp, kd) per DoF kind.
BASE_TRANSLATION_GAINS = (4000.0, 150.0)
BASE_ROTATION_GAINS = (300.0, 12.0)
BASE_FORCE_LIMIT = 400.0  # N
BASE_TORQUE_LIMIT = 60.0  # N m


def add_hand(
    plant: MultibodyPlant,
    start: RigidTransform | None = None,
    *,
    hand: str | HandSpec = BARRETT,
    name: str | None = None,
    finger_gains: tuple[float, float] | None = None,
    base_gains: tuple[tuple[float, float], tuple[float, float]] = (
        BASE_TRANSLATION_GAINS, BASE_ROTATION_GAINS),
    p_initial=None,
) -> Hand:
    """Add a hand on an actuated 6-DoF base to an (unfinalised) plant.

    Args:
        plant: a discrete MultibodyPlant (SAP is needed for the couplers).
        start: X_WS, the pose of the hand's palm body frame at p = 0.
        hand: the hand, by name or HandSpec (``spec.HANDS``).
        name: model instance name (None: ``"barrett"`` for the BH8-280, else the hand's name).
        finger_gains: (kp, kd) of the hand's actuators (None: the hand's own).
        base_gains: ((kp, kd) translation, (kp, kd) rotation) of the base actuators.
        p_initial: (10,) the default p (zeros: the start pose with a flat, open hand);
            the distals default to the hand's ratio of their proximals.

    Gravity is disabled for the hand (a real hand hangs from an arm). Call
    ``plant.Finalize()`` afterwards, then use the returned handles.

    Example:
        >>> from pydrake.multibody.plant import MultibodyPlant
        >>> plant = MultibodyPlant(0.01)
        >>> hand = add_hand(plant, hand="shadow")
        >>> plant.Finalize()
        >>> hand.spec.title
        'Shadow Dexterous Hand (thumb, index, middle)'
        >>> plant.num_actuators()  # the base's six, the spread, three finger motors, 3 distal
        13
    """
    spec = hand_spec(hand)
    name = name or ("barrett" if spec is BARRETT else spec.name)
    start = start or RigidTransform()
    if not spec.model_path.is_file():
        raise SettingError(f"hand {spec.name!r}: its model {spec.model_path} is not a file")
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (instance,) = parser.AddModels(str(spec.model_path))
    check_model(spec, lambda f: plant.HasFrameNamed(f, instance),
                lambda j: plant.HasJointNamed(j, instance))
    if plant.GetModelInstanceName(instance) != name:
        plant.RenameModelInstance(instance, name)
    start_frame = plant.AddFrame(FixedOffsetFrame(f"{name}_start", plant.world_frame(), start))
    joints = _add_base_joints(plant, instance, start_frame, base_gains, spec.palm_body)
    kp, kd = finger_gains or spec.finger_gains
    for jname in (*spec.hand_joints, *spec.distal_joints):
        act = plant.GetJointActuatorByName(jname, instance)
        act.set_controller_gains(PdControllerGains(p=kp, d=kd))
    joints += [plant.GetJointByName(jname, instance) for jname in spec.hand_joints]
    _set_default_posture(plant, instance, joints, p_initial, spec)
    plant.set_gravity_enabled(instance, False)
    return Hand(plant, instance, start, start_frame, joints=joints, spec=spec)


def add_barrett_hand(plant: MultibodyPlant, start: RigidTransform | None = None,
                     **options) -> Hand:
    """Add the BH8-280 on an actuated 6-DoF base (:func:`add_hand` with the Barrett).

    Example:
        >>> from pydrake.multibody.plant import MultibodyPlant
        >>> plant = MultibodyPlant(0.01)
        >>> hand = add_barrett_hand(plant)
        >>> plant.Finalize()
        >>> plant.num_actuators()  # the base's six, the spread, three finger motors, 3 distal
        13
    """
    if "hand" in options:
        raise SettingError("add_barrett_hand adds the BH8-280; use add_hand(hand=...) for "
                           "another hand")
    return add_hand(plant, start, hand=BARRETT, **options)


def _add_base_joints(plant: MultibodyPlant, instance, start_frame, base_gains,
                     palm_body: str) -> list:
    """The 6-DoF base from the start frame to the palm: x, y, z prismatic, then
    rotations about z, y, x (see BASE_JOINTS), each with a PD actuator."""
    tiny = SpatialInertia(1e-3, np.zeros(3), UnitInertia(1e-4, 1e-4, 1e-4))
    axes = [np.eye(3)[0], np.eye(3)[1], np.eye(3)[2], np.eye(3)[2], np.eye(3)[1], np.eye(3)[0]]
    palm = plant.GetBodyByName(palm_body, instance)
    parent, joints = start_frame, []
    for k, (jname, axis) in enumerate(zip(BASE_JOINTS, axes)):
        last = k == len(BASE_JOINTS) - 1
        child = palm if last else plant.AddRigidBody(f"{jname}_link", instance, tiny)
        if k < 3:
            joint = PrismaticJoint(jname, parent, child.body_frame(), axis)
            joint.set_position_limits([-2.0], [2.0])
        else:
            joint = RevoluteJoint(jname, parent, child.body_frame(), axis, damping=0.0)
        joint = plant.AddJoint(joint)
        act = plant.AddJointActuator(f"{jname}_actuator", joint,
                                     BASE_FORCE_LIMIT if k < 3 else BASE_TORQUE_LIMIT)
        kp, kd = base_gains[0] if k < 3 else base_gains[1]
        act.set_controller_gains(PdControllerGains(p=kp, d=kd))
        joints.append(joint)
        parent = child.body_frame()
    return joints


def _set_default_posture(plant: MultibodyPlant, instance, joints: list, p_initial,
                         spec: HandSpec) -> None:
    """Default positions: p_initial (10,) on the base and motor joints (zeros if None), the
    distals at the hand's ratio of their proximals, the mimicking joints after their leaders."""
    p_initial = np.zeros(STATE_SIZE) if p_initial is None else np.asarray(p_initial, float)
    value = {}
    for joint, v in zip(joints, p_initial):
        joint.set_default_positions([v])
        value[joint.name()] = v
    for k, jname in enumerate(spec.distal_joints):
        value[jname] = min(spec.distal_ratio[k] * p_initial[MOTOR_INDEX[k]],
                           spec.distal_upper[k])
        plant.GetJointByName(jname, instance).set_default_positions([value[jname]])
    for follower, leader, ratio in spec.followers:
        plant.GetJointByName(follower, instance).set_default_positions([ratio * value[leader]])
