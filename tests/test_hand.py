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

from drake_holegrasp.hand import HAND_JOINTS, MODEL_PATH, STATE_SIZE
from drake_holegrasp.hand.barrett_sdf import barrett_sdf_text
from drake_holegrasp.objects import make_object
from drake_holegrasp.objects.in_plant import add_mesh_object
from drake_holegrasp.sim.scene import make_hand_scene


def _finger_fk(finger: str, spread: float, theta: float) -> dict[str, np.ndarray]:
    """Independent forward kinematics from the BH8-280 facts (palm frame, metres)."""
    z = np.array([0.0, 0.0, 1.0])
    if finger == "f1":
        knuckle, yaw = np.array([0.025, 0, 0.0415]), -np.pi / 2 + spread
    elif finger == "f2":
        knuckle, yaw = np.array([-0.025, 0, 0.0415]), -np.pi / 2 - spread
    else:
        knuckle, yaw = np.array([0.0, 0, 0.0415]), np.pi / 2
    radial = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    proximal = knuckle + 0.050 * radial + 0.0339 * z
    d1 = np.cos(theta) * z - np.sin(theta) * radial
    distal = proximal + 0.070 * d1
    phi = theta + np.deg2rad(42) + theta / 3
    tip = distal + 0.050 * (np.cos(phi) * z - np.sin(phi) * radial)
    return {"knuckle": knuckle, "proximal": proximal, "distal": distal, "tip": tip}


@pytest.fixture(scope="module")
def scene():
    return make_hand_scene()


def test_model_file_is_generated_from_the_facts():
    assert MODEL_PATH.read_text() == barrett_sdf_text()


def test_model_parses_with_actuators_and_couplers(scene):
    plant, hand = scene.plant, scene.hand
    names = [plant.get_joint_actuator(a).name() for a in plant.GetJointActuatorIndices()]
    hand_acts = [n for n in names if not n.startswith("base_")]
    assert sorted(hand_acts) == sorted(HAND_JOINTS)
    assert len([n for n in names if n.startswith("base_")]) == 6
    assert plant.num_constraints() == 4  # F2 spread + three distals
    assert len(hand.coupled) == 4
    assert plant.get_desired_state_input_port(hand.instance).size() == 2 * STATE_SIZE
    assert not plant.is_gravity_enabled(hand.instance)


@pytest.mark.parametrize("spread,theta", [(0.0, 0.0), (0.6, 1.1), (np.pi / 2, 0.4)])
def test_kinematics_match_bh8_facts(scene, spread, theta):
    plant, hand = scene.plant, scene.hand
    ctx = plant.CreateDefaultContext()
    hand.set_positions(ctx, np.r_[np.zeros(6), spread, theta, theta, theta])
    frames = {"knuckle": "{}_knuckle_link", "proximal": "{}_proximal_link",
              "distal": "{}_distal_link", "tip": "{}_tip"}
    for finger in ("f1", "f2", "f3"):
        expected = _finger_fk(finger, spread, theta)
        for key, fmt in frames.items():
            if finger == "f3" and key == "knuckle":
                continue
            x = plant.GetFrameByName(fmt.format(finger), hand.instance).CalcPoseInWorld(ctx)
            np.testing.assert_allclose(x.translation(), expected[key], atol=1e-3)
    k1 = plant.GetFrameByName("f1_knuckle_link").CalcPoseInWorld(ctx).translation()
    k2 = plant.GetFrameByName("f2_knuckle_link").CalcPoseInWorld(ctx).translation()
    assert np.linalg.norm(k1 - k2) == pytest.approx(0.050, abs=1e-9)
    prox = plant.GetFrameByName("f1_proximal_link").CalcPoseInWorld(ctx).translation()
    dist = plant.GetFrameByName("f1_distal_link").CalcPoseInWorld(ctx).translation()
    assert np.linalg.norm(dist - prox) == pytest.approx(0.070, abs=1e-9)
    palm, normal = hand.palm_centre_and_normal(ctx)
    np.testing.assert_allclose(palm, [0, 0, 0.08], atol=1e-12)
    np.testing.assert_allclose(normal, [0, 0, 1], atol=1e-12)


def test_state_round_trip(scene):
    plant, hand = scene.plant, scene.hand
    ctx = plant.CreateDefaultContext()
    p = np.array([0.01, -0.02, 0.03, 0.1, -0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    hand.set_positions(ctx, p)
    np.testing.assert_array_equal(hand.get_state(ctx), p)
    q = plant.GetPositions(ctx)
    for follower, leader, ratio in hand.coupled:
        assert q[follower] == pytest.approx(ratio * q[leader])
    xd = hand.desired_state(p)
    assert sorted(xd[:STATE_SIZE].tolist()) == sorted(p.tolist())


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


@pytest.mark.parametrize("spread,close", [(0.5, 0.6), (0.0, 2.0)])
def test_couplers_hold_when_closing_freely(spread, close):
    # Closing to 2 rad ends with the distal links on the base housing
    # (self-contact); spread fingers curl towards each other, so with spread
    # they close only part way to move freely.
    sc = make_hand_scene(RigidTransform([0, 0, 0.3]))
    p = np.r_[np.zeros(6), spread, close, close, close]
    _, ctx = _run(sc, p, 1.0)
    q = sc.plant.GetPositions(sc.plant.GetMyContextFromRoot(ctx))
    spread_f2, spread_f1, _ = sc.hand.coupled[0]
    assert q[spread_f2] == pytest.approx(q[spread_f1], abs=1e-3)
    assert q[spread_f1] == pytest.approx(spread, abs=0.01)
    for follower, leader, _ in sc.hand.coupled[1:]:
        assert q[leader] > min(close, 0.8) - 0.01, "fingers should close"
        assert q[follower] / q[leader] == pytest.approx(1 / 3, abs=0.01)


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
