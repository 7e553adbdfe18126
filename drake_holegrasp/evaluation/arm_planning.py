"""The arm's plan for an exported grasp (issue 37 item 4): where its base stands on the table,
its inverse kinematics along the hand's path, and the timed targets of its joints and the
hand's fingers (:func:`arm_plan`); ``evaluation.arm_pick`` executes it.

The path is the exported grasp's simulated one where the export carries it (the base's poses
and the joint angles along the approach, replayed at their own pace from
``REPLAY_REACH`` of the grasp), else a straight approach from ``PRE_GRASP`` back along it with
the fingers in their pre-shape and a closing at the grasp; then the lift. A place for the base
is accepted when every pose solves, no joint jumps between them, and the arm's links keep clear
of the table and the object along the whole path (:mod:`.arm_clearance`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import Solve

from ..hand.grasp_export import pose_from_doc
from ..hand.layout import DISTAL_JOINTS, HAND_JOINTS
from .arm_clearance import ARM_LINKS, PathClearance, joint_path, path_clearance
from .arm_model import ReachError, add_arm_and_hand
from .protocols import PICK_HOLD, PICK_SHAKE, PICK_SHAKE_AMPLITUDE, Perturbation, Protocol

#: The pre-grasp: this far back from the grasp along the exported approach (m).
PRE_GRASP = 0.15
#: The finger motors' push past the grasp's proximal angles (rad): the pick test's.
SQUEEZE = Protocol.squeeze
#: The pick test's shake frequency (Hz), which the arm's shake keeps.
SHAKE_FREQUENCY = Perturbation.shake_frequency
#: A simulated path is replayed from its first waypoint this close to the grasp's base (m):
#: the controller's start is half a metre out, where the path only carries the hand in.
REPLAY_REACH = 0.3
#: How the arm approaches: "straight" (the default: from PRE_GRASP back along the approach,
#: fingers pre-shaped, then the close) or "simulated" (the export's simulated path replayed).
FOLLOW_MODES = ("straight", "simulated")
#: The poses after the grasp in :func:`grasp_path`, as multiples of the pick test's shake
#: amplitude from the lifted grasp: the lifted pose and the shake's + and - extremes.
LIFTED_SIGNS = (0.0, 1.0, -1.0)
#: Where the arm's base may stand: this far from the object's origin (m), facing it.
BASE_RADII = (0.95, 0.8, 0.65, 0.5, 1.1)
#: ... at these angles (rad) from the approach's horizontal direction.
BASE_ANGLES = (0.0, 0.5, -0.5, 1.0, -1.0)


class ArmKinematics:
    """Inverse kinematics of the arm for the hand base's pose, the fingers held open."""

    def __init__(self, arm_base: RigidTransform):
        self.arm_base = arm_base
        self.plant = MultibodyPlant(0.0)
        _, hand, joints = add_arm_and_hand(self.plant, arm_base, actuated=False)
        self.plant.Finalize()
        self.context = self.plant.CreateDefaultContext()
        self.base = self.plant.GetFrameByName("bh_palm", hand)
        self.index = [j.position_start() for j in joints]
        self.lower = self.plant.GetPositionLowerLimits()[self.index]
        self.upper = self.plant.GetPositionUpperLimits()[self.index]
        self.links = {name: self.plant.GetBodyByName(name) for name in ARM_LINKS}

    def link_poses(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Each checked link's (4, 4) pose in the world at arm joint angles ``q`` (7,)."""
        positions = self.plant.GetPositions(self.context).copy()
        positions[self.index] = q
        self.plant.SetPositions(self.context, positions)
        return {name: self.plant.EvalBodyPoseInWorld(self.context, body).GetAsMatrix4()
                for name, body in self.links.items()}

    def solve(self, X_WB: RigidTransform, seed: np.ndarray, *, tries: int = 20) -> np.ndarray:
        """(7,) joint angles putting the hand base at X_WB (1 mm, 0.01 rad), from ``seed``
        and then from seeded random starts; raises ReachError if none converges."""
        rng = np.random.default_rng(0)
        for k in range(tries + 1):
            start = seed if k == 0 else 0.8 * rng.uniform(self.lower, self.upper)
            q = self._solve_from(X_WB, start)
            if q is not None:
                return q
        raise ReachError(f"the arm at {np.round(self.arm_base.translation(), 3).tolist()} "
                         f"cannot put the hand base at "
                         f"{np.round(X_WB.translation(), 3).tolist()}")

    def _solve_from(self, X_WB: RigidTransform, start: np.ndarray) -> np.ndarray | None:
        plant = self.plant
        ik = InverseKinematics(plant, self.context, with_joint_limits=True)
        q, prog = ik.q(), ik.get_mutable_prog()
        p = X_WB.translation()
        ik.AddPositionConstraint(self.base, np.zeros(3), plant.world_frame(), p - 1e-3,
                                 p + 1e-3)
        ik.AddOrientationConstraint(self.base, RotationMatrix(), plant.world_frame(),
                                    X_WB.rotation(), 0.01)
        guess = plant.GetPositions(self.context).copy()
        guess[self.index] = start
        for i in set(range(plant.num_positions())) - set(self.index):  # the fingers: open
            prog.AddBoundingBoxConstraint(guess[i], guess[i], q[i])
        prog.AddQuadraticErrorCost(0.01 * np.eye(plant.num_positions()), guess, q)
        prog.SetInitialGuess(q, guess)
        result = Solve(prog)
        return result.GetSolution(q)[self.index] if result.is_success() else None


@dataclass
class ArmPlan:
    """The arm's path for one grasp: knot times (s), arm joint angles (7, k), and the
    hand's finger targets (by actuator name) open and closed."""

    arm_base: RigidTransform
    times: list
    arm: np.ndarray
    fingers_open: dict
    fingers_closed: dict
    t_arrive: float
    t_closed: float
    t_lift: float
    t_end: float
    clearance: PathClearance | None = None
    #: the fingers' targets along a replayed simulated path: knot times (s) and targets by
    #: actuator name (None: open until ``t_arrive``, then closed by ``t_closed``)
    finger_times: list | None = None
    finger_knots: list | None = None


def replayed_waypoints(doc: dict, follow: str = "simulated") -> list[dict]:
    """The waypoints of an exported grasp's simulated path that the arm replays (each with
    the base's pose, the joint angles and the time), from the first within REPLAY_REACH of
    the grasp's base; empty for ``follow="straight"``.

    Raises:
        ValueError: an unknown ``follow``, or "simulated" for a grasp exported without its
            path.
    """
    if follow not in FOLLOW_MODES:
        raise ValueError(f"follow must be one of {', '.join(FOLLOW_MODES)}, got {follow!r}")
    if follow == "straight":
        return []
    waypoints = (doc.get("approach") or {}).get("waypoints") or []
    if not waypoints or "joints" not in waypoints[0]:
        raise ValueError("this grasp was exported without its simulated path (a record "
                         "from before the path was kept): follow it straight")
    end = np.asarray(doc["grasp"]["base"]["translation"], float)
    near = [np.linalg.norm(np.asarray(w["translation"], float) - end) <= REPLAY_REACH
            for w in waypoints]
    return waypoints[int(np.argmax(near)):]


def grasp_path(doc: dict, X_WO: RigidTransform, *, lift: float, steps: int = 5,
               follow: str = "straight") -> list[RigidTransform]:
    """The hand base's poses (world): the pre-grasp and ``steps`` along the straight
    approach to the grasp, or (``follow="simulated"``) the simulated path's replayed
    waypoints (:func:`replayed_waypoints`); then the grasp lifted by ``lift`` (m), and that
    pose moved by + and - the pick test's shake amplitude (the shake's two extremes, along
    the world's diagonal where the test's is along its start frame's)."""
    X_WG = X_WO @ pose_from_doc(doc["grasp"]["base"], "the grasp: grasp.base")
    replayed = replayed_waypoints(doc, follow)
    if replayed:
        path = [X_WO @ pose_from_doc(w, f"the grasp: approach waypoint {k}")
                for k, w in enumerate(replayed)]
    else:
        X_WF = X_WO @ pose_from_doc(doc["pre_grasp"]["base"], "the grasp: pre_grasp.base")
        back = X_WF.translation() - X_WG.translation()
        back = back / max(np.linalg.norm(back), 1e-9) * PRE_GRASP
        path = [RigidTransform(X_WG.rotation(), X_WG.translation() + (1 - s) * back)
                for s in np.linspace(0.0, 1.0, steps + 1)]
    lifted = X_WG.translation() + [0.0, 0.0, lift]
    return path + [RigidTransform(X_WG.rotation(), lifted + sign * np.asarray(
        PICK_SHAKE_AMPLITUDE, float)) for sign in LIFTED_SIGNS]



#: Knots a period of the arm's shake: a sine through the lifted pose's joints and those of
#: the shake's two extremes (joint space is all but straight over 2 cm), smooth enough that
#: the arm's drives follow it as the pick test's wrist moves.
SHAKE_KNOTS = 16


def shake_knots(lifted: list, duration: float) -> tuple[np.ndarray, list]:
    """(times from the shake's start (s), joint angles (7,) at each) of a ``duration`` s
    shake at SHAKE_FREQUENCY from ``lifted`` = (the lifted pose's joints, the + extreme's,
    the - extreme's)."""
    t = np.arange(1, int(round(duration * SHAKE_FREQUENCY * SHAKE_KNOTS)) + 1) / (
        SHAKE_FREQUENCY * SHAKE_KNOTS)
    phase = np.sin(2 * np.pi * SHAKE_FREQUENCY * t)
    centre, plus, minus = (np.asarray(q, float) for q in lifted)
    return t, [centre + s * (plus - centre) if s >= 0 else centre - s * (minus - centre)
               for s in phase]


def place_arm(doc: dict, X_WO: RigidTransform, table: float, *, lift: float,
              distance=None, follow: str = "straight") -> tuple[RigidTransform, list,
                                                                 PathClearance]:
    """(the arm's base pose, its joint angles for each pose of ``grasp_path``, the path's
    clearance) at the first candidate place on the table, round the object, from which the
    whole path solves and along which the arm's links keep ``ARM_CLEARANCE`` from the table
    and the object (``distance``: its signed distance field in the world; None: the table
    only).

    Raises:
        ReachError: from none of the places tried (the last blocked path's reason with it).
    """
    path = grasp_path(doc, X_WO, lift=lift, follow=follow)
    grasp = path[-len(LIFTED_SIGNS) - 1]
    away = path[0].translation() - grasp.translation()  # the approach, backwards
    heading = np.arctan2(away[1], away[0]) if np.hypot(away[0], away[1]) > 1e-6 else 0.0
    centre = X_WO.translation()
    kinematics = ArmKinematics(RigidTransform())  # one plant: the path in each base's frame
    blocked = None
    for radius in BASE_RADII:
        for angle in BASE_ANGLES:
            yaw = heading + angle
            spot = centre[:2] + radius * np.array([np.cos(yaw), np.sin(yaw)])
            base = RigidTransform(RotationMatrix.MakeZRotation(yaw + np.pi),
                                  [spot[0], spot[1], table])
            local = [base.InvertAndCompose(X) for X in path]
            try:
                qs = [kinematics.solve(local[0], np.array([0, 0.6, 0, -1.2, 0, 0.8, 0]))]
                for X in local[1:]:
                    qs.append(kinematics.solve(X, qs[-1]))
            except ReachError:
                continue
            if max(np.abs(np.diff(qs, axis=0)).max(axis=1)) >= 0.5:  # a jump between knots
                continue
            clearance = _clearance(kinematics, base, qs, table, distance)
            if clearance.clear():
                return base, qs, clearance
            blocked = clearance
    raise ReachError(f"no place tried ({len(BASE_RADII) * len(BASE_ANGLES)}, "
                     f"{min(BASE_RADII)}-{max(BASE_RADII)} m from the object) lets the arm "
                     "follow the grasp's approach and lift"
                     + (f" clear of the table and the object (closest: {blocked.reason})"
                        if blocked is not None else ""))


def _clearance(kinematics: ArmKinematics, base: RigidTransform, qs: list, table: float,
               distance) -> PathClearance:
    """The clearance of the arm based at ``base`` along the path through the knots ``qs``
    (``kinematics`` is based at the world's origin: its poses are moved to ``base``)."""
    X_WA = base.GetAsMatrix4()
    poses = [{name: X_WA @ X for name, X in kinematics.link_poses(q).items()}
             for q in joint_path(np.asarray(qs))]
    return path_clearance(poses, table=table, distance=distance)


def arm_plan(doc: dict, X_WO: RigidTransform, table: float, *, lift: float,
             distance=None, follow: str = "straight") -> ArmPlan:
    """The timed path: hold at the pre-grasp 1 s, approach 1.5 s, close 1.5 s (a replayed
    simulated path: its own times, the fingers with it, then 0.5 s to squeeze), hold 0.5 s,
    lift 2 s, hold PICK_HOLD (the pick test's 2 s), shake as the pick test does (PICK_SHAKE
    s of its sine: :func:`shake_knots`); clear of the table and the object
    (``distance``, see :func:`place_arm`); ``follow``: FOLLOW_MODES."""
    if (doc.get("hand") or {}).get("id", "bh8_280") != "bh8_280":
        raise ReachError(f"the arm carries the BH8-280; this grasp is for "
                         f"{doc['hand'].get('name', doc['hand']['id'])}: its pick test in the "
                         "hand alone (--pick) applies to it, the arm does not yet")
    replayed = replayed_waypoints(doc, follow)  # refused before any inverse kinematics
    base, qs, clearance = place_arm(doc, X_WO, table, lift=lift, distance=distance,
                                    follow=follow)
    approach, lifted = qs[:-len(LIFTED_SIGNS)], qs[-len(LIFTED_SIGNS):]
    if replayed:  # the simulated path at its own pace, the fingers with it; then the squeeze
        t0 = float(replayed[0]["t"])
        times = [0.0, *(1.0 + float(w["t"]) - t0 for w in replayed)]
        t_arrive = times[-1]
        t_closed = t_arrive + 0.5
    else:
        t_arrive = 1.0 + 1.5
        times = [0.0, 1.0, *np.linspace(1.0, t_arrive, len(approach))[1:]]
        t_closed = t_arrive + 1.5
    t_lift = t_closed + 0.5 + 2.0
    t_shake = t_lift + PICK_HOLD
    shake_times, shake = shake_knots(lifted, PICK_SHAKE)
    t_end = t_shake + float(shake_times[-1])
    times += [t_closed + 0.5, t_lift, t_shake, *(t_shake + shake_times).tolist()]
    arm = np.array([qs[0], *approach, approach[-1], lifted[0], lifted[0], *shake]).T
    pre, held = doc["pre_grasp"]["joints"], doc["grasp"]["joints"]
    closed = {n: held[n] + (SQUEEZE if n.endswith("proximal") else
                            SQUEEZE / 3 if n.endswith("distal") else 0.0)
              for n in HAND_JOINTS + DISTAL_JOINTS}
    start = replayed[0]["joints"] if replayed else pre  # the fingers as the arm sets off
    plan = ArmPlan(base, times, arm, {n: start[n] for n in closed}, closed, t_arrive,
                   t_closed, t_lift, t_end, clearance)
    if replayed:
        plan.finger_times = [*times[:len(approach) + 1], t_closed, t_end]
        plan.finger_knots = ([plan.fingers_open]
                             + [{n: w["joints"][n] for n in closed} for w in replayed]
                             + [closed, closed])
    return plan
