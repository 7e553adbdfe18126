"""Each LeafSystem in isolation: default context, fixed inputs, evaluated outputs."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import torus_points
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.analysis import Simulator

from drake_holegrasp.diagrams.scene import make_hand_scene
from drake_holegrasp.grasping import ControllerParams, jacobian_transpose_step, segment_frame
from drake_holegrasp.grasping.closing import AutoGraspParams
from drake_holegrasp.grasping.task_map import task_map
from drake_holegrasp.hand.layout import STATE_LOWER, STATE_SIZE, STATE_UPPER
from drake_holegrasp.systems import (
    AutoGrasp,
    JacobianTransposeController,
    LinkingMonitor,
    LoopExtractor,
    LoopSet,
    Phase,
    SegmentSelector,
    TopologyCoordinates,
    to_point_cloud,
)
from drake_holegrasp.topology import (
    LoopSettings,
    compute_loop_set,
    compute_loops,
    gauss_linking,
    port_points,
)

LOOP = np.array([[0.0, -0.1, 0.3], [0.0, 0.1, 0.3], [0.0, 0.1, 0.6], [0.0, -0.1, 0.6]])


@pytest.fixture(scope="module")
def scene():
    return make_hand_scene()


def _plant_state(scene, p):
    ctx = scene.plant.CreateDefaultContext()
    scene.hand.set_positions(ctx, p)
    return scene.plant.GetPositionsAndVelocities(ctx), ctx


def test_loop_extractor_filters_non_finite_points():
    pts = torus_points(1500, 0.08, 0.012, seed=1)
    with_inf = np.vstack([pts, np.full((50, 3), np.inf)])
    cloud = to_point_cloud(with_inf)
    system = LoopExtractor(LoopSettings(max_edge=0.03))
    ctx = system.CreateDefaultContext()
    system.get_input_port().FixValue(ctx, AbstractValue.Make(cloud))
    out: LoopSet = system.get_output_port().Eval(ctx)
    assert out.num_points == 1500
    assert out.betti == (1, 1, 0) and len(out.loops) == 1 == len(out.refined)
    ref = compute_loops(port_points(pts), max_edge=0.03)
    assert out.loops[0].length == pytest.approx(ref.loops[0].length)
    assert np.linalg.norm(np.diff(out.refined[0], axis=0), axis=1).max() <= 0.015 + 1e-9


def _loopset(points):
    from drake_holegrasp.topology import Loop

    loop = Loop(np.arange(len(points)), points, 1.0, 0.0)
    return LoopSet([loop], [points], (1, 1, 0))


def test_segment_selector():
    system = SegmentSelector(loop=0, segment=2)
    ctx = system.CreateDefaultContext()
    system.get_input_port().FixValue(ctx, AbstractValue.Make(_loopset(LOOP)))
    frame = system.get_output_port().Eval(ctx)
    expected = segment_frame(LOOP, 2)
    np.testing.assert_allclose(frame.midpoint, expected.midpoint)
    np.testing.assert_allclose(frame.v1, expected.v1)
    assert system.approach(ctx) == 0.0 and frame.approach == 0.0
    system.set_target(ctx, 0, 1, approach=-np.pi / 2)  # a parameter: no new system
    turned = system.get_output_port().Eval(ctx)
    assert system.target(ctx) == (0, 1) and turned.approach == pytest.approx(-np.pi / 2)
    np.testing.assert_allclose(turned.v1, -segment_frame(LOOP, 1).v2, atol=1e-12)
    bad = SegmentSelector(loop=3, segment=0)
    bctx = bad.CreateDefaultContext()
    bad.get_input_port().FixValue(bctx, AbstractValue.Make(_loopset(LOOP)))
    with pytest.raises(IndexError, match="loop 3"):
        bad.get_output_port().Eval(bctx)


def test_topology_coordinates_match_task_map(scene):
    system = TopologyCoordinates(scene.hand, distance=None)
    ctx = system.CreateDefaultContext()
    p = np.r_[0.0, 0.0, 0.1, 0.1, 0.0, 0.0, 0.2, 0.5, 0.5, 0.7]
    x, pctx = _plant_state(scene, p)
    frame = segment_frame(LOOP, 0)
    system.GetInputPort("plant_state").FixValue(ctx, x)
    system.GetInputPort("segment").FixValue(ctx, AbstractValue.Make(frame))
    gamma = system.GetOutputPort("gamma").Eval(ctx)
    jac = system.GetOutputPort("jacobian").Eval(ctx)
    g_ref, j_ref = task_map(frame, scene.hand.kinematics(pctx), None)
    np.testing.assert_allclose(gamma, g_ref)
    np.testing.assert_allclose(jac, j_ref)
    np.testing.assert_allclose(system.GetOutputPort("hand_state").Eval(ctx), p)


def test_controller_one_update_and_convergence(scene):
    params = ControllerParams(window=5, min_increase=0.01, max_iterations=50)
    system = JacobianTransposeController(scene.hand, params=params, period=0.01)
    ctx = system.CreateDefaultContext()
    gamma = np.array([0.1, 0.1, 0.02, 0.0, 0.01])
    jac = np.random.default_rng(0).normal(size=(5, STATE_SIZE))
    system.GetInputPort("gamma").FixValue(ctx, gamma)
    system.GetInputPort("jacobian").FixValue(ctx, AbstractValue.Make(jac))
    system.GetInputPort("hand_state").FixValue(ctx, np.zeros(STATE_SIZE))
    assert system.GetOutputPort("converged").Eval(ctx)[0] == 0.0
    sim = Simulator(system, ctx)
    sim.AdvanceTo(0.005)  # the t = 0 update
    p = system.GetOutputPort("p_command").Eval(ctx)
    expected = np.clip(jacobian_transpose_step(np.zeros(10), gamma, jac, params, lower=STATE_LOWER,
                                               upper=STATE_UPPER), -np.r_[[0.02] * 3, [0.15] * 7],
                       np.r_[[0.02] * 3, [0.15] * 7])
    np.testing.assert_allclose(p, expected)
    assert system.iterations(ctx) == 1
    # Constant gamma: no winding increase -> converged after `window` iterations.
    sim.AdvanceTo(0.1)
    assert system.GetOutputPort("converged").Eval(ctx)[0] == 1.0
    k = system.iterations(ctx)
    sim.AdvanceTo(0.2)
    assert system.iterations(ctx) == k  # frozen once converged


def test_auto_grasp_passes_through_then_approaches(scene):
    system = AutoGrasp(scene.hand, object_geometries=[], period=0.01)
    ctx = system.CreateDefaultContext()
    x, _ = _plant_state(scene, np.zeros(STATE_SIZE))
    p_in = np.arange(10, dtype=float) / 10
    system.GetInputPort("p_command").FixValue(ctx, p_in)
    system.GetInputPort("converged").FixValue(ctx, [0.0])
    system.GetInputPort("plant_state").FixValue(ctx, x)
    system.GetInputPort("contact_results").FixValue(ctx, AbstractValue.Make(ContactResults()))
    system.GetInputPort("motor_position").FixValue(ctx, np.zeros(3))
    np.testing.assert_allclose(system.GetOutputPort("motor_command").Eval(ctx), p_in)
    sim = Simulator(system, ctx)
    sim.AdvanceTo(0.005)
    assert system.GetOutputPort("phase").Eval(ctx)[0] == Phase.TRACKING
    system.GetInputPort("converged").FixValue(ctx, [1.0])
    sim.AdvanceTo(0.015)
    assert system.GetOutputPort("phase").Eval(ctx)[0] == Phase.APPROACH
    # The commanded base moved along the palm normal (start frame z) by one step.
    p_cmd = system.GetOutputPort("motor_command").Eval(ctx)
    assert p_cmd[2] == pytest.approx(system.params.approach_speed * 0.01)
    np.testing.assert_allclose(p_cmd[[0, 1]], 0.0, atol=1e-12)
    # No contact and the travel limit reached -> the fingers close one by one. F1's
    # motor is held (it lags its command): it stalls and F2 closes next.
    params = system.params
    sim.AdvanceTo(0.015 + params.max_travel / params.approach_speed + 0.15)
    assert system.GetOutputPort("phase").Eval(ctx)[0] == Phase.CLOSE_F2
    step = params.close_speed * 0.01
    assert system.GetOutputPort("motor_command").Eval(ctx)[7] == pytest.approx(
        params.stall + step, abs=step + 1e-9)
    # Motors that follow their commands close to the limit, then the grasp is done.
    system.GetInputPort("motor_position").FixValue(ctx, np.full(3, 2.443))
    sim.AdvanceTo(sim.get_context().get_time() + 2 * 2.45 / params.close_speed + 0.1)
    assert system.GetOutputPort("phase").Eval(ctx)[0] == Phase.DONE
    assert system.GetOutputPort("done").Eval(ctx)[0] == 1.0
    np.testing.assert_allclose(system.GetOutputPort("motor_command").Eval(ctx)[8:],
                               np.deg2rad(140))


def test_auto_grasp_closes_together_and_keeps_the_tips_level(scene):
    """close_together: once the approach ends every motor advances in the same update, a
    stalled one stops while the others go on; level_tips: the palm command moves along the
    normal by what closing takes off the hand's reach, checked against an independent
    evaluation of the reach (the collision samples of Hand.kinematics)."""
    from pydrake.math import RigidTransform

    params = AutoGraspParams(max_travel=0.01, close_together=True, level_tips=True)
    system = AutoGrasp(scene.hand, object_geometries=[], period=0.01, params=params)
    ctx = system.CreateDefaultContext()
    curl = np.deg2rad(50.0)
    p0 = np.r_[np.zeros(7), [curl] * 3]
    x, _ = _plant_state(scene, p0)
    system.GetInputPort("p_command").FixValue(ctx, p0)
    system.GetInputPort("converged").FixValue(ctx, [1.0])
    system.GetInputPort("plant_state").FixValue(ctx, x)
    system.GetInputPort("contact_results").FixValue(ctx, AbstractValue.Make(ContactResults()))
    motors = np.full(3, curl)
    system.GetInputPort("motor_position").FixValue(ctx, motors)
    sim = Simulator(system, ctx)
    travel_time = params.max_travel / params.approach_speed
    sim.AdvanceTo(travel_time + 0.025)
    assert system.GetOutputPort("phase").Eval(ctx)[0] == Phase.CLOSE_ALL
    p_cmd = system.GetOutputPort("motor_command").Eval(ctx).copy()
    assert np.ptp(p_cmd[7:]) < 1e-12 and p_cmd[7] > curl  # all three at once

    def reach(angle):  # the hand's farthest collision sample along the palm normal
        hand, c = scene.hand, scene.plant.CreateDefaultContext()
        hand.set_start(c, RigidTransform())
        hand.set_positions(c, np.r_[np.zeros(7), [angle] * 3])
        k = hand.kinematics(c)
        return float((k.samples[:, 2] + k.sample_radius).max())

    closed = p_cmd[7] - curl
    drop = reach(curl) - reach(p_cmd[7])
    travel = p_cmd[2]
    print(f"closed {np.rad2deg(closed):.1f} deg, reach change {drop * 1000:.2f} mm")
    step = params.approach_speed * 0.01
    approached = np.ceil(params.max_travel / step - 1e-9) * step  # the guarded move's travel
    assert abs(drop) > 0.5e-3  # the hand's reach changed while it closed ...
    assert travel - drop == pytest.approx(approached, abs=0.1e-3)  # ... and the palm followed
    # F1 stalls (its motor held back past the stall lag): F2 and F3 go on, and the phase stays.
    system.GetInputPort("motor_position").FixValue(ctx, [p_cmd[7] - 0.31, p_cmd[8], p_cmd[9]])
    sim.AdvanceTo(sim.get_context().get_time() + 0.05)
    later = system.GetOutputPort("motor_command").Eval(ctx)
    assert later[7] == pytest.approx(p_cmd[7]) and later[8] > p_cmd[8] + 0.05
    assert system.GetOutputPort("phase").Eval(ctx)[0] == Phase.CLOSE_ALL
    # Every motor following its command to the limit ends the grasp.
    system.GetInputPort("motor_position").FixValue(ctx, np.full(3, 2.443))
    sim.AdvanceTo(sim.get_context().get_time() + 2.45 / params.close_speed + 0.1)
    assert system.GetOutputPort("phase").Eval(ctx)[0] == Phase.DONE


def test_auto_grasp_refuses_level_tips_without_closing_together(tmp_path):
    from drake_holegrasp.config.files import load_config
    from drake_holegrasp.errors import HolegraspError, SettingError

    with pytest.raises(SettingError, match="close_together"):
        AutoGraspParams(level_tips=True)
    path = tmp_path / "levels.yaml"
    path.write_text("auto_grasp:\n  level_tips: true\n")
    with pytest.raises(HolegraspError, match="close_together"):
        load_config(path)


def test_linking_monitor(scene):
    system = LinkingMonitor(scene.hand)
    ctx = system.CreateDefaultContext()
    p = np.r_[np.zeros(6), 0.0, 1.0, 1.0, 1.0]
    x, pctx = _plant_state(scene, p)
    frame = segment_frame(LOOP, 0)
    system.GetInputPort("plant_state").FixValue(ctx, x)
    system.GetInputPort("segment").FixValue(ctx, AbstractValue.Make(frame))
    out = system.get_output_port().Eval(ctx)
    curves = scene.hand.control_curves(pctx)
    np.testing.assert_allclose(out, [gauss_linking(c, LOOP, False, True) for c in curves])


def test_two_contexts_of_one_system_keep_their_own_hand_pose(scene):
    """The posed plant context lives in each system context (a cache entry), so two contexts
    of one LinkingMonitor, evaluated in turn, each give what a fresh one gives."""
    system = LinkingMonitor(scene.hand)
    frame = AbstractValue.Make(segment_frame(LOOP, 0))
    poses = [np.r_[np.zeros(6), 0.0, 1.0, 1.0, 1.0], np.r_[0.05, 0, 0, 0, 0, 0, 0.5, 0.2, 0.2, 0.2]]
    contexts, expected = [], []
    for p in poses:
        x, pctx = _plant_state(scene, p)
        ctx = system.CreateDefaultContext()
        system.GetInputPort("plant_state").FixValue(ctx, x)
        system.GetInputPort("segment").FixValue(ctx, frame)
        contexts.append(ctx)
        expected.append([gauss_linking(c, LOOP, False, True)
                         for c in scene.hand.control_curves(pctx)])
    assert not np.allclose(expected[0], expected[1])  # the two poses link differently
    for _ in range(2):  # interleaved, twice
        for ctx, want in zip(contexts, expected):
            np.testing.assert_allclose(system.get_output_port().Eval(ctx), want, atol=1e-12)


def test_loop_extractor_uses_loops_a_worker_was_handed(monkeypatch):
    # A worker gets its object's loops from the plan; its diagrams' extractors must give
    # exactly those (the same hypothesis indices) without computing them again.
    import drake_holegrasp.systems.loop_extractor as module

    pts = torus_points(1500, 0.08, 0.012, seed=2)
    loops = compute_loop_set(pts)  # the default named scale, resolved against the cloud
    module.remember_loops(pts, loops)

    def no_recompute(*args, **kwargs):
        raise AssertionError("the loops were computed again")

    monkeypatch.setattr(module, "compute_loop_set", no_recompute)
    system = LoopExtractor(loops.settings)
    ctx = system.CreateDefaultContext()
    system.get_input_port().FixValue(ctx, AbstractValue.Make(to_point_cloud(pts)))
    out = system.get_output_port().Eval(ctx)
    assert [lp.length for lp in out.loops] == [lp.length for lp in loops.loops] != []
