"""Grasps exported for a robot (issue 37): the frames are what they say, and a grasp read back
from grasps.json onto a fresh hand, around the object loaded again from its name, links its
loop as the run's record says and holds the same escape load."""

from __future__ import annotations

import json

import numpy as np
import pytest

from drake_holegrasp.errors import InputFileError


@pytest.fixture(scope="module")
def torus_run(tmp_path_factory):
    from drake_holegrasp.config import override
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1

    out = tmp_path_factory.mktemp("torus")
    src = resolve_input("torus")
    config = override(Procedure1Config(), max_hypotheses=4)
    result = run_procedure1(src.points, src.mesh, out, config=config, workers=1,
                            progress=False, label="torus")
    return out, result


def _hand_curves(X_WS, p, distal):
    from drake_holegrasp.hand.planning import hand_alone

    hand, context = hand_alone()
    hand.set_start(context, X_WS)
    hand.set_positions(context, p, distal)
    return hand.control_curves(context)


def test_a_grasp_read_back_links_and_holds_as_its_record_says(torus_run):
    from drake_holegrasp.evaluation.protocols import ValidationParams
    from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
    from drake_holegrasp.hand.grasp_export import held_state
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.procedure1.export import GRASPS_JSON, GRASPS_YAML, read_grasps
    from drake_holegrasp.topology.linking import gauss_linking

    out, result = torus_run
    again = resolve_input("torus")  # the object loaded again, as a user would
    grasps = read_grasps(out / GRASPS_JSON, again.mesh)
    records = {r.key: r for r in result.simulated}
    assert len(grasps) == len(records) >= 3
    assert read_grasps(out / GRASPS_YAML, again.mesh) == grasps
    loops = result.loop_set.loops
    for g in grasps:
        X, p, distal = held_state(g)
        curves = _hand_curves(X, p, distal)
        linking = [gauss_linking(c, loops[g["loop"]].points, False, True) for c in curves]
        assert np.allclose(linking, records[g["key"]].linking, atol=0.01), g["key"]
    best = grasps[0]
    X, p, distal = held_state(best)
    tester = GraspTester(again.mesh)
    load, _ = tester.escape_load(ValidationParams().escape_load(),
                                 HeldGrasp(X, p, distal, loops[best["loop"]].points))
    full = ValidationParams().escape_max_load
    assert (load >= full) == (records[best["key"]].load_g >= full)
    print(f"best {best['key']}: escape load {load:.2f} g read back, "
          f"{records[best['key']].load_g:.2f} g recorded")


def test_the_exported_frames_are_what_they_say(torus_run):
    from drake_holegrasp.hand.barrett_sdf import PALM_SURFACE_Z
    from drake_holegrasp.hand.grasp_export import pose_from_doc
    from drake_holegrasp.procedure1.export import GRASPS_JSON

    out, _ = torus_run
    doc = json.loads((out / GRASPS_JSON).read_text())
    assert doc["hand"]["base_frame"] == "bh_palm" and np.allclose(doc["X_WO"], np.eye(4))
    for g in doc["grasps"]:
        for block in (g["grasp"], g["pre_grasp"]):
            base, palm = (np.asarray(block[k]["matrix"]) for k in ("base", "palm"))
            # the palm surface's centre sits PALM_SURFACE_Z along the base's z
            assert np.allclose(palm[:3, 3], base[:3, 3] + PALM_SURFACE_Z * base[:3, 2])
            assert np.allclose(pose_from_doc(block["base"]).GetAsMatrix4(), base)
            assert np.allclose(block["joints"]["f1_spread"], block["joints"]["f2_spread"])
        way = g["approach"]["waypoints"]
        assert np.allclose(way[0]["matrix"], g["pre_grasp"]["base"]["matrix"])
        assert np.allclose(way[-1]["matrix"], g["grasp"]["base"]["matrix"])
        travel = (np.asarray(way[-1]["translation"]) - way[0]["translation"])
        assert np.isclose(np.linalg.norm(travel), g["approach"]["distance"])
    assert [g["rank"] for g in doc["grasps"]] == list(range(1, len(doc["grasps"]) + 1))


def test_the_exported_approach_is_the_hands_simulated_path(torus_run):
    """Each waypoint is the hand as the simulation had it at that time (its record's path,
    put on a fresh hand): the base's pose and the joints, in time order from the pre-grasp to
    the grasp (the base's origin where the start frame and the base joints put it)."""
    from drake_holegrasp.diagrams.grasp_run import PATH_SAMPLES
    from drake_holegrasp.procedure1.export import GRASPS_JSON

    out, result = torus_run
    doc = json.loads((out / GRASPS_JSON).read_text())
    records = {r.key: r for r in result.simulated}
    moved = 0
    for g in doc["grasps"]:
        way, path = g["approach"]["waypoints"], records[g["key"]].path
        assert len(way) == len(path["t"]) <= PATH_SAMPLES and len(way) >= 2
        times = [w["t"] for w in way]
        assert times == path["t"] and all(b > a for a, b in zip(times, times[1:]))
        assert times[-1] == pytest.approx(records[g["key"]].sim_time, abs=0.11)
        for name, angle in g["grasp"]["joints"].items():
            assert way[-1]["joints"][name] == pytest.approx(angle, abs=1e-6)
        # the base's origin is the start frame's moved by the base joints (x, y, z first)
        X_WS = np.asarray(records[g["key"]].start_pose)
        for w, p in zip(way, path["p"]):
            np.testing.assert_allclose(w["translation"], X_WS[:3, :3] @ p[:3] + X_WS[:3, 3],
                                       atol=1e-6)
        moved += np.linalg.norm(np.subtract(path["p"][-1][:3], path["p"][0][:3])) > 0.01
    assert moved >= 1  # some hand travelled over 1 cm along its path


def test_a_grasp_file_for_another_object_or_hand_is_refused(torus_run, tmp_path):
    from drake_holegrasp.hand.grasp_export import held_state
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.procedure1.export import GRASPS_JSON, read_grasps

    out, _ = torus_run
    with pytest.raises(InputFileError, match="another object"):
        read_grasps(out / GRASPS_JSON, resolve_input("torus", scale=1.1).mesh)
    doc = json.loads((out / GRASPS_JSON).read_text())
    doc["hand"]["sha256"] = "0" * 64
    other = tmp_path / "other_hand.json"
    other.write_text(json.dumps(doc))
    with pytest.raises(InputFileError, match="another hand"):
        read_grasps(other)
    grasp = read_grasps(out / GRASPS_JSON)[0]
    grasp["grasp"]["base"]["quaternion_wxyz"] = [2.0, 0.0, 0.0, 0.0]
    with pytest.raises(InputFileError, match="length 2"):
        held_state(grasp)
    del grasp["grasp"]["joints"]["f3_distal"]
    grasp["grasp"]["base"]["quaternion_wxyz"] = [1.0, 0.0, 0.0, 0.0]
    with pytest.raises(InputFileError, match="f3_distal"):
        held_state(grasp)


def test_a_table_rejects_exactly_the_start_poses_that_reach_below_it():
    """On the cup resting on a table at its base, the segments whose starting hand reaches
    below the table top are rejected with that reason, the others are planned as without a
    table (the same start poses), and the outline is the hand's: its lowest point is the
    lowest of the plant's collision geometry corners and control points."""
    from drake_holegrasp.config import GraspConfig, table_under
    from drake_holegrasp.grasping.distance import delaunay_surface
    from drake_holegrasp.hand.planning import hand_outline, plan_loop_segments
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.topology import compute_loop_set

    src = resolve_input("cup")
    config = GraspConfig()
    loops = compute_loop_set(src.points, config.loops)
    surface = delaunay_surface(src.points, loops.max_edge)
    table = table_under(src.mesh.vertices)
    free = plan_loop_segments(src.points, loops, 0, surface, approach_search=False)
    tabled = plan_loop_segments(src.points, loops, 0, surface, approach_search=False,
                                table=table)
    outline = hand_outline()
    below = 0
    for a, b in zip(free, tabled):
        X = b.start.matrix()
        lowest = (X[:3, :3] @ outline.T)[2].min() + X[2, 3]
        assert np.allclose(a.start.matrix(), X)
        if lowest < table:
            below += 1
            assert b.obstructed and "below the table" in b.reason
            assert np.isclose(b.below_table, table - lowest)
        else:
            assert b.obstructed == a.obstructed and b.below_table is None
    assert 0 < below < len(tabled), below


def test_the_grasp_simulation_has_the_table_and_a_table_inside_the_object_is_refused():
    from drake_holegrasp.config import GraspConfig, override
    from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
    from drake_holegrasp.errors import SettingError
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.topology import compute_loop_set

    src = resolve_input("cup")
    loops = compute_loop_set(src.points, GraspConfig().loops)
    lowest = float(src.mesh.vertices[:, 2].min())
    diagram = build_grasp_diagram(src.points, src.mesh, loops=loops,
                                  config=override(GraspConfig(), table=lowest - 0.01))
    inspector = diagram.scene.scene_graph.model_inspector()
    names = [inspector.GetName(g) for g in inspector.GetAllGeometryIds()]
    assert any(name.endswith("floor") for name in names), names
    with pytest.raises(SettingError, match="above the object's lowest point"):
        build_grasp_diagram(src.points, src.mesh, loops=loops,
                            config=override(GraspConfig(), table=lowest + 0.01))


def test_a_turned_objects_grasps_are_exported_in_its_files_frame(tmp_path):
    """The torus turned by --object-pose (roll 90, yaw 30 deg): ``X_WO`` is the turn, and a
    grasp's base pose in the object's frame, put round the torus as its file has it, links
    the file's loop as the record (simulated in the world) says; put at ``X_WO`` round the
    turned torus, it is the simulated pose."""
    from pydrake.math import RigidTransform

    from drake_holegrasp.config import override
    from drake_holegrasp.hand.grasp_export import held_state
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1
    from drake_holegrasp.procedure1.export import GRASPS_JSON, read_grasps
    from drake_holegrasp.topology.linking import gauss_linking

    src = resolve_input("torus", pose=(90.0, 0.0, 30.0))
    config = override(Procedure1Config(), max_hypotheses=2, grasp_search=False,
                      force_closure=False)
    result = run_procedure1(src.points, src.mesh, tmp_path, config=config, workers=1,
                            progress=False, label="turned torus", X_WO=src.X_WO)
    doc = json.loads((tmp_path / GRASPS_JSON).read_text())
    np.testing.assert_allclose(doc["X_WO"], src.X_WO, atol=1e-12)
    beside = json.loads((tmp_path / "hypotheses.json").read_text())  # the records' frame too
    np.testing.assert_allclose(beside["X_WO"], src.X_WO, atol=1e-12)
    assert not np.allclose(doc["X_WO"], np.eye(4)) and "--object-pose" in doc["object"]["frame"]
    grasps = read_grasps(tmp_path / GRASPS_JSON, resolve_input("torus", pose="90,0,30").mesh)
    # the torus in its file's frame is the same object: accepted, turned by the file's X_WO
    assert read_grasps(tmp_path / GRASPS_JSON, resolve_input("torus").mesh) == grasps
    with pytest.raises(InputFileError, match="another object"):  # turned otherwise, not
        read_grasps(tmp_path / GRASPS_JSON, resolve_input("torus", pose="0,90,30").mesh)
    records = {r.key: r for r in result.simulated}
    X_OW = np.linalg.inv(src.X_WO)
    assert len(grasps) == len(records) >= 1
    for g in grasps:
        world_loop = result.loop_set.loops[g["loop"]].points
        file_loop = world_loop @ X_OW[:3, :3].T  # the loop in the file's frame
        X_OS, p, distal = held_state(g)  # the object's (file's) frame
        linking = [gauss_linking(c, file_loop, False, True)
                   for c in _hand_curves(X_OS, p, distal)]
        assert np.allclose(linking, records[g["key"]].linking, atol=0.01), g["key"]
        X_WS, _, _ = held_state(g, X_WO=RigidTransform(src.X_WO))
        np.testing.assert_allclose(X_WS.GetAsMatrix4(), src.X_WO @ X_OS.GetAsMatrix4(),
                                   atol=1e-12)
        assert not np.allclose(X_WS.GetAsMatrix4(), X_OS.GetAsMatrix4(), atol=1e-3)


def test_each_exported_grasp_says_how_its_fingers_closed(torus_run, caplog, monkeypatch):
    """Procedure 1's grasps close one by one, the palm still (the paper's auto-grasp); a
    top-down grip on a table closes together with the palm following the tips, and the arm,
    asked to approach it straight, says in a warning that this meets the table."""
    import trimesh

    from drake_holegrasp.config import override, table_under
    from drake_holegrasp.evaluation import arm_pick
    from drake_holegrasp.procedure1 import Procedure1Config
    from drake_holegrasp.procedure1.export import closing_doc
    from drake_holegrasp.procedure1.grip import grip_config

    out, _ = torus_run
    doc = json.loads((out / "grasps.json").read_text())
    assert {json.dumps(g["closing"]) for g in doc["grasps"]} == {
        json.dumps({"fingers": "one by one", "palm_follows_tips": False})}
    washer = trimesh.creation.annulus(r_min=0.025, r_max=0.0385, height=0.015)
    grasp = override(Procedure1Config(), table=table_under(washer.vertices)).grasp
    top_down = closing_doc(grip_config(grasp, 0.0, 1.0, mesh=washer))
    assert top_down == {"fingers": "together", "palm_follows_tips": True}

    class Planned(Exception):
        pass

    def plan(*args, **kwargs):
        raise Planned

    monkeypatch.setattr(arm_pick, "arm_plan", plan)  # the warning comes before any plan
    grip = {**doc["grasps"][0], "key": "FC", "closing": top_down}
    with caplog.at_level("WARNING"), pytest.raises(Planned):
        arm_pick.execute_grasp(grip, washer, table=-0.0075)
    assert "grasp FC: its palm followed its fingertips" in caplog.text
    assert "follow='simulated'" in caplog.text
