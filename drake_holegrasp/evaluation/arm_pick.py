"""An exported grasp executed by an arm (issue 37 item 4): the BH8-280 on the flange of a KUKA LBR
iiwa 14 (:mod:`.arm_model`), the object resting on a table, the arm's plan
(:mod:`.arm_planning`: where it stands, its inverse kinematics along the hand's path, the
fingers' targets) followed by its PD drives with gravity on everything, and the pick test's
verdict on what happens. The exported grasp (:mod:`drake_holegrasp.hand.grasp_export`) gives
the hand base's pose in the object's frame, the joint angles and the approach; after the
approach the fingers close to the grasp's angles and a little past them (the motors keep
pushing, as in the pick test), the arm lifts ``PICK_LIFT`` straight up, holds and shakes the
wrist as the pick test does, and the pick test's rule judges it.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass

import numpy as np
import trimesh
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from ..config import PlantSettings
from ..objects.mass import DEFAULT_DENSITY
from .arm_model import add_arm_and_hand
from .arm_planning import ArmPlan, arm_plan
from .perturbation_run import com_in_hand
from .protocols import PICK_FAIL_DISTANCE, PICK_LIFT, PICK_MAX_LAG, PICK_SETTLE
from .rest import table_size

log = logging.getLogger(__name__)

#: How often the in-hand motion is sampled over the hold and the shake (s).
MOTION_STEP = 0.02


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
    add_floor(plant, table, size=table_size(mesh))
    plant.Finalize()
    return builder, plant, graph, arm, hand, body


@dataclass
class ArmPick:
    """What the arm's execution of a grasp did.

    Attributes:
        picked: the pick test's rule held: the object came up with the hand (its lag behind
            the lift at most ``PICK_MAX_LAG``: a cage lets it sag as it leaves the table)
            and, from ``PICK_SETTLE`` after the lift to the end of the hold and the shake,
            stayed within ``PICK_FAIL_DISTANCE`` of where it was in the hand.
        rise: the object's centre of mass rose this much (m).
        in_hand_motion: its largest motion in the hand's base frame over that part of the
            hold and the shake (m, sampled every MOTION_STEP).
        sag: its motion in the hand from the end of the closing to ``PICK_SETTLE`` after the
            lift (m): how far it settled into the grasp as it left the table.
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
    sag: float = 0.0


def execute_grasp(doc: dict, mesh: trimesh.Trimesh, *, table: float,
                  X_WO: RigidTransform | None = None, lift: float = PICK_LIFT,
                  density: float = DEFAULT_DENSITY, meshcat=None,
                  follow: str = "straight") -> ArmPick:
    """Execute an exported grasp (one entry of a run's ``grasps.json``, or ``grasp --json``'s
    ``export``) with the arm, the object (``mesh``, its frame at ``X_WO``, None: the world's)
    resting on a table at height ``table``; judged by the pick test's rule. ``follow``: the
    straight approach (the default) or the grasp's simulated path replayed ("simulated";
    ``arm_planning.FOLLOW_MODES``); a grasp whose palm followed its fingertips as they closed
    (its ``closing``) is warned of when followed straight.

    Raises:
        ReachError: the arm reaches the grasp's path from none of the places tried (it is
            ``evaluation.arm_model``'s).
        ValueError: "simulated" for a grasp exported without its path.
    """
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    X_WO = RigidTransform() if X_WO is None else X_WO
    if follow == "straight" and (doc.get("closing") or {}).get("palm_follows_tips"):
        log.warning("grasp %s: its palm followed its fingertips down as they closed (a "
                    "top-down grip): a straight approach to its final pose with the fingers "
                    "open meets the table; follow='simulated' replays its closing",
                    doc.get("key", "?"))
    plan = arm_plan(doc, X_WO, table, lift=lift, distance=_object_distance(mesh, X_WO),
                    follow=follow)
    builder, plant, graph, arm, hand, body = new_arm_scene(mesh, plan, table=table,
                                                           X_WO=X_WO, density=density)
    order = [plant.get_joint_actuator(i).name() for i in plant.GetJointActuatorIndices(hand)]
    if plan.finger_knots is not None:
        finger_times = plan.finger_times
        fingers = np.array([[knot[n] for n in order] for knot in plan.finger_knots]).T
    else:
        finger_times = [0.0, plan.t_arrive, plan.t_closed, plan.t_end]
        fingers = np.array([[plan.fingers_open[n] for n in order]] * 2
                           + [[plan.fingers_closed[n] for n in order]] * 2).T
    sources = {arm: PiecewisePolynomial.FirstOrderHold(plan.times, plan.arm),
               hand: PiecewisePolynomial.FirstOrderHold(finger_times, fingers)}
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
    # the pick test's rule: the in-hand motion counts once the object has settled after
    # the lift (a caging grasp lets it sag into the cage as it leaves the table)
    simulator.AdvanceTo(plan.t_lift + PICK_SETTLE)
    settled, motion = in_hand(), 0.0
    for t in np.arange(plan.t_lift + PICK_SETTLE, plan.t_end, MOTION_STEP)[1:].tolist() + [
            plan.t_end]:  # the largest motion over the hold and the shake, as the test's
        simulator.AdvanceTo(t)
        motion = max(motion, float(np.linalg.norm(in_hand() - settled)))
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    picked = lag <= PICK_MAX_LAG and motion < PICK_FAIL_DISTANCE
    return ArmPick(bool(picked), height() - z0, motion, plan.arm_base, plan, plan.t_end,
                   sag=float(np.linalg.norm(settled - held)))
