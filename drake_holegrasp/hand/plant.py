"""A hand in a MultibodyPlant on a PD-driven 6-DoF base (see ``assembly`` for adding one).

The paper's state p = (position, orientation, 4 hand DoF) lives in R^10 here:

    p = (x, y, z, yaw, pitch, roll, spread, f1, f2, f3)

where (x, y, z) and (yaw, pitch, roll) are prismatic and revolute joints
expressed in a *start frame* X_WS given when the hand is added, so p = 0 is
the start pose. The orientation chain is R_S = Rz(yaw) Ry(pitch) Rx(roll)
about the start frame's axes; its gimbal lock (pitch = +-90 deg) is far from
the working range of a grasp approach that starts at p = 0.

All ten DoF are actuated by PD controllers fed through the plant's desired
state port. The joints the model couples (the BH8-280's F2 spread follows F1's) follow
through coupler constraints (so the plant must be discrete with SAP). Each distal joint
has a PD actuator of its own, whose target the finger's transmission sets (the BH8-280's
distal = proximal / 3 until the TorqueSwitch breaks away; see ``transmission``); p holds
the four motors. What differs between hands is the hand's :class:`~.spec.HandSpec`.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from pydrake.common.containers import namedview
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JacobianWrtVariable,
    ModelInstanceIndex,
)

from ..grasping.task_map import HandKinematics
from .layout import MOTOR_INDEX, SPREAD_INDEX, STATE_NAMES, STATE_SIZE
from .spec import BARRETT, HandSpec

# p by name: HandState(p).spread, HandState(p).f3, ... (a view: writes go to p).
HandState = namedview("HandState", STATE_NAMES)

def final_grasp(grasp) -> tuple[RigidTransform, np.ndarray, np.ndarray | None]:
    """Where a finished grasp left the hand: X_WS, p (10,) and the distal angles (3,) (None if
    not recorded), from a GraspResult or a HypothesisRecord (``start_pose`` 4 x 4,
    ``final_state`` by STATE_NAMES, ``final_distal``)."""
    X = np.asarray(grasp.start_pose, float)
    state, distal = grasp.final_state, grasp.final_distal
    return (RigidTransform(RotationMatrix(X[:3, :3]), X[:3, 3]),
            np.array([state[n] for n in STATE_NAMES], float),
            None if distal is None else np.asarray(distal, float))


class Hand:
    """Handles to a hand added to a plant (see :func:`~.assembly.add_hand`).

    Attributes:
        spec: what the hand is (its HandSpec).
        plant: the plant it was added to.
        instance: the hand's model instance (base joints included).
        start: X_WS, the default pose of the start frame in which p is expressed.
        start_frame: that frame. Its pose is a parameter of each plant context
            (``set_start``), so one plant serves every start pose.
        joints: the ten actuated joints in p order.

    The index maps below need a finalised plant.
    """

    def __init__(self, plant: MultibodyPlant, instance: ModelInstanceIndex,
                 start: RigidTransform, start_frame: FixedOffsetFrame, *, joints: list,
                 spec: HandSpec = BARRETT):
        self.plant, self.instance, self.start, self.joints = plant, instance, start, joints
        self.spec = spec
        self.start_frame = start_frame
        self._frames: dict[str, object] = {}

    def set_final_grasp(self, context, grasp) -> None:
        """Pose the hand in a plant context where a finished grasp left it (its start frame,
        state and distal angles; see :func:`final_grasp`)."""
        start, p, distal = final_grasp(grasp)
        self.set_start(context, start)
        self.set_positions(context, p, distal)

    def set_start(self, context, X_WS: RigidTransform) -> None:
        """Move the start frame (the pose p = 0 stands for) in a plant context."""
        self.start_frame.SetPoseInParentFrame(context, X_WS)

    def _require_finalized(self) -> None:
        if not self.plant.is_finalized():
            raise RuntimeError("call plant.Finalize() before using the hand's state maps")

    @cached_property
    def q_index(self) -> np.ndarray:
        """(10,) position index in the plant's q of each p coordinate."""
        self._require_finalized()
        return np.array([j.position_start() for j in self.joints])

    @cached_property
    def distal_q_index(self) -> np.ndarray:
        """(3,) position index in the plant's q of the F1, F2, F3 distal joints."""
        self._require_finalized()
        return np.array([self.plant.GetJointByName(n, self.instance).position_start()
                         for n in self.spec.distal_joints])

    @cached_property
    def proximal_v_index(self) -> np.ndarray:
        """(3,) velocity index in the plant's v of the F1, F2, F3 proximal joints."""
        self._require_finalized()
        return np.array([self.joints[i].velocity_start() for i in MOTOR_INDEX])

    @cached_property
    def coupled(self) -> list[tuple[int, int, float]]:
        """(follower q index, leader q index, ratio) of each coupled joint.

        The model's mimic constraints (the BH8-280's F2 spread follows F1's) and each
        distal at the hand's ratio of its proximal while the TorqueSwitch is engaged (the
        nominal coupling that p and the Jacobians assume), leaders before their followers.
        """
        self._require_finalized()
        spec = self.spec

        def q(name: str) -> int:
            return self.plant.GetJointByName(name, self.instance).position_start()

        on_p = [f for f in spec.followers if f[1] in spec.hand_joints]
        on_distal = [f for f in spec.followers if f[1] not in spec.hand_joints]
        distal = list(zip(spec.distal_joints, spec.hand_joints[1:], spec.distal_ratio))
        return [(q(f), q(lead), ratio) for f, lead, ratio in [*on_p, *distal, *on_distal]]

    @cached_property
    def actuator_order(self) -> np.ndarray:
        """Source of each entry of the desired-state port (ordered by actuator index):
        its p index for the ten p joints, or STATE_SIZE + k for finger k's distal."""
        self._require_finalized()
        source = {j.index(): i for i, j in enumerate(self.joints)}
        for k, name in enumerate(self.spec.distal_joints):
            source[self.plant.GetJointByName(name, self.instance).index()] = STATE_SIZE + k
        return np.array([source[self.plant.get_joint_actuator(a).joint().index()]
                         for a in self.plant.GetJointActuatorIndices(self.instance)])

    # -- p <-> plant state --------------------------------------------------
    def set_positions(self, context, p, distal=None) -> None:
        """Write p (10,) and the coupled joints into a plant context.

        Args:
            distal: (3,) distal angles; None for the engaged 1/3 of each proximal.
        """
        q = self.plant.GetPositions(context).copy()
        q = self.positions_from_state(p, q, distal)
        self.plant.SetPositions(context, q)

    def positions_from_state(self, p, q_all: np.ndarray, distal=None) -> np.ndarray:
        """The full plant q with the hand part set from p (coupled joints follow)."""
        p = np.asarray(p, dtype=float).reshape(STATE_SIZE)
        q = np.array(q_all, dtype=float, copy=True)
        q[self.q_index] = p
        for follower, leader, ratio in self.coupled:
            q[follower] = ratio * q[leader]
        if distal is not None:
            q[self.distal_q_index] = distal
            distals = set(self.distal_q_index.tolist())
            for follower, leader, ratio in self.coupled:  # the joints mimicking a distal
                if leader in distals:
                    q[follower] = ratio * q[leader]
        return q

    def lock_fingers(self, context) -> None:
        """Lock the motors' finger joints where they are in this context (SAP): the BH8-280's
        worm drives do not backdrive, so a closed hand holds its posture under load. The
        spread and the mimicking joints stay as they are: locking F2's spread beside its
        coupler constraint makes SAP fail (NaN)."""
        for name in self.spec.finger_joints:
            self.plant.GetJointByName(name, self.instance).Lock(context)

    def distal_angles(self, q_all: np.ndarray) -> np.ndarray:
        """(3,) the F1, F2, F3 distal angles read from a full plant q."""
        return np.asarray(q_all, dtype=float)[self.distal_q_index].copy()

    def state_from_positions(self, q_all: np.ndarray) -> np.ndarray:
        """p (10,) read from a full plant q."""
        return np.asarray(q_all, dtype=float)[self.q_index].copy()

    def get_state(self, context) -> np.ndarray:
        return self.state_from_positions(self.plant.GetPositions(context))

    def dq_dp(self) -> np.ndarray:
        """(nq, 10) derivative of the plant positions with respect to p (constant)."""
        return self._dq_dp.copy()

    @cached_property
    def _dq_dp(self) -> np.ndarray:
        self._require_finalized()
        s = np.zeros((self.plant.num_positions(), STATE_SIZE))
        s[self.q_index, np.arange(STATE_SIZE)] = 1.0
        for follower, leader, ratio in self.coupled:  # leaders come first
            s[follower] = ratio * s[leader]
        return s

    def frame(self, name: str):
        """The hand's frame of that name (looked up once)."""
        if name not in self._frames:
            self._frames[name] = self.plant.GetFrameByName(name, self.instance)
        return self._frames[name]

    @cached_property
    def _curve_points_by_frame(self) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """The control points grouped by frame: (frame, flat indices into the (2 * n)
        points, (3, n) points in that frame); one kinematics query per frame."""
        groups: dict[str, list] = {}
        n = self.spec.curve_points
        for c, curve in enumerate(self.spec.control_curves):
            for k, (frame, point) in enumerate(curve.points):
                groups.setdefault(frame, []).append((c * n + k, point))
        return [(f, np.array([i for i, _ in g]), np.array([p for _, p in g], float).T)
                for f, g in groups.items()]

    def desired_state(self, p_desired, v_desired=None, distal=None) -> np.ndarray:
        """The vector for the plant's desired-state port of this instance (2 x 13).

        Args:
            p_desired: (10,) target p; v_desired: (10,) target velocities (zeros).
            distal: (3,) distal joint targets; None for the hand's distal ratio (the
                BH8-280's 1/3) of each target proximal.
        """
        p_desired = np.asarray(p_desired, dtype=float).reshape(STATE_SIZE)
        v = np.zeros(STATE_SIZE) if v_desired is None else np.asarray(v_desired, float)
        if distal is None:
            distal = np.asarray(self.spec.distal_ratio) * p_desired[MOTOR_INDEX]
        q_src = np.concatenate([p_desired, np.asarray(distal, dtype=float).reshape(3)])
        v_src = np.concatenate([v, np.zeros(3)])
        return np.concatenate([q_src[self.actuator_order], v_src[self.actuator_order]])

    # -- geometry ---------------------------------------------------------
    def palm_pose(self, context) -> RigidTransform:
        """X_W_palmcentre: origin at the palm surface centre, z along the palm normal."""
        return self.frame("palm_centre").CalcPoseInWorld(context)

    def palm_centre_and_normal(self, context) -> tuple[np.ndarray, np.ndarray]:
        X = self.palm_pose(context)
        return X.translation().copy(), X.rotation().matrix()[:, 2].copy()

    def control_curves(self, context) -> np.ndarray:
        """(2, n, 3) world positions of the control points of alpha_1 and alpha_2."""
        n_curves, n = len(self.spec.control_curves), self.spec.curve_points
        out = np.zeros((n_curves * n, 3))
        world = self.plant.world_frame()
        for frame, rows, local in self._curve_points_by_frame:
            out[rows] = self.plant.CalcPointsPositions(context, self.frame(frame), local,
                                                       world).T
        return out.reshape(n_curves, n, 3)

    def control_curve_jacobians(self, context) -> tuple[np.ndarray, np.ndarray]:
        """Control points and their Jacobians with respect to p.

        Returns:
            (points (2, n, 3), jacobians (2, n, 3, 10)): d(point)/dp, from
            Drake's translational point Jacobians (w.r.t. qdot) and the
            constant coupling map dq/dp.
        """
        plant = self.plant
        world = plant.world_frame()
        s = self._dq_dp
        n_curves, per_curve = len(self.spec.control_curves), self.spec.curve_points
        n = n_curves * per_curve
        pts = np.zeros((n, 3))
        jac = np.zeros((n, 3, STATE_SIZE))
        for frame, rows, local in self._curve_points_by_frame:
            f = self.frame(frame)
            pts[rows] = plant.CalcPointsPositions(context, f, local, world).T
            j_q = plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kQDot, f, local, world, world)
            jac[rows] = (j_q @ s).reshape(len(rows), 3, STATE_SIZE)
        return (pts.reshape(n_curves, per_curve, 3),
                jac.reshape(n_curves, per_curve, 3, STATE_SIZE))

    def kinematics(self, context) -> HandKinematics:
        """Control curves, palm centre and collision samples with their Jacobians wrt p."""
        curves, curve_jac = self.control_curve_jacobians(context)
        palm = self.palm_centre_and_normal(context)[0]
        palm_jac = self.point_jacobian(context, "palm_centre")
        pts, jacs, radii = [], [], []
        plant, world = self.plant, self.plant.world_frame()
        s = self._dq_dp
        for frame_name, local, radius in self.spec.collision_samples:
            f = self.frame(frame_name)
            pts.append(plant.CalcPointsPositions(context, f, local.T, world).T)
            j = plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kQDot, f, local.T, world, world)
            jacs.append((j @ s).reshape(len(local), 3, STATE_SIZE))
            radii.append(np.full(len(local), radius))
        return HandKinematics(curves, curve_jac, palm, palm_jac, np.concatenate(pts),
                              np.concatenate(jacs), np.concatenate(radii))

    def reach_profile(self, context, angles, spread: float = 0.0) -> np.ndarray:
        """(k,) how far the hand reaches along its palm normal (m, from its base: the farthest
        collision sample's centre plus radius) with every finger motor at each of ``angles``
        (k,) rad and the spread at ``spread``. ``context``: a scratch plant context (its
        start and positions are overwritten)."""
        plant, world = self.plant, self.plant.world_frame()
        self.set_start(context, RigidTransform())
        out = []
        for angle in np.asarray(angles, float):
            p = np.zeros(STATE_SIZE)
            p[SPREAD_INDEX], p[MOTOR_INDEX] = spread, angle
            self.set_positions(context, p)
            out.append(max(float((plant.CalcPointsPositions(context, self.frame(name),
                                                           local.T, world)[2] + radius).max())
                           for name, local, radius in self.spec.collision_samples))
        return np.array(out)

    def point_jacobian(self, context, frame_name: str, point=(0.0, 0.0, 0.0)) -> np.ndarray:
        """(3, 10) Jacobian with respect to p of a point fixed in a hand frame."""
        plant = self.plant
        j_q = plant.CalcJacobianTranslationalVelocity(
            context, JacobianWrtVariable.kQDot, self.frame(frame_name),
            np.asarray(point, float).reshape(3, 1), plant.world_frame(), plant.world_frame())
        return j_q @ self._dq_dp


#: The name the Barrett-only versions of this package gave :class:`Hand`.
BarrettHand = Hand
