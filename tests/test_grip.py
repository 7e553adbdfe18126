"""The force-closure grip (issue 35 item 4): an object the run finds no cage on gets the best
grasp of a GraspIt!-style search, marked ``kind: force-closure``, never counted as a cage."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from drake_holegrasp.config import override
from drake_holegrasp.errors import SettingError
from drake_holegrasp.evaluation.ranking import ranked
from drake_holegrasp.evaluation.records import FORCE_CLOSURE, FORCE_CLOSURE_KEY, HypothesisRecord
from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1
from drake_holegrasp.procedure1.config import SMALLEST_GRIP_BUDGET, GripSettings
from drake_holegrasp.procedure1.grip import (
    PRESHAPE_SPREADS,
    SpreadSearch,
    girth_loops,
    grip_record,
)
from drake_holegrasp.runs.executors import ProcessExecutor

BUDGET = 6.0  # two seconds a pre-shape: one attempt each


@pytest.mark.parametrize("budget", [0.0, -1.0, 1.5, SMALLEST_GRIP_BUDGET - 1e-6])
def test_a_budget_too_small_for_one_grasp_is_refused_with_the_smallest_useful(budget):
    with pytest.raises(SettingError) as info:
        GripSettings(force_closure_budget=budget)
    message = str(info.value)
    assert "\n" not in message and "force_closure_budget" in message
    if budget > 0:
        assert f"at least {SMALLEST_GRIP_BUDGET:g}" in message
    GripSettings(force_closure_budget=SMALLEST_GRIP_BUDGET)  # the smallest is allowed


def test_the_girth_circle_goes_round_the_object_outside_it():
    mesh = trimesh.creation.box((0.06, 0.12, 0.2))
    loops = girth_loops(mesh)
    (loop,) = loops.loops
    centre = mesh.vertices.mean(axis=0)
    radius = np.linalg.norm(loop.points - centre, axis=1)
    assert np.ptp(radius) < 1e-12
    assert radius.min() > 1.9 * np.linalg.norm(mesh.vertices - centre, axis=1).max()
    assert loop.length == pytest.approx(2 * np.pi * radius[0], rel=2e-3)  # 64 chords
    # in the plane of the two longest axes (the box's y and z), so it rings its girth
    normal = np.cross(loop.points[1] - loop.points[0], loop.points[2] - loop.points[0])
    assert abs(normal[0]) == pytest.approx(np.linalg.norm(normal), rel=1e-9)


def _grasp(epsilon: float, contacts: int):
    """A GraspResult-like value with the fields a record takes."""
    from drake_holegrasp.evaluation.records import GRASP_FIELDS

    values = dict.fromkeys(GRASP_FIELDS)
    values.update(loop=0, segment=0, start_pose=np.eye(4).tolist(), windings=[0.1, 0.2],
                  gamma=[0.1, 0.2, 0.0, 0.0], linking=[0.3, 0.4], max_linking=0.4,
                  contact_points=[[0.0, 0.0, 0.0]] * contacts, sim_time=3.0, wall_time=0.5,
                  palm_to_target_m=0.3, approach_deg=0.0, phase="DONE")
    return type("Grasp", (), values)()


def test_the_record_is_the_best_attempt_of_all_pre_shapes_and_names_its_loop():
    parts = [SpreadSearch(s, attempts=2, with_force_closure=k, simulated_time=3.1)
             for k, s in enumerate(PRESHAPE_SPREADS)]
    parts[0].best, parts[0].epsilon = _grasp(0.0, 9), 0.0
    parts[1].best, parts[1].epsilon = _grasp(0.05, 2), 0.05
    parts[1].linking = np.array([[0.1, -0.2], [0.6, -0.9]])
    parts[2].best, parts[2].epsilon = _grasp(0.05, 1), 0.05  # a tie on epsilon: fewer contacts
    record = grip_record(parts, budget=9.0, seed=3)
    assert record.key == FORCE_CLOSURE_KEY and record.kind == FORCE_CLOSURE and record.is_grip
    assert record.grip["spread_deg"] == pytest.approx(45.0) and record.grip["epsilon"] == 0.05
    assert record.grip["attempts"] == 6 and record.grip["with_force_closure"] == 3
    assert record.grip["simulated_time"] == pytest.approx(9.3)
    assert record.loop == 1 and record.linking == [0.6, -0.9] and record.max_linking == 0.9
    assert record.segment is None and record.windings is None and record.gamma is None
    assert record.problems() == []
    again = HypothesisRecord.from_json(json.loads(json.dumps(record.to_json())))
    assert again == record and again.to_json() == record.to_json()
    # on an object with no loop there is nothing to link: the linking is 0
    parts[1].linking = None
    assert grip_record(parts, budget=9.0, seed=3).max_linking == 0.0
    assert grip_record(parts, budget=9.0, seed=3).loop is None


def test_every_attempt_blocked_gives_a_record_that_says_so():
    record = grip_record([SpreadSearch(s, attempts=5, blocked=5) for s in PRESHAPE_SPREADS],
                         budget=9.0, seed=0)
    assert not record.simulated and not record.accepted and record.is_grip
    assert "15 attempt(s)" in record.reason and record.problems() == []


def test_ranking_puts_the_grip_after_a_confirmed_cage_and_before_the_unconfirmed():
    caged = HypothesisRecord("L00S001", 0, 1, True, max_linking=1.1, confirmed=True,
                             escape_load=_load(1.0))
    other = HypothesisRecord("L00S000", 0, 0, True, max_linking=1.3, escape_load=_load(4.0))
    grip = HypothesisRecord(FORCE_CLOSURE_KEY, None, None, True, max_linking=0.9,
                            kind=FORCE_CLOSURE)
    assert ranked([grip, other, caged]) == [caged, grip, other]
    assert ranked([other, grip]) == [grip, other]


def _load(g: float):
    from drake_holegrasp.evaluation.records import EscapeLoad

    return EscapeLoad(g, [], 1.0, 0.1)


@pytest.mark.parametrize("gli, load, confirmed, cage", [
    (1.2, 4.0, True, True),     # linked, full load, caged by the confirmation
    (1.2, 4.0, False, False),   # the full load, but the confirmation did not cage it
    (1.2, 4.0, None, False),    # not among the grasps the confirmation tested
    (0.6, 4.0, True, True),     # the cage test's rule kept it linked: a cage
    (0.6, 4.0, None, False),    # neither linked nor confirmed
])
def test_a_run_gives_the_grip_where_its_own_tests_found_no_cage(gli, load, confirmed, cage):
    from drake_holegrasp.procedure1.steps import found_cage, needs_grip

    record = HypothesisRecord("L00S000", 0, 0, True, max_linking=gli, confirmed=confirmed,
                              escape_load=_load(load))
    config = Procedure1Config()
    assert found_cage([record], config) is cage and needs_grip([record], config) is not cage
    # a run that does not confirm goes on the escape load: the full load is a cage
    unconfirmed = override(config, confirm_top=0)
    assert found_cage([record], unconfirmed) is (gli >= 0.75)  # linked, and the full load
    low = HypothesisRecord("L00S000", 0, 0, True, max_linking=gli, escape_load=_load(1.5))
    assert not found_cage([low], unconfirmed)
    # a run that neither scores nor confirms has only linking to go on
    assert found_cage([low], override(config, confirm_top=0, score=False,
                                      finish="controller")) is (gli >= 0.75)
    assert not needs_grip([], override(config, force_closure=False))


@pytest.fixture(scope="module")
def box():
    """A box: its one loop is a short tear the hand-size rule rejects, so nothing links."""
    mesh = trimesh.creation.box((0.06, 0.12, 0.2))
    return trimesh.sample.sample_surface(mesh, 2000, seed=0)[0], mesh


@pytest.fixture(scope="module")
def box_run(box, tmp_path_factory):
    pts, mesh = box
    out = tmp_path_factory.mktemp("grip")
    config = override(Procedure1Config(), force_closure_budget=BUDGET, validate=True)
    return run_procedure1(pts, mesh, out, config=config, workers=1, progress=False), out, config


def test_an_object_with_no_linked_grasp_gets_a_force_closure_grip(box_run):
    result, out, _ = box_run
    assert not result.simulated and result.why_nothing()
    grip = result.grip
    assert grip.simulated and grip.kind == FORCE_CLOSURE and grip not in result.records
    # each pre-shape spends its share of the budget: at least one attempt each
    assert grip.grip["attempts"] >= len(PRESHAPE_SPREADS)
    assert grip.grip["simulated_time"] >= BUDGET
    assert grip.grip["epsilon"] >= 0 and grip.fingers_in_contact is not None
    # judged by DexGraspBench's protocol only: no cage test, no escape load, no cage count
    assert set(grip.validation) == {"dexgraspbench"} and grip.cage is None
    assert grip.escape_load is None and not grip.held("cage")
    doc = json.loads((out / "hypotheses.json").read_text())
    assert doc["force_closure"]["kind"] == FORCE_CLOSURE
    assert all(h.get("kind") is None for h in doc["hypotheses"])
    exported = json.loads((out / "grasps.json").read_text())["grasps"]
    assert [g["quality"]["kind"] for g in exported] == [FORCE_CLOSURE]
    assert exported[0]["quality"]["epsilon"] == grip.grip["epsilon"]
    assert "caged_without_friction" not in exported[0]["quality"]
    assert (out / "hypotheses.csv").read_text().splitlines()[-1].endswith(FORCE_CLOSURE)


def test_a_resumed_run_reads_the_grip_back_and_two_workers_find_the_same(box, box_run,
                                                                          tmp_path):
    pts, mesh = box
    result, out, config = box_run
    again = run_procedure1(pts, mesh, out, config=config, workers=1, progress=False)
    assert again.grip.to_json() == result.grip.to_json()  # not searched again
    parallel = run_procedure1(pts, mesh, tmp_path / "two", config=config,
                              executor=ProcessExecutor(2), progress=False)
    for name in ("start_pose", "final_state", "max_linking"):
        assert getattr(parallel.grip, name) == getattr(result.grip, name), name
    assert parallel.grip.grip["epsilon"] == result.grip.grip["epsilon"]


def test_no_grip_when_asked_for_none(box, tmp_path):
    pts, mesh = box
    config = override(Procedure1Config(), force_closure=False)
    result = run_procedure1(pts, mesh, tmp_path, config=config, workers=1, progress=False)
    assert result.grip is None
    assert "force_closure" not in json.loads((tmp_path / "hypotheses.json").read_text())


def test_the_grips_recording_replays_its_record(box, box_run, caplog):
    from drake_holegrasp.procedure1 import record_best

    pts, mesh = box
    result, out, config = box_run
    paths = record_best(pts, mesh, result, out, count=1, config=config)
    assert [p.name for p in paths] == [f"best_{FORCE_CLOSURE_KEY}.html"]
    assert paths[0].stat().st_size > 10_000 and paths[0].with_suffix(".png").exists()
    assert "does not replay" not in caplog.text


def test_on_a_table_the_grip_starts_above_it_and_says_so(box, tmp_path):
    from drake_holegrasp.config import table_under

    pts, mesh = box
    table = table_under(mesh.vertices)
    config = override(Procedure1Config(), force_closure_budget=BUDGET, table=table)
    grip = run_procedure1(pts, mesh, tmp_path, config=config, workers=1, progress=False).grip
    assert grip.simulated and grip.grip["table"] == table
    start = np.asarray(grip.start_pose)
    assert start[2, 3] > table  # the hand's base starts above the table top


@pytest.fixture(scope="module")
def flat_ring_on_table():
    """A flat ring lying on its table (a washer a hand-width across) and a grip diagram of
    the top-down pre-shape (curl 0.8 of the deepest reach)."""
    from drake_holegrasp.config import table_under
    from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
    from drake_holegrasp.procedure1.grip import grip_config
    from drake_holegrasp.procedure1.top_down import hand_deepest_reach

    ring = trimesh.creation.annulus(r_min=0.037, r_max=0.066, height=0.029)
    table = table_under(ring.vertices)
    points = trimesh.sample.sample_surface(ring, 2000, seed=0)[0]
    grasp = override(Procedure1Config(), table=table).grasp
    reach = hand_deepest_reach(grasp.scene.hand)
    g = build_grasp_diagram(points, ring, loops=girth_loops(ring),
                            config=grip_config(grasp, 0.0, 0.8 * reach, mesh=ring),
                            extract_loops=False)
    return ring, table, g, reach


def test_the_deepest_reach_is_where_the_fingertips_are_farthest_along_the_palm_normal(
        flat_ring_on_table):
    """At the deepest reach the fingertips are farther out along the palm normal than at any
    other curl (an independent sweep, 1 deg apart), and the BH8-280's is well inside its
    range (the distal's 42 deg offset points the tips down before the proximal is upright)."""
    from pydrake.math import RigidTransform

    *_, g, reach = flat_ring_on_table
    hand, context = g.scene.hand, g.scene.plant.CreateDefaultContext()
    hand.set_start(context, RigidTransform())

    def depth(angle):
        p = np.zeros(10)
        p[7:] = angle
        hand.set_positions(context, p)
        curves = hand.control_curves(context)
        return float(np.mean([curves[0][0][2], curves[1][0][2], curves[0][-1][2]]))

    at = depth(reach)
    others = [depth(a) for a in np.deg2rad(np.arange(0.0, 140.0, 1.0))]
    print(f"deepest reach {np.rad2deg(reach):.1f} deg, tips {at * 1000:.1f} mm along z")
    assert at >= max(others) - 1e-4 and np.deg2rad(40) < reach < np.deg2rad(80)


def test_a_top_down_start_is_over_the_centre_facing_down_and_clear_above_the_top(
        flat_ring_on_table):
    from pydrake.math import RigidTransform, RotationMatrix

    from drake_holegrasp.procedure1.top_down import (
        TOP_DOWN_CLEARANCE,
        TOP_DOWN_JITTER,
        TOP_DOWN_TILT,
        top_down_start,
    )

    ring, table, g, _ = flat_ring_on_table
    scratch = g.scene.plant.CreateDefaultContext()
    p0 = g.config.controller.initial_state()
    top = float(ring.vertices[:, 2].max())
    for seed in range(8):
        start = top_down_start(g, ring, np.random.default_rng(seed), p0=p0, scratch=scratch)
        z = start.rotation[:, 2]
        assert np.arccos(np.clip(-z[2], -1, 1)) <= TOP_DOWN_TILT + 1e-9  # facing down
        assert np.linalg.norm(start.palm_centre[:2]) <= TOP_DOWN_JITTER + 1e-9
        g.scene.hand.set_start(scratch, RigidTransform(RotationMatrix(start.rotation),
                                                       start.base_position))
        g.scene.hand.set_positions(scratch, p0)
        kin = g.scene.hand.kinematics(scratch)
        lowest = float((kin.samples[:, 2] - kin.sample_radius).min())
        assert lowest == pytest.approx(top + TOP_DOWN_CLEARANCE, abs=1e-6)
        assert lowest > table


def test_on_a_table_the_search_also_goes_top_down_and_a_replay_keeps_its_curl(box, tmp_path):
    from drake_holegrasp.config import table_under
    from drake_holegrasp.procedure1.finishes import record_config
    from drake_holegrasp.procedure1.top_down import TOP_DOWN_CURLS

    pts, mesh = box
    config = override(Procedure1Config(), force_closure_budget=BUDGET,
                      table=table_under(mesh.vertices))
    grip = run_procedure1(pts, mesh, tmp_path, config=config, workers=1, progress=False).grip
    assert grip.grip["top_down_attempts"] >= len(TOP_DOWN_CURLS)  # one part per curl
    assert grip.grip["attempts"] >= len(PRESHAPE_SPREADS) + len(TOP_DOWN_CURLS)
    curl = np.deg2rad(grip.grip.get("curl_deg", 0.0))
    assert record_config(grip, config.grasp).controller.preshape_fingers == pytest.approx(curl)


def test_top_down_attempts_close_round_a_flat_ring_and_lift_it(flat_ring_on_table):
    """The washer lying flat: top-down attempts (curl 0.8 of the deepest reach) close round
    its rim in force closure, and the best lifts it off the table (the pick test)."""
    from drake_holegrasp.evaluation.protocols import pick_protocol
    from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
    from drake_holegrasp.grasping.grasp_quality import object_centre_and_radius
    from drake_holegrasp.procedure1.grip import attempt_grasp

    ring, table, g, _ = flat_ring_on_table
    scratch = g.scene.plant.CreateDefaultContext()
    frame = object_centre_and_radius(ring)
    tries = [attempt_grasp(g, ring, np.random.default_rng([0, 0, k, 100]), scratch,
                           object_frame=frame, top_down=True) for k in range(8)]
    epsilons = [eps for _, eps in tries]
    print("epsilons", np.round(epsilons, 3))
    assert sum(e > 0 for e in epsilons) >= 2  # of 8
    best, _ = max(tries, key=lambda t: t[1])
    tester = GraspTester(ring, density=600.0)
    assert tester.run(pick_protocol(table), HeldGrasp.of(best, np.zeros((0, 3)))).held


def test_a_thin_washer_is_pinched_from_the_table_only_with_the_tips_kept_level():
    """A washer 15 mm high and 77 mm across (the benchmark's button ring's size) lying flat:
    the BH8-280's closing lifts the fingertips past its deepest reach, so closed one by one
    from a contact (the paper's auto-grasp) the top-down attempts push it away or ride over
    it; closed together with the tips kept level over the table, they pinch it in force
    closure and the best lifts it (the pick test). Counted over 6 seeded attempts each."""
    from drake_holegrasp.config import table_under
    from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
    from drake_holegrasp.evaluation.protocols import pick_protocol
    from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
    from drake_holegrasp.grasping.grasp_quality import object_centre_and_radius
    from drake_holegrasp.procedure1.grip import attempt_grasp, grip_config
    from drake_holegrasp.procedure1.top_down import hand_deepest_reach

    washer = trimesh.creation.annulus(r_min=0.025, r_max=0.0385, height=0.015)
    table = table_under(washer.vertices)
    points = trimesh.sample.sample_surface(washer, 2000, seed=0)[0]
    grasp = override(Procedure1Config(), table=table).grasp
    reach = hand_deepest_reach(grasp.scene.hand)
    frame = object_centre_and_radius(washer)
    found = {}
    for name, mesh in (("one by one", None), ("level", washer)):
        config = grip_config(grasp, 0.0, reach, mesh=mesh)
        assert config.auto_grasp.level_tips == (mesh is not None)
        g = build_grasp_diagram(points, washer, loops=girth_loops(washer), config=config,
                                extract_loops=False)
        scratch = g.scene.plant.CreateDefaultContext()
        found[name] = [attempt_grasp(g, washer, np.random.default_rng([0, 0, k, 102]), scratch,
                                     object_frame=frame, top_down=True) for k in range(6)]
    counts = {k: sum(eps > 0 for _, eps in v) for k, v in found.items()}
    print("attempts in force closure", counts)
    assert counts["level"] >= 2 and counts["level"] > counts["one by one"]
    best, _ = max(found["level"], key=lambda t: t[1])
    tester = GraspTester(washer, density=600.0)
    assert tester.run(pick_protocol(table), HeldGrasp.of(best, np.zeros((0, 3)))).held


def test_a_ring_wider_than_the_open_hand_is_pinched_across_its_band():
    """A burner-rim-sized ring (270 mm across, a band 25 mm wide and 17 mm high, the
    benchmark's burner rim's) does not fit between the open
    fingertips: the top-down starts are over its band, the fingers closing across it (the
    closing axis within 10 deg of the radial direction at the palm), and closed there with
    the tips level they hold it in force closure and lift it (the pick test)."""
    from drake_holegrasp.config import table_under
    from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
    from drake_holegrasp.evaluation.protocols import pick_protocol
    from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
    from drake_holegrasp.grasping.grasp_quality import object_centre_and_radius
    from drake_holegrasp.procedure1.grip import attempt_grasp, grip_config
    from drake_holegrasp.procedure1.top_down import (
        footprint_width,
        hand_aperture,
        hand_deepest_reach,
        top_down_start,
    )

    rim = trimesh.creation.annulus(r_min=0.110, r_max=0.135, height=0.017)
    table = table_under(rim.vertices)
    points = trimesh.sample.sample_surface(rim, 2000, seed=0)[0]
    grasp = override(Procedure1Config(), table=table).grasp
    g = build_grasp_diagram(points, rim, loops=girth_loops(rim), extract_loops=False,
                            config=grip_config(grasp, 0.0, hand_deepest_reach(
                                grasp.scene.hand), mesh=rim))
    scratch = g.scene.plant.CreateDefaultContext()
    p0 = g.config.controller.initial_state()
    gap, axis = hand_aperture(g.scene.hand, scratch, p0)
    assert footprint_width(rim) == pytest.approx(0.27, abs=3e-3) and gap < 0.26  # a polygon
    for seed in range(8):
        start = top_down_start(g, rim, np.random.default_rng(seed), p0=p0, scratch=scratch)
        r = np.linalg.norm(start.palm_centre[:2])
        closing = start.rotation @ axis
        radial = np.r_[start.palm_centre[:2] / r, 0.0]
        assert 0.110 - 1e-3 <= r <= 0.135 + 1e-3  # over the band
        assert abs(closing @ radial) >= np.cos(np.deg2rad(10.0))
    frame = object_centre_and_radius(rim)
    tries = [attempt_grasp(g, rim, np.random.default_rng([0, 0, k, 102]), scratch,
                           object_frame=frame, top_down=True) for k in range(6)]
    epsilons = [eps for _, eps in tries]
    print("epsilons", np.round(epsilons, 3))
    assert sum(e > 0 for e in epsilons) >= 2
    best, _ = max(tries, key=lambda t: t[1])
    tester = GraspTester(rim, density=600.0)
    assert tester.run(pick_protocol(table), HeldGrasp.of(best, np.zeros((0, 3)))).held


def test_a_band_point_on_a_wide_thinly_sampled_top_has_a_direction():
    """On a top far wider than the hand (a 1.4 x 0.8 m slab, as the benchmark's table top),
    the few samples within 3 cm of a point still give a horizontal unit direction (it is
    taken from the nearest samples instead), never NaN (a NaN pose once failed a search)."""
    from drake_holegrasp.procedure1.top_down import band_point

    slab = trimesh.creation.box(extents=(1.4, 0.8, 0.05))
    for seed in range(20):
        point, across = band_point(slab, np.random.default_rng(seed))
        assert np.all(np.isfinite(across)) and abs(across[2]) < 1e-12
        assert np.linalg.norm(across) == pytest.approx(1.0)
        assert point[2] == pytest.approx(0.025)


def test_an_attempt_whose_simulation_fails_spoils_only_itself(monkeypatch, caplog):
    """A grip attempt whose simulation raises is counted (``failed``), said in a warning, and
    the part goes on with its next attempts until it stops as a blocked one would."""
    from drake_holegrasp.procedure1 import worker as W
    from drake_holegrasp.procedure1.grip import MAX_BLOCKED

    calls = []

    def attempt(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise RuntimeError("SceneGraph encountered a non-finite value\nmore")
        return None, 0.0

    class Diagram:
        class config:
            class controller:
                preshape_fingers = 0.0

    monkeypatch.setattr(W, "attempt_grasp", attempt)
    monkeypatch.setattr(W, "_grip_diagram", lambda *a: (Diagram, None))
    monkeypatch.setitem(W._WORKER, "config", Procedure1Config())
    monkeypatch.setitem(W._WORKER, "mesh", trimesh.creation.box())
    monkeypatch.setitem(W._WORKER, "loops", girth_loops(trimesh.creation.box()))
    with caplog.at_level("WARNING"):
        part = W.search_grip((0, 5.0, 0))
    assert part.failed == 1 and part.attempts == MAX_BLOCKED and part.best is None
    assert "grip attempt 1 (pre-shape 0) failed: SceneGraph encountered" in caplog.text
