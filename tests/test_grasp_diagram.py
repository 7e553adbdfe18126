"""The assembled grasp diagram: a bar, the cup end to end, and the recording in a browser."""

from __future__ import annotations

import shutil
import subprocess
import textwrap

import numpy as np
import pytest
import trimesh
from conftest import fixture_cloud
from pydrake.systems.analysis import Simulator

from drake_holegrasp.config import override
from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
from drake_holegrasp.diagrams.grasp_run import grasp_object, run_grasp
from drake_holegrasp.grasping.distance import delaunay_surface
from drake_holegrasp.grasping.planning import best_segment
from drake_holegrasp.hand.planning import plan_loop_segments
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.systems import LoopSet
from drake_holegrasp.topology import Loop, LoopSettings, compute_loop_set, gauss_linking


def _bar_setup():
    bar = trimesh.creation.cylinder(radius=0.006, height=0.6, sections=32)
    bar.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    # A rectangle whose first segment is the bar's axis; its centre lies below.
    loop = np.array([[-0.3, 0, 0], [0.3, 0, 0], [0.3, 0, -0.4], [-0.3, 0, -0.4]])
    loops = LoopSet([Loop(np.arange(4), loop, 2.0, 0.0)], [loop], (1, 1, 0))
    return bar, loops


def test_diagram_has_the_named_systems():
    bar, loops = _bar_setup()
    g = build_grasp_diagram(bar.vertices, bar, 0, 0, loops=loops, extract_loops=False)
    names = {s.get_name() for s in g.diagram.GetSystems()}
    assert {"segment_selector", "topology_coordinates", "jt_controller", "auto_grasp",
            "torque_switch", "linking_monitor", "plant", "scene_graph"} <= names
    d = g.diagram
    inputs = {d.get_input_port(i).get_name() for i in range(d.num_input_ports())}
    outputs = {d.get_output_port(i).get_name() for i in range(d.num_output_ports())}
    assert inputs == {"start_pose"}  # the loops are given here, not extracted
    assert {"loops", "segment", "gamma", "linking", "phase", "done",
            "contact_results"} <= outputs
    cloud = build_grasp_diagram(bar.vertices, bar, 0, 0, loops=loops).diagram
    assert {cloud.get_input_port(i).get_name() for i in range(cloud.num_input_ports())} == \
        {"point_cloud", "start_pose"}


def test_hand_systems_update_at_the_plant_step_unless_told():
    from dataclasses import replace

    from drake_holegrasp.config import AutoGraspParams, GraspConfig

    bar, loops = _bar_setup()

    def periods(config):
        g = build_grasp_diagram(bar.vertices, bar, 0, 0, loops=loops, extract_loops=False,
                                config=config)
        return {name: g.diagram.GetSubsystemByName(name)
                .GetUniquePeriodicDiscreteUpdateAttribute().period_sec()
                for name in ("jt_controller", "auto_grasp", "torque_switch")}

    default = GraspConfig()
    assert periods(default) == {"jt_controller": default.simulation.control_period,
                                "auto_grasp": default.plant.time_step,
                                "torque_switch": default.plant.time_step}
    old = override(default, motor_period=0.004,
                   auto_grasp=replace(AutoGraspParams(), period=0.005))
    assert periods(old) == {"jt_controller": default.simulation.control_period,
                            "auto_grasp": 0.005,
                            "torque_switch": 0.004}


def test_wraps_a_straight_bar():
    bar, loops = _bar_setup()
    result = grasp_object(bar.vertices, bar, 0, 0, loops=loops, extract_loops=False, max_time=20)
    assert result.phase == "DONE"
    assert min(result.windings) > 0.5
    # Linking with the bar's (long) axis line.
    line = np.array([[-5.0, 0, 0], [5.0, 0, 0]])
    g = build_grasp_diagram(bar.vertices, bar, 0, 0, loops=loops, extract_loops=False)
    ctx = g.scene.plant.CreateDefaultContext()
    g.scene.hand.set_positions(ctx, np.array(list(result.final_state.values())))
    curves = g.scene.hand.control_curves(ctx)
    assert max(abs(gauss_linking(c, line)) for c in curves) > 0.5


@pytest.fixture(scope="module")
def cup_grasp(tmp_path_factory):
    mesh = make_object("cup")
    pts = sample_surface(mesh, 2100, 0.003, seed=0)
    loops = compute_loop_set(pts)
    plans = plan_loop_segments(pts, loops, 0, delaunay_surface(pts))
    html = tmp_path_factory.mktemp("rec") / "cup.html"
    result = grasp_object(pts, mesh, 0, best_segment(plans).segment, loops=loops,
                       record_html=html)
    return result, html, plans


def test_cup_grasp_cages_the_handle(cup_grasp):
    result, html, plans = cup_grasp
    assert any(p.obstructed for p in plans) and not all(p.obstructed for p in plans)
    assert result.max_linking >= 1.0
    assert result.penetration_estimate_mm < 2.0
    assert sum(result.fingers_in_contact) >= 2


def _meshcat_commands(html) -> bytes:
    """The msgpack commands a StaticHtml file replays (base64 data URLs)."""
    import base64
    import re

    blobs = re.findall(r"base64,([A-Za-z0-9+/=]+)", html.read_text())
    return b"".join(base64.b64decode(b) for b in blobs)


def test_recording_contains_the_animation(cup_grasp):
    _, html, _ = cup_grasp
    data = _meshcat_commands(html)
    assert b"set_animation" in data
    # Control curves drawn per time slice, with keyed visibility.
    assert b"/holegrasp/curves/00010/alpha_1" in data and b"visible" in data
    assert b"/holegrasp/loop" in data


def _chromium():
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def test_recording_renders_in_a_headless_browser(cup_grasp, tmp_path):
    browser = _chromium()
    if browser is None:
        pytest.skip("chromium is not installed (.ci/run installs Debian's chromium); "
                    "the browser check needs it")
    _, html, _ = cup_grasp
    shot = tmp_path / "shot.png"
    # Headless chromium now and then hangs at start-up on this machine (seen once in many
    # runs, while the same file rendered in 14 s right after): one more try, fresh profile.
    for attempt in range(2):
        try:
            proc = subprocess.run(
                [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync",
                 f"--user-data-dir={tmp_path / f'profile{attempt}'}", "--enable-logging=stderr",
                 "--window-size=800,600", "--virtual-time-budget=8000", f"--screenshot={shot}",
                 f"file://{html}"], capture_output=True, text=True, timeout=45)
            break
        except subprocess.TimeoutExpired:
            if attempt:
                raise
    assert shot.exists(), proc.stderr[-2000:]
    assert "Uncaught" not in proc.stderr, proc.stderr[-2000:]
    import matplotlib.image

    img = matplotlib.image.imread(str(shot))[..., :3]
    # Not blank: many pixels differ from the background's median colour.
    background = np.median(img.reshape(-1, 3), axis=0)
    differing = np.abs(img - background).sum(axis=-1) > 0.15
    assert differing.mean() > 0.01


@pytest.mark.slow
def test_cup_every_unobstructed_handle_segment():
    mesh = make_object("cup")
    pts = sample_surface(mesh, 2100, 0.003, seed=0)
    loops = compute_loop_set(pts)
    plans = [p for p in plan_loop_segments(pts, loops, 0, delaunay_surface(pts))
             if not p.obstructed]
    results = [grasp_object(pts, mesh, 0, p.segment, loops=loops) for p in plans]
    best = max(r.max_linking for r in results)
    assert best >= 1.0
    assert all(r.penetration_estimate_mm < 3.0 for r in results)


def test_one_diagram_serves_many_hypotheses_with_the_same_results():
    # Build once, run many: each run resets the context and sets its target and start
    # pose there. The results are those of a diagram built for that hypothesis alone.
    mesh = make_object("cup")
    pts = sample_surface(mesh, 2100, 0.003, seed=0)
    loops = compute_loop_set(pts)
    free = [p.segment for p in plan_loop_segments(pts, loops, 0, delaunay_surface(pts))
            if not p.obstructed][:2]
    g = build_grasp_diagram(pts, mesh, loops=loops)
    reused = [run_grasp(g, 0, s, max_time=6) for s in free]
    for s, r in zip(free, reused):
        fresh = grasp_object(pts, mesh, 0, s, loops=loops, max_time=6)
        assert r.segment == s and r.controller_iterations == fresh.controller_iterations
        np.testing.assert_allclose(r.start_pose, fresh.start_pose, atol=1e-12)
        np.testing.assert_allclose(list(r.final_state.values()),
                                   list(fresh.final_state.values()), atol=1e-6)
        assert r.max_linking == pytest.approx(fresh.max_linking, abs=1e-6)
        # What reuse saves in wall time is measured in benchmarks/grasp.py, not here.
def test_the_diagrams_loop_extractor_finds_the_loops_it_was_given():
    # Loops flow one way: the LoopExtractor inside uses the options the loops were
    # computed with (here the tear filter of a large, sparse cup).
    mesh = make_object("cup", 1.4)
    pts = fixture_cloud("cup_140_1000.npy")
    loops = compute_loop_set(pts, LoopSettings(min_persistence=1.6))
    g = build_grasp_diagram(pts, mesh, 0, 0, loops=loops)
    ctx = g.diagram.CreateDefaultContext()
    g.prepare(ctx, 0, 0)  # fixes the point cloud input, among others
    found = g.diagram.GetOutputPort("loops").Eval(ctx)
    assert len(found.loops) == len(loops.loops) == 1
    assert found.loops[0].length == pytest.approx(loops.loops[0].length, rel=1e-12)


def test_logs_are_opt_in_and_change_nothing():
    # The logs evaluate the task map and the linking integral at each sample: they are
    # off by default, and a logged run ends where an unlogged one does.
    bar, loops = _bar_setup()
    plain = build_grasp_diagram(bar.vertices, bar, 0, 0, loops=loops, extract_loops=False)
    assert plain.logs == {}
    with pytest.raises(ValueError, match="log_period"):
        plain.traces(plain.diagram.CreateDefaultContext())
    logged = build_grasp_diagram(bar.vertices, bar, 0, 0, loops=loops, extract_loops=False,
                                 log_period=0.05)
    runs = [run_grasp(g, 0, 0, max_time=1.0)
            for g in (plain, logged)]
    np.testing.assert_array_equal(list(runs[0].final_state.values()),
                                  list(runs[1].final_state.values()))
    assert runs[0].controller_iterations == runs[1].controller_iterations
    root = logged.diagram.CreateDefaultContext()
    logged.prepare(root, 0, 0)
    Simulator(logged.diagram, root).AdvanceTo(0.5)
    traces = logged.traces(root)
    times, gamma = traces["gamma"]
    np.testing.assert_allclose(times, np.arange(11) * 0.05, atol=1e-9)
    assert gamma.shape == (11, 5) and traces["linking"][1].shape == (11, 2)
    assert traces["phase"][1][0, 0] == 0.0  # tracking at the start


def test_run_grasp_takes_a_built_diagram_and_grasp_object_an_object():
    """The two ways to run a grasp are two functions: a wrong argument says which to use."""
    bar, loops = _bar_setup()
    with pytest.raises(TypeError, match="grasp_object builds one"):
        run_grasp(bar.vertices, 0, 0)
    with pytest.raises(ValueError, match="needs the object's points and its mesh"):
        grasp_object(bar.vertices, None, 0, 0, loops=loops)
    g = build_grasp_diagram(bar.vertices, bar, loops=loops, extract_loops=False)
    with pytest.raises(ValueError, match="without a Meshcat"):
        run_grasp(g, 0, 0, record_html="never.html")


def test_the_documented_ports_are_the_diagrams():
    """GraspDiagram's pydrake_system block names exactly the ports build_grasp_diagram
    exports, in order."""
    import yaml

    from drake_holegrasp.diagrams.grasp_diagram import GraspDiagram

    doc = GraspDiagram.__doc__
    block = doc[doc.index(".. pydrake_system::"):].split("\n\n")[1]
    spec = yaml.safe_load(textwrap.dedent(block))
    bar, loops = _bar_setup()
    d = build_grasp_diagram(bar.vertices, bar, 0, 0, loops=loops).diagram
    assert [d.get_input_port(i).get_name() for i in range(d.num_input_ports())] \
        == spec["input_ports"]
    assert [d.get_output_port(i).get_name() for i in range(d.num_output_ports())] \
        == spec["output_ports"]


@pytest.mark.parametrize("on_table", [True, False])
def test_the_approach_is_a_guarded_move_that_stops_at_the_table(on_table):
    """The open hand straight down beside the cup, over nothing but the table: the approach
    ends where the hand first touches the table, its lowest point at the table top (not
    pushed through it); with no table it runs its whole travel."""
    from pydrake.math import RigidTransform, RotationMatrix

    from drake_holegrasp.config import GraspConfig, straight_finish, table_under
    from drake_holegrasp.grasping.start_pose import StartPose

    cup = make_object("cup")
    table = table_under(cup.vertices)
    config = straight_finish(override(GraspConfig(), table=table if on_table else None))
    points = sample_surface(cup, 800, seed=0)
    g = build_grasp_diagram(points, cup, config=config)
    R = np.diag([1.0, -1.0, -1.0])  # the palm faces down
    palm = np.array([0.3, 0.0, table + 0.2])
    start = StartPose(R, palm + 0.08 * np.array([0.0, 0.0, 1.0]), palm, 1, np.zeros(2))
    result = run_grasp(g, start=start, max_time=4.0)
    travel = result.final_state["z"]  # along the palm normal, in the start frame
    if not on_table:
        assert travel == pytest.approx(config.auto_grasp.max_travel, abs=0.01)
        return
    assert travel < config.auto_grasp.max_travel - 0.02
    context = g.scene.plant.CreateDefaultContext()
    g.scene.hand.set_start(context, RigidTransform(RotationMatrix(R), start.base_position))
    g.scene.hand.set_positions(context, np.array(list(result.final_state.values())))
    kin = g.scene.hand.kinematics(context)
    lowest = float((kin.samples[:, 2] - kin.sample_radius).min()) - table
    print(f"approach {travel * 1000:.0f} mm, lowest point {lowest * 1000:+.1f} mm off the table")
    assert -0.005 < lowest < 0.01  # the samples stand in for the links to a few mm
