"""An exported grasp executed by an arm (issue 37 item 4): the BH8-280 on the flange of a KUKA LBR
iiwa 14, the object resting on a table, Drake's inverse kinematics for the pre-grasp, the
approach, the grasp and the lift, and the pick test's verdict on what happens.

The arm is pybullet's iiwa model (``pybullet_data/kuka_iiwa/model.urdf``, Bullet's example
data, zlib licence), read from the installed package, not copied; its visual meshes are kept
and its collision meshes dropped (a planned execution keeps the arm clear of everything, and
Drake's contact needs no convex hull of pybullet's STL files). Its joints get PD actuators
(SAP's implicit PD, stiff as the real arm's position control), the hand's finger motors the
library's gains, and gravity acts on everything. The exported grasp
(:mod:`drake_holegrasp.hand.grasp_export`) gives the hand base's pose in the object's frame and
the joint angles; the arm goes to a pre-grasp ``PRE_GRASP`` m back along the approach, moves
the base along it to the grasp with the fingers in their pre-shape, closes the fingers to the
grasp's angles and a little past them (the motors keep pushing, as in the pick test), and lifts
``PICK_LIFT`` straight up. The arm's base is placed on the table at the first of a few
candidate places round the object from which every pose of that path has an inverse-kinematics
solution and along which the arm's links keep clear of the table and the object
(:mod:`~drake_holegrasp.evaluation.arm_clearance`).
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import trimesh
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import PdControllerGains
from pydrake.solvers import Solve
from pydrake.systems.framework import DiagramBuilder

from ..config import PlantSettings
from ..errors import HolegraspError
from ..hand.barrett_sdf import MODEL_PATH
from ..hand.grasp_export import pose_from_doc
from ..hand.layout import DISTAL_JOINTS, HAND_JOINTS
from ..hand.transmission import FINGER_GAINS
from ..objects.mass import DEFAULT_DENSITY
from .arm_clearance import ARM_LINKS, PathClearance, joint_path, path_clearance
from .perturbation_run import com_in_hand
from .protocols import PICK_FAIL_DISTANCE, PICK_LIFT, PICK_MAX_LAG, Protocol

#: The iiwa's link 7 to its flange face, where the hand's base (``bh_palm``) mounts (m).
FLANGE = RigidTransform([0.0, 0.0, 0.045])
#: The arm joints' PD gains (N m/rad, N m s/rad) and effort limit (N m).
ARM_GAINS, ARM_EFFORT = (20000.0, 400.0), 300.0
#: The pre-grasp: this far back from the grasp along the exported approach (m).
PRE_GRASP = 0.15
#: The finger motors' push past the grasp's proximal angles (rad): the pick test's.
SQUEEZE = Protocol.squeeze
#: Where the arm's base may stand: this far from the object's origin (m), facing it.
BASE_RADII = (0.95, 0.8, 0.65, 0.5, 1.1)
#: ... at these angles (rad) from the approach's horizontal direction.
BASE_ANGLES = (0.0, 0.5, -0.5, 1.0, -1.0)


class ReachError(HolegraspError):
    """The arm cannot reach a pose of the grasp's path from any place tried."""


def arm_model() -> str:
    """The iiwa's URDF text with its collision elements dropped and its meshes' paths made
    absolute (``file://``).

    Raises:
        HolegraspError: pybullet's data is not installed (it comes with the test extras).
    """
    try:
        import pybullet_data
    except ImportError:
        raise HolegraspError("the arm model is pybullet's KUKA iiwa: install the project's "
                             "locked set (make install) for pybullet_data") from None
    path = Path(pybullet_data.getDataPath()) / "kuka_iiwa" / "model.urdf"
    text = re.sub(r"<collision>.*?</collision>", "", path.read_text(), flags=re.S)
    return text.replace('filename="meshes/', f'filename="file://{path.parent}/meshes/')


def add_arm_and_hand(plant: MultibodyPlant, arm_base: RigidTransform, *,
                     actuated: bool) -> tuple:
    """The iiwa welded at ``arm_base`` with the BH8-280 on its flange, in an unfinalised
    plant; with ``actuated``, PD actuators on the arm's joints and the library's gains on
    the hand's. Returns (arm instance, hand instance, the arm's seven joints)."""
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (arm,) = parser.AddModelsFromString(arm_model(), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("lbr_iiwa_link_0", arm),
                     arm_base)
    (hand,) = parser.AddModels(str(MODEL_PATH))
    plant.WeldFrames(plant.GetFrameByName("lbr_iiwa_link_7", arm),
                     plant.GetFrameByName("bh_palm", hand), FLANGE)
    joints = [plant.GetJointByName(f"lbr_iiwa_joint_{k}", arm) for k in range(1, 8)]
    if actuated:
        for joint in joints:
            actuator = plant.AddJointActuator(f"{joint.name()}_actuator", joint, ARM_EFFORT)
            actuator.set_controller_gains(PdControllerGains(p=ARM_GAINS[0], d=ARM_GAINS[1]))
        for name in HAND_JOINTS + DISTAL_JOINTS:  # by name: no indices before Finalize
            plant.GetJointActuatorByName(name, hand).set_controller_gains(
                PdControllerGains(p=FINGER_GAINS[0], d=FINGER_GAINS[1]))
    return arm, hand, joints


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


def grasp_path(doc: dict, X_WO: RigidTransform, *, lift: float,
               steps: int = 5) -> list[RigidTransform]:
    """The hand base's poses (world): the pre-grasp, ``steps`` along the approach to the
    grasp, then the grasp lifted by ``lift`` (m)."""
    X_WG = X_WO @ pose_from_doc(doc["grasp"]["base"], "the grasp: grasp.base")
    X_WF = X_WO @ pose_from_doc(doc["pre_grasp"]["base"], "the grasp: pre_grasp.base")
    back = X_WF.translation() - X_WG.translation()
    back = back / max(np.linalg.norm(back), 1e-9) * PRE_GRASP
    path = [RigidTransform(X_WG.rotation(), X_WG.translation() + (1 - s) * back)
            for s in np.linspace(0.0, 1.0, steps + 1)]
    return path + [RigidTransform(X_WG.rotation(), X_WG.translation() + [0.0, 0.0, lift])]


def place_arm(doc: dict, X_WO: RigidTransform, table: float, *, lift: float,
              distance=None) -> tuple[RigidTransform, list, PathClearance]:
    """(the arm's base pose, its joint angles for each pose of ``grasp_path``, the path's
    clearance) at the first candidate place on the table, round the object, from which the
    whole path solves and along which the arm's links keep ``ARM_CLEARANCE`` from the table
    and the object (``distance``: its signed distance field in the world; None: the table
    only).

    Raises:
        ReachError: from none of the places tried (the last blocked path's reason with it).
    """
    path = grasp_path(doc, X_WO, lift=lift)
    away = path[0].translation() - path[-2].translation()  # the approach, backwards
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
             distance=None) -> ArmPlan:
    """The timed path: hold at the pre-grasp 1 s, approach 1.5 s, close 1.5 s, hold 0.5 s,
    lift 2 s, hold 1 s; clear of the table and the object (``distance``, see
    :func:`place_arm`)."""
    if (doc.get("hand") or {}).get("id", "bh8_280") != "bh8_280":
        raise ReachError(f"the arm carries the BH8-280; this grasp is for "
                         f"{doc['hand'].get('name', doc['hand']['id'])}: its pick test in the "
                         "hand alone (--pick) applies to it, the arm does not yet")
    base, qs, clearance = place_arm(doc, X_WO, table, lift=lift, distance=distance)
    approach = qs[:-1]
    t_arrive = 1.0 + 1.5
    times = [0.0, 1.0, *np.linspace(1.0, t_arrive, len(approach))[1:]]
    t_closed = t_arrive + 1.5
    t_lift, t_end = t_closed + 0.5 + 2.0, t_closed + 0.5 + 3.0
    times += [t_closed + 0.5, t_lift, t_end]
    arm = np.array([qs[0], *approach, approach[-1], qs[-1], qs[-1]]).T
    pre, held = doc["pre_grasp"]["joints"], doc["grasp"]["joints"]
    closed = {n: held[n] + (SQUEEZE if n.endswith("proximal") else
                            SQUEEZE / 3 if n.endswith("distal") else 0.0)
              for n in HAND_JOINTS + DISTAL_JOINTS}
    return ArmPlan(base, times, arm, {n: pre[n] for n in closed}, closed, t_arrive, t_closed,
                   t_lift, t_end, clearance)


def new_arm_scene(mesh: trimesh.Trimesh, plan: ArmPlan, *, table: float, X_WO: RigidTransform,
                  density: float, time_step: float = 0.004):
    """(builder, plant, scene graph, arm, hand, object body) of the pick: the arm (no
    collision geometry) and hand, the free object on a compliant table."""
    from ..objects.in_plant import add_floor, add_mesh_object

    builder = DiagramBuilder()
    plant, graph = AddMultibodyPlant(MultibodyPlantConfig(
        **asdict(PlantSettings(time_step=time_step))), builder)
    arm, hand, _ = add_arm_and_hand(plant, plan.arm_base, actuated=True)
    body = add_mesh_object(plant, mesh, pose=X_WO, welded=False, density=density)
    add_floor(plant, table, size=0.8)
    plant.Finalize()
    return builder, plant, graph, arm, hand, body


@dataclass
class ArmPick:
    """What the arm's execution of a grasp did.

    Attributes:
        picked: the pick test's rule held: the object came up with the hand (its lag behind
            the lift at most ``PICK_MAX_LAG``) and moved under ``PICK_FAIL_DISTANCE`` in the
            hand from the end of the closing to the end.
        rise: the object's centre of mass rose this much (m).
        in_hand_motion: its motion in the hand's base frame over the lift and hold (m).
        arm_base: X_W of the arm's base (on the table).
        plan: the path executed.
        simulated_time: s.
    """

    picked: bool
    rise: float
    in_hand_motion: float
    arm_base: RigidTransform
    plan: ArmPlan
    simulated_time: float


def execute_grasp(doc: dict, mesh: trimesh.Trimesh, *, table: float,
                  X_WO: RigidTransform | None = None, lift: float = PICK_LIFT,
                  density: float = DEFAULT_DENSITY, meshcat=None) -> ArmPick:
    """Execute an exported grasp (one entry of a run's ``grasps.json``, or ``grasp --json``'s
    ``export``) with the arm, the object (``mesh``, its frame at ``X_WO``, None: the world's)
    resting on a table at height ``table``; judged by the pick test's rule.

    Raises:
        ReachError: the arm reaches the grasp's path from none of the places tried.
    """
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    X_WO = RigidTransform() if X_WO is None else X_WO
    plan = arm_plan(doc, X_WO, table, lift=lift, distance=_object_distance(mesh, X_WO))
    builder, plant, graph, arm, hand, body = new_arm_scene(mesh, plan, table=table,
                                                           X_WO=X_WO, density=density)
    order = [plant.get_joint_actuator(i).name() for i in plant.GetJointActuatorIndices(hand)]
    fingers = np.array([[plan.fingers_open[n] for n in order]] * 2
                       + [[plan.fingers_closed[n] for n in order]] * 2).T
    sources = {arm: PiecewisePolynomial.FirstOrderHold(plan.times, plan.arm),
               hand: PiecewisePolynomial.FirstOrderHold(
                   [0.0, plan.t_arrive, plan.t_closed, plan.t_end], fingers)}
    for instance, trajectory in sources.items():
        source = builder.AddSystem(TrajectorySource(trajectory, output_derivative_order=1))
        builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(instance))
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer

        MeshcatVisualizer.AddToBuilder(builder, graph, meshcat)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    pc = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetPositions(pc, arm, plan.arm[:, 0])
    for name in order:
        plant.GetJointByName(name, hand).set_angle(pc, plan.fingers_open[name])
    return _run_pick(simulator, plant, hand, body, plan, lift, meshcat)


def _object_distance(mesh: trimesh.Trimesh | None, X_WO: RigidTransform):
    """The object's signed distance field where it rests (None without a mesh)."""
    if mesh is None:
        return None
    from ..grasping.distance import object_distance

    return object_distance(mesh.copy().apply_transform(X_WO.GetAsMatrix4()))


def _run_pick(simulator, plant, hand, body, plan: ArmPlan, lift: float, meshcat) -> ArmPick:
    """Simulate the plan and apply the pick test's rule at the lift's end and the hold's."""
    pc = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    com = body.default_com()

    def height() -> float:
        return float(plant.EvalBodyPoseInWorld(pc, body).multiply(com)[2])

    def in_hand() -> np.ndarray:
        return com_in_hand(plant, pc, hand=hand, body=body, com=com)

    if meshcat is not None:
        meshcat.StartRecording()
    simulator.Initialize()
    z0 = height()
    simulator.AdvanceTo(plan.t_closed + 0.5)
    held = in_hand()
    simulator.AdvanceTo(plan.t_lift)
    lag = lift - (height() - z0)
    simulator.AdvanceTo(plan.t_end)
    motion = float(np.linalg.norm(in_hand() - held))
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    picked = lag <= PICK_MAX_LAG and motion < PICK_FAIL_DISTANCE
    return ArmPick(bool(picked), height() - z0, motion, plan.arm_base, plan, plan.t_end)
