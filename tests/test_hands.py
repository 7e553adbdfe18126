"""The hand interface (hand.spec) and the second hand, the Shadow Dexterous Hand: its model
against the MuJoCo model's kinematics it comes from, its couplings in simulation, its control
curves' Jacobians, the refusals of a hand that cannot be used, and grasps with it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantVectorSource

from drake_holegrasp.cli import main
from drake_holegrasp.config import GraspConfig, with_hand
from drake_holegrasp.diagrams.scene import drive_hand, make_hand_scene
from drake_holegrasp.errors import SettingError
from drake_holegrasp.hand import HANDS, STATE_SIZE, hand_spec
from drake_holegrasp.hand import shadow_sdf as sh
from drake_holegrasp.hand.assembly import add_hand
from drake_holegrasp.hand.layout import ControlCurveSpec
from drake_holegrasp.hand.spec import BARRETT, SHADOW
from drake_holegrasp.hand.transmission import TorqueSwitchParams


def test_an_unknown_hand_lists_the_hands():
    with pytest.raises(SettingError) as err:
        hand_spec("allegro")
    assert "'allegro'" in str(err.value)
    assert all(name in str(err.value) for name in HANDS)


def test_an_unknown_hand_on_the_command_line_exits_2_listing_the_hands(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["grasp", "torus", "--hand", "allegro"])
    assert exit_info.value.code == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert "--hand" in last and "bh8_280" in last and "shadow" in last


def test_a_hand_without_opposable_fingers_is_refused_in_one_line():
    # Both curves end at their own fingertips: no finger opposes the other two.
    own = tuple(ControlCurveSpec(c.name, (*c.points[:-1], (c.points[0][0], (0, 0, 0))))
                for c in SHADOW.control_curves)
    with pytest.raises(SettingError) as err:
        dataclasses.replace(SHADOW, control_curves=own)
    assert "no pair of opposable fingers" in str(err.value) and "\n" not in str(err.value)


def test_a_hand_whose_curves_name_a_missing_frame_is_refused_when_added():
    c = SHADOW.control_curves
    bad = (ControlCurveSpec(c[0].name, (("f1_nail", (0, 0, 0)), *c[0].points[1:])), c[1])
    spec = dataclasses.replace(SHADOW, control_curves=bad)
    with pytest.raises(SettingError, match="f1_nail.*curves cannot be built"):
        add_hand(MultibodyPlant(0.01), hand=spec)


def test_the_barrett_transmission_is_the_one_it_had():
    assert TorqueSwitchParams.for_hand(BARRETT) == dataclasses.replace(
        TorqueSwitchParams(), distal_ratio=BARRETT.distal_ratio)
    assert TorqueSwitchParams().distal_ratio == pytest.approx(1 / 3)


def test_with_hand_follows_the_hand_and_keeps_what_was_set_apart():
    shadow = with_hand(GraspConfig(), "shadow")
    assert shadow.scene.hand == "shadow"
    assert shadow.planning.finger_thickness == SHADOW.finger_thickness == 0.0161
    assert shadow.planning.min_loop_length == pytest.approx(np.pi * 2 * 0.0161)
    assert shadow.planning.standoff == SHADOW.standoff
    assert shadow.controller.preshape_fingers == SHADOW.preshape_fingers
    assert BARRETT.preshape_fingers == GraspConfig().controller.preshape_fingers
    own = dataclasses.replace(GraspConfig().planning, finger_thickness=0.03, clearance=0.002)
    kept = with_hand(dataclasses.replace(GraspConfig(), planning=own), "shadow").planning
    assert kept.finger_thickness == 0.03 and kept.clearance == 0.002
    back = with_hand(shadow, "bh8_280")
    assert back.planning == GraspConfig().planning and back.scene == GraspConfig().scene


def test_shadow_model_file_is_generated_from_the_source_facts():
    assert sh.MODEL_PATH.read_text() == sh.shadow_sdf_text()


@pytest.fixture(scope="module")
def shadow_scene():
    return make_hand_scene(hand="shadow")


def test_shadow_model_parses_with_its_actuators_and_couplers(shadow_scene):
    plant, hand = shadow_scene.plant, shadow_scene.hand
    names = {plant.get_joint_actuator(a).name() for a in plant.GetJointActuatorIndices()}
    assert {n for n in names if not n.startswith("base_")} == {*SHADOW.hand_joints,
                                                               *SHADOW.distal_joints}
    assert plant.num_constraints() == len(SHADOW.followers) == 3  # F2 spread, two J0s
    assert plant.get_desired_state_input_port(hand.instance).size() == 2 * 13


def _index_tip_from_the_mujoco_chain(j2: float, j1: float, j0: float) -> np.ndarray:
    """The index fingertip in our palm frame, from the MuJoCo model's numbers alone: the
    knuckle at (0.033, 0, 0.095) of its palm frame, links 45, 25 and 26 mm along z, every
    flexion about its x; our frame is x = -x_m, y = -z_m, z = -y_m through the palm centre
    (0.011, -0.0111, 0.038)_m, 22.2 mm above our origin."""
    def rot_x(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    R, p = np.eye(3), np.array([0.033, 0.0, 0.095])
    for angle, length in ((j2, 0.045), (j1, 0.025), (j0, 0.026)):
        R = R @ rot_x(angle)
        p = p + R @ [0, 0, length]
    ours = np.array([[-1, 0, 0], [0, 0, -1], [0, -1, 0]])
    return ours @ (p - [0.011, -0.0111, 0.038]) + [0, 0, 0.0222]


@pytest.mark.parametrize("j2,j1", [(0.0, 0.0), (0.5, 0.3), (1.2, 1.0), (1.571, 1.571)])
def test_shadow_index_kinematics_match_the_mujoco_model(shadow_scene, j2, j1):
    plant, hand = shadow_scene.plant, shadow_scene.hand
    ctx = plant.CreateDefaultContext()
    p = np.zeros(STATE_SIZE)
    p[7] = j2
    hand.set_positions(ctx, p, distal=np.array([j1, 0.0, 0.0]))
    tip = hand.frame("f1_tip").CalcPoseInWorld(ctx).translation()
    np.testing.assert_allclose(tip, _index_tip_from_the_mujoco_chain(j2, j1, j1), atol=1e-9)


@pytest.mark.parametrize("name", sorted(HANDS))
def test_control_curve_jacobians_match_finite_differences(name):
    scene = make_hand_scene(hand=name)
    plant, hand = scene.plant, scene.hand
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(3)
    upper = hand.spec.state_upper
    for _ in range(3):
        p0 = np.r_[rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.5, 0.5, 3),
                   rng.uniform(0.1, 0.9, 4) * upper[6:]]
        hand.set_positions(ctx, p0)
        pts, jac = hand.control_curve_jacobians(ctx)
        n = hand.spec.curve_points
        assert pts.shape == (2, n, 3) and jac.shape == (2, n, 3, STATE_SIZE)
        num, h = np.zeros_like(jac), 1e-6
        for i in range(STATE_SIZE):
            d = np.eye(STATE_SIZE)[i] * h
            hand.set_positions(ctx, p0 + d)
            plus = hand.control_curves(ctx)
            hand.set_positions(ctx, p0 - d)
            num[..., i] = (plus - hand.control_curves(ctx)) / (2 * h)
        assert np.abs(num - jac).max() / np.abs(jac).max() < 1e-6
        # tip -> ... -> palm centre -> ... -> the opposing finger's tip, shared by both
        hand.set_positions(ctx, p0)
        palm = hand.palm_centre_and_normal(ctx)[0]
        k = [f for f, _ in hand.spec.control_curves[0].points].index("palm_centre")
        np.testing.assert_allclose(pts[0, k], palm)
        np.testing.assert_allclose(pts[0, k:], pts[1, k:])


def test_shadow_closing_freely_follows_its_couplings():
    sc = make_hand_scene(RigidTransform([0, 0, 0.3]), hand="shadow")
    close = 0.8
    src = sc.builder.AddSystem(ConstantVectorSource(np.r_[np.zeros(6), 0.2, [close] * 3]))
    drive_hand(sc, src.get_output_port())
    diagram = sc.builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(1.5)
    plant = sc.plant
    q = plant.GetPositions(plant.GetMyContextFromRoot(sim.get_context()))

    def angle(name):
        return q[plant.GetJointByName(name, sc.hand.instance).position_start()]

    assert angle("f1_spread") == pytest.approx(0.2, abs=0.01)
    assert angle("f2_spread") == pytest.approx(-angle("f1_spread"), abs=1e-3)
    for k, f in enumerate(("f1", "f2", "f3")):
        assert angle(f"{f}_proximal") == pytest.approx(close, abs=0.02)
        assert angle(f"{f}_distal") == pytest.approx(SHADOW.distal_ratio[k] * close, abs=0.02)
    for f in ("f1", "f2"):
        assert angle(f"{f}_dip") == pytest.approx(angle(f"{f}_distal"), abs=1e-3)


def _real_size_ring():
    """A 56 mm ring of 12 mm tube (a mug handle round a 44 mm hole): too small for the
    BH8-280's wrap, a human hand's size."""
    from drake_holegrasp.objects import sample_surface

    mesh = trimesh.creation.torus(major_radius=0.028, minor_radius=0.006, major_sections=48,
                                  minor_sections=16)
    return mesh, sample_surface(mesh, 3000, noise=0.0005, seed=0)


def test_the_shadow_hand_links_a_real_size_ring():
    from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
    from drake_holegrasp.diagrams.grasp_run import run_grasp
    from drake_holegrasp.topology.loop_set import compute_loop_set

    mesh, points = _real_size_ring()
    loops = compute_loop_set(points)
    g = build_grasp_diagram(points, mesh, loops=loops, config=with_hand(GraspConfig(), "shadow"))
    results = [run_grasp(g, 0, s) for s in (0, 5, 10)]
    gli = [r.max_linking for r in results]
    print("max GLI per segment", np.round(gli, 2))
    assert all(r.hand == "shadow" for r in results)
    assert sum(v >= 0.75 for v in gli) >= 2  # measured 0.79, 0.87, 0.00
    assert all(sum(r.fingers_in_contact) >= 2 for r in results if r.max_linking >= 0.75)


def test_a_shadow_grasp_exports_with_its_hand_and_reads_back():
    from drake_holegrasp.diagrams.grasp_run import grasp_object
    from drake_holegrasp.hand.grasp_export import export_grasp, held_state, joint_names

    mesh, points = _real_size_ring()
    config = with_hand(GraspConfig(), "shadow")
    result = grasp_object(points, mesh, 0, 5, config=config)
    doc = export_grasp(result, p_start=config.controller.initial_state())
    assert doc["hand"]["id"] == "shadow" and doc["hand"]["base_frame"] == "sh_palm"
    assert set(doc["grasp"]["joints"]) == set(joint_names("shadow"))
    assert "f1_dip" in doc["grasp"]["joints"]
    X_WS, p, distal = held_state(doc)
    np.testing.assert_allclose(p[6:], [result.final_state[n] for n in
                                       ("spread", "f1", "f2", "f3")], atol=1e-9)
    np.testing.assert_allclose(distal, result.final_distal, atol=1e-9)


def test_hypotheses_with_the_shadow_hand_name_it_everywhere(tmp_path, capsys):
    import json

    from drake_holegrasp.objects.caging_set import BENCHMARK_DIR, benchmark_object

    mug = BENCHMARK_DIR / benchmark_object("mug_pb").file  # pybullet's mug at its real size
    out = tmp_path / "mug"
    assert main(["hypotheses", str(mug), "--hand", "shadow", "--out", str(out),
                 "--max-hypotheses", "1", "--no-grasp-search", "--no-force-closure",
                 "--workers", "1"]) == 0
    assert "a 0.016 m finger" in capsys.readouterr().out  # the sampling follows the finger
    setup = json.loads((out / "run_setup.json").read_text())
    assert setup["grasp"]["scene"]["hand"] == "shadow"
    assert setup["grasp"]["planning"]["finger_thickness"] == SHADOW.finger_thickness
    grasps = json.loads((out / "grasps.json").read_text())
    assert grasps["hand"]["id"] == "shadow" and grasps["grasps"]
    assert "Hand: Shadow Dexterous Hand" in (out / "index.html").read_text()
