"""The Barrett hand in Drake: model, kinematics against the BH8-280 facts,
couplers in simulation, control-curve Jacobians, contact, base tracking."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    Capsule,
    ProximityProperties,
)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ContactModel,
    CoulombFriction,
    DiscreteContactApproximation,
)
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_holegrasp.diagrams.scene import drive_hand, make_hand_scene
from drake_holegrasp.hand import HAND_JOINTS, MODEL_PATH, STATE_SIZE, HandState
from drake_holegrasp.hand.barrett_sdf import barrett_sdf_text
from drake_holegrasp.hand.layout import DISTAL_JOINTS
from drake_holegrasp.objects import make_object
from drake_holegrasp.objects.in_plant import add_mesh_object


def _craig(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """One row of a modified (Craig) DH table as a 4 x 4 transform."""
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    return np.array([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d],
                     [st * sa, ct * sa, ca, ca * d], [0, 0, 0, 1]])


# Barrett's DH table for the BH8-280 (the manual; ROS bh280.urdf.xacro): per finger,
# r = -1, 1, 0 and j = 1, 1, -1 for F1, F2, F3.
AW, A1, A2, A3, D3 = 0.025, 0.050, 0.070, 0.050, 0.0095
PHI2, PHI3 = np.deg2rad(2.46), np.deg2rad(42.0)
PROXIMAL_AXIS_HEIGHT = 0.0754  # above the hand's base frame
DH_SIGNS = {"f1": (-1, 1), "f2": (1, 1), "f3": (0, -1)}


def _dh_fk(finger: str, spread: float, proximal: float, distal: float,
           pad: bool = False) -> dict[str, np.ndarray]:
    """Independent forward kinematics from the DH table (hand base frame, metres).

    The tip is the distal link's end on its centre line; ``pad`` adds D3, the offset
    of the fingertip pad towards the grasping side.
    """
    r, j = DH_SIGNS[finger]
    t1 = _craig(r * AW, 0, PROXIMAL_AXIS_HEIGHT, r * spread - j * np.pi / 2)
    t2 = t1 @ _craig(A1, np.pi / 2, 0, proximal + PHI2)
    t3 = t2 @ _craig(A2, 0, 0, distal + PHI3)
    tip = t3 @ _craig(A3, -np.pi / 2, D3 if pad else 0.0, 0)
    return {"proximal": t2[:3, 3], "distal": t3[:3, 3], "tip": tip[:3, 3]}


@pytest.fixture(scope="module")
def scene():
    return make_hand_scene()


def test_model_file_is_generated_from_the_facts():
    assert MODEL_PATH.read_text() == barrett_sdf_text()


def test_model_parses_with_actuators_and_couplers(scene):
    plant, hand = scene.plant, scene.hand
    names = [plant.get_joint_actuator(a).name() for a in plant.GetJointActuatorIndices()]
    hand_acts = [n for n in names if not n.startswith("base_")]
    assert sorted(hand_acts) == sorted(HAND_JOINTS + DISTAL_JOINTS)
    assert len([n for n in names if n.startswith("base_")]) == 6
    assert plant.num_constraints() == 1  # F2 spread follows F1's
    assert len(hand.coupled) == 4  # that constraint + the three nominal distal couplings
    assert plant.get_desired_state_input_port(hand.instance).size() == 2 * 13
    assert not plant.is_gravity_enabled(hand.instance)


@pytest.mark.parametrize("spread,theta", [(0.0, 0.0), (0.0, np.pi / 4), (0.0, np.pi / 2),
                                          (0.0, np.deg2rad(140)), (0.6, 1.1),
                                          (np.pi / 2, 0.4)])
def test_kinematics_match_the_dh_table(scene, spread, theta):
    plant, hand = scene.plant, scene.hand
    ctx = plant.CreateDefaultContext()
    hand.set_positions(ctx, np.r_[np.zeros(6), spread, theta, theta, theta])
    frames = {"proximal": "{}_proximal_link", "distal": "{}_distal_link", "tip": "{}_tip"}
    for finger in ("f1", "f2", "f3"):
        expected = _dh_fk(finger, spread, theta, theta / 3)
        for key, fmt in frames.items():
            x = plant.GetFrameByName(fmt.format(finger), hand.instance).CalcPoseInWorld(ctx)
            np.testing.assert_allclose(x.translation(), expected[key], atol=1e-3)
    palm, normal = hand.palm_centre_and_normal(ctx)
    np.testing.assert_allclose(palm, [0, 0, 0.08], atol=1e-12)
    np.testing.assert_allclose(normal, [0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("degrees,distance_mm", [(0, 312), (45, 171), (90, 25), (140, 78)])
def test_fingertip_distances_of_the_real_hand(scene, degrees, distance_mm):
    # F1-F3 fingertip distance at spread 0, distal = proximal / 3 (from the DH table).
    plant, hand = scene.plant, scene.hand
    ctx = plant.CreateDefaultContext()
    theta = np.deg2rad(degrees)
    hand.set_positions(ctx, np.r_[np.zeros(7), theta, theta, theta])
    tips = [plant.GetFrameByName(f"{f}_tip", hand.instance).CalcPoseInWorld(ctx).translation()
            for f in ("f1", "f3")]
    assert 1000 * np.linalg.norm(tips[0] - tips[1]) == pytest.approx(distance_mm, abs=2)
    dh = [_dh_fk(f, 0.0, theta, theta / 3)["tip"] for f in ("f1", "f3")]
    assert np.linalg.norm(tips[0] - tips[1]) == pytest.approx(np.linalg.norm(dh[0] - dh[1]),
                                                              abs=1e-3)


def test_joint_zero_is_the_flat_open_hand(scene):
    plant, hand = scene.plant, scene.hand
    ctx = plant.CreateDefaultContext()
    hand.set_positions(ctx, np.zeros(STATE_SIZE))
    for f in ("f1", "f2", "f3"):
        X = plant.GetFrameByName(f"{f}_proximal_link", hand.instance).CalcPoseInWorld(ctx)
        link = X.rotation().matrix()[:, 2]  # the link's axis
        outward = np.array([0.0, 1.0 if f == "f3" else -1.0])
        elevation = np.rad2deg(np.arcsin(link[2]))
        assert elevation == pytest.approx(2.46, abs=1e-6)
        np.testing.assert_allclose(link[:2], np.cos(np.deg2rad(2.46)) * outward, atol=1e-6)
        # The pad point (D3 towards the grasp) is 40-44 mm above the palm surface.
        pad = _dh_fk(f, 0.0, 0.0, 0.0, pad=True)["tip"]
        assert 0.040 <= pad[2] - 0.080 <= 0.044


def test_state_round_trip(scene):
    plant, hand = scene.plant, scene.hand
    ctx = plant.CreateDefaultContext()
    p = np.array([0.01, -0.02, 0.03, 0.1, -0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    hand.set_positions(ctx, p)
    np.testing.assert_array_equal(hand.get_state(ctx), p)
    view = HandState(hand.get_state(ctx))
    assert (view.spread, view.f1, view.f3) == (0.4, 0.5, 0.7)
    q = plant.GetPositions(ctx)
    for follower, leader, ratio in hand.coupled:
        assert q[follower] == pytest.approx(ratio * q[leader])
    xd = hand.desired_state(p)
    assert xd.size == 2 * 13
    np.testing.assert_allclose(sorted(xd[:13]), sorted(np.r_[p, p[7:] / 3]))
    xd = hand.desired_state(p, distal=[0.1, 0.2, 0.3])
    np.testing.assert_allclose(sorted(xd[:13]), sorted(np.r_[p, 0.1, 0.2, 0.3]))


def test_control_curve_jacobians_match_finite_differences(scene):
    plant, hand = scene.plant, scene.hand
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(2)
    for _ in range(4):
        p0 = np.r_[rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.5, 0.5, 3),
                   rng.uniform(0.1, 1.4, 4)]
        hand.set_positions(ctx, p0)
        pts, jac = hand.control_curve_jacobians(ctx)
        assert pts.shape == (2, 8, 3) and jac.shape == (2, 8, 3, STATE_SIZE)
        num = np.zeros_like(jac)
        h = 1e-6
        for i in range(STATE_SIZE):
            d = np.zeros(STATE_SIZE)
            d[i] = h
            hand.set_positions(ctx, p0 + d)
            plus = hand.control_curves(ctx)
            hand.set_positions(ctx, p0 - d)
            num[..., i] = (plus - hand.control_curves(ctx)) / (2 * h)
        rel = np.abs(num - jac).max() / np.abs(jac).max()
        assert rel < 1e-6
        # The curves run tip -> ... -> palm -> ... -> F3 tip.
        hand.set_positions(ctx, p0)
        np.testing.assert_allclose(pts[0, 4], hand.palm_centre_and_normal(ctx)[0])
        np.testing.assert_allclose(pts[0, 5:], pts[1, 5:])


def _run(scene_obj, p_desired, duration):
    src = scene_obj.builder.AddSystem(ConstantVectorSource(scene_obj.hand.desired_state(p_desired)))
    scene_obj.builder.Connect(src.get_output_port(),
                              scene_obj.plant.get_desired_state_input_port(scene_obj.hand.instance))
    diagram = scene_obj.builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(duration)
    return diagram, sim.get_context()


def _self_contacts(scene_obj, root) -> int:
    pc = scene_obj.plant.GetMyContextFromRoot(root)
    return scene_obj.plant.get_contact_results_output_port().Eval(pc).num_hydroelastic_contacts()


@pytest.mark.parametrize("spread,close", [(0.5, 0.6), (0.0, np.deg2rad(125))])
def test_closing_freely_keeps_one_third_and_touches_nothing(spread, close):
    # From the flat open hand to 125 deg at spread 0, through the TorqueSwitch as the
    # grasp diagram drives it: the distals follow at 1/3 and no link hits the hand.
    sc = make_hand_scene(RigidTransform([0, 0, 0.3]))
    src = sc.builder.AddSystem(ConstantVectorSource(np.r_[np.zeros(6), spread, [close] * 3]))
    switch = drive_hand(sc, src.get_output_port())
    diagram = sc.builder.Build()
    sim = Simulator(diagram)
    most_contacts = 0
    for t in np.linspace(0.05, 1.5, 30):
        sim.AdvanceTo(t)
        most_contacts = max(most_contacts, _self_contacts(sc, sim.get_context()))
    assert most_contacts == 0
    q = sc.plant.GetPositions(sc.plant.GetMyContextFromRoot(sim.get_context()))
    spread_f2, spread_f1, _ = sc.hand.coupled[0]
    assert q[spread_f2] == pytest.approx(q[spread_f1], abs=1e-3)
    assert q[spread_f1] == pytest.approx(spread, abs=0.01)
    for follower, leader, _ in sc.hand.coupled[1:]:
        assert q[leader] == pytest.approx(close, abs=0.02)
        assert q[follower] / q[leader] == pytest.approx(1 / 3, abs=0.01)
    engaged = switch.GetOutputPort("engaged").Eval(switch.GetMyContextFromRoot(sim.get_context()))
    np.testing.assert_array_equal(engaged, [1, 1, 1])


def test_torque_switch_blocked_proximal_then_the_distal_closes_on():
    # A fixed post in F3's path at the middle of its proximal link: the proximal stops
    # there, the clutch breaks away, and the same motor curls the distal on alone.
    post = trimesh.creation.box(extents=[0.06, 0.02, 0.02])
    sc = make_hand_scene(object_mesh=post, object_pose=RigidTransform([0.0, 0.085, 0.115]))
    src = sc.builder.AddSystem(ConstantVectorSource(np.r_[np.zeros(7), 0.0, 0.0, 2.0]))
    switch = drive_hand(sc, src.get_output_port())
    diagram = sc.builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(2.0)
    pc = sc.plant.GetMyContextFromRoot(sim.get_context())
    q = sc.plant.GetPositions(pc)
    proximal = q[sc.hand.q_index[9]]
    distal = sc.hand.distal_angles(q)[2]
    engaged = switch.GetOutputPort("engaged").Eval(switch.GetMyContextFromRoot(sim.get_context()))
    assert engaged[2] == 0.0 and engaged[0] == 1.0
    assert proximal < 1.0  # stopped by the post, far short of the 2 rad asked for
    # Past 1/3 of its proximal: the distal closed on after the breakaway, to its limit.
    assert distal > proximal / 3 + 0.3
    assert distal == pytest.approx(np.deg2rad(48), abs=0.03)
    assert _self_contacts(sc, sim.get_context()) >= 1  # F3 presses on the post


def test_base_tracks_commanded_pose():
    start = RigidTransform(RollPitchYaw(0.3, -0.2, 0.5), [0.1, 0.2, 0.4])
    sc = make_hand_scene(start)
    p = np.r_[0.05, -0.03, 0.04, np.deg2rad([10, -8, 12]), 0.2, 0.3, 0.3, 0.3]
    _, ctx = _run(sc, p, 1.5)
    pc = sc.plant.GetMyContextFromRoot(ctx)
    palm = sc.plant.GetBodyByName("bh_palm", sc.hand.instance)
    X = sc.plant.EvalBodyPoseInWorld(pc, palm)
    R = (RotationMatrix.MakeZRotation(p[3]) @ RotationMatrix.MakeYRotation(p[4])
         @ RotationMatrix.MakeXRotation(p[5]))
    expected = start @ RigidTransform(R, p[:3])
    assert np.linalg.norm(X.translation() - expected.translation()) < 1e-3
    angle = (X.rotation().inverse() @ expected.rotation()).ToAngleAxis().angle()
    assert np.rad2deg(angle) < 0.5


def _box_sdf(points, half):
    q = np.abs(points) - half
    outside = np.linalg.norm(np.maximum(q, 0), axis=-1)
    inside = np.minimum(np.max(q, axis=-1), 0)
    return outside + inside


def test_closing_on_a_fixed_box_stops_on_contact():
    # A 12 mm plate between the fingers: the open fingertips clear it by 2 mm.
    half = np.array([0.05, 0.006, 0.04])
    centre = np.array([0.0, 0.0, 0.14])
    box = trimesh.creation.box(extents=2 * half)
    sc = make_hand_scene(object_mesh=box, object_pose=RigidTransform(centre))
    _, ctx = _run(sc, np.r_[np.zeros(6), 0.0, 2.0, 2.0, 2.0], 1.0)
    pc = sc.plant.GetMyContextFromRoot(ctx)
    results = sc.plant.get_contact_results_output_port().Eval(pc)
    inspector = sc.scene_graph.model_inspector()
    force_on_box = np.zeros(3)
    touching = set()
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        s = info.contact_surface()
        names = {inspector.GetName(s.id_M()), inspector.GetName(s.id_N())}
        if "object_collision" in " ".join(names):
            touching |= names
            force_on_box += np.abs(info.F_Ac_W().translational())
    assert np.linalg.norm(force_on_box) > 0.1
    assert any("f3_" in n for n in touching) and any("f1_" in n for n in touching)
    # Penetration: capsule axis against the box's signed distance field.
    worst = 0.0
    for finger in ("f1", "f2", "f3"):
        for link, (z0, z1), r in (("proximal", (0.009, 0.061), 0.009),
                                  ("distal", (0.0123, 0.0417), 0.00828)):
            X = sc.plant.GetFrameByName(f"{finger}_{link}_link").CalcPoseInWorld(pc)
            t = np.linspace(z0, z1, 200)
            axis = np.array([X.multiply([0, 0, z]) for z in t]) - centre
            worst = max(worst, r - _box_sdf(axis, half).min())
    assert 0 < worst < 0.002


def _capsule_contacts(position, axis_rotation):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.001)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    plant.set_contact_model(ContactModel.kHydroelastic)
    add_mesh_object(plant, make_object("cup"))
    finger = plant.AddModelInstance("finger")
    inertia = SpatialInertia.SolidCapsuleWithMass(0.1, 0.009, 0.06, [0, 0, 1])
    body = plant.AddRigidBody("finger", finger, inertia)
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(0.009, 5e6, props)
    AddContactMaterial(3.0, None, CoulombFriction(0.6, 0.6), props)
    plant.RegisterCollisionGeometry(body, RigidTransform(), Capsule(0.009, 0.06), "finger", props)
    plant.Finalize()
    plant.SetDefaultFloatingBaseBodyPose(body, RigidTransform(axis_rotation, position))
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(0.001)
    pc = plant.GetMyContextFromRoot(sim.get_context())
    return plant.get_contact_results_output_port().Eval(pc).num_hydroelastic_contacts()


def test_the_cup_handle_hole_stays_a_hole():
    along_y = RotationMatrix.MakeXRotation(np.pi / 2)
    # Through the middle of the handle's hole: no contact (a convex hull would touch).
    assert _capsule_contacts([0.143, 0.0, 0.115], along_y) == 0
    # Across the handle's outer bar: contact.
    assert _capsule_contacts([0.21, 0.0, 0.115], along_y) >= 1
