"""The grasp tester's protocols (evaluation.tester): its LeafSystem in isolation, its verdicts
against the full-horizon runs, and the DexGraspBench rule on objects nothing holds."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from pydrake.math import RigidTransform, RotationMatrix

from drake_holegrasp.diagrams.grasp_run import grasp_object
from drake_holegrasp.diagrams.scene import make_hand_scene
from drake_holegrasp.evaluation.protocols import (
    DEXGRASPBENCH_ACCELERATION,
    ESCAPE_LOAD_MAX,
    GRAVITY,
    Fingers,
    Protocol,
    Rule,
    cage_protocol,
    dexgraspbench_protocol,
    escape_load_of,
    escape_load_protocol,
    is_settled,
)
from drake_holegrasp.evaluation.results import Outcome, ProtocolResult
from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp, HoldSource
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.topology import compute_loop_set


@pytest.fixture(scope="module")
def torus_grasp():
    mesh = make_object("torus")
    pts = sample_surface(mesh, 1500, 0.002, seed=0)
    loops = compute_loop_set(pts)
    result = grasp_object(pts, mesh, 0, 0, loops=loops)
    assert result.max_linking >= 1.0
    return result, mesh, loops.loops[0].points


def test_hold_source_outputs_follow_the_context():
    scene = make_hand_scene(object_mesh=make_object("torus"), object_welded=False,
                            object_gravity=False)
    source = HoldSource(scene.hand, scene.object_body, 2.0)
    ctx = source.CreateDefaultContext()
    np.testing.assert_allclose(
        source.GetOutputPort("spatial_forces").Eval(ctx)[0].F_Bq_W.translational(), 0.0)
    pull = dexgraspbench_protocol().perturbations[2]  # pull +y
    p_hold = np.r_[np.zeros(6), 0.3, 1.0, 1.1, 1.2]
    source.set_hold(ctx, pull, p_hold, None)
    force = source.GetOutputPort("spatial_forces").Eval(ctx)[0].F_Bq_W.translational()
    np.testing.assert_allclose(force, [0.0, 2.0 * DEXGRASPBENCH_ACCELERATION, 0.0])
    np.testing.assert_allclose(source.GetOutputPort("desired_state").Eval(ctx),
                               scene.hand.desired_state(p_hold))
    other = source.CreateDefaultContext()
    np.testing.assert_allclose(
        source.GetOutputPort("spatial_forces").Eval(other)[0].F_Bq_W.translational(), 0.0)


def test_dexgraspbench_protocol_is_the_stated_one():
    p = dexgraspbench_protocol()
    assert (p.mu, p.fingers, p.duration, p.rule, p.fail_distance) == (
        0.6, "motors", 2.0, "displacement", 0.10)
    forces = np.array([q.force for q in p.perturbations])
    np.testing.assert_allclose(np.abs(forces).sum(axis=1), 10.0)  # one axis each, 10 m/s^2
    np.testing.assert_allclose(forces.sum(axis=0), 0.0)  # +- each axis
    assert len({tuple(f) for f in forces}) == 6


def test_an_object_no_finger_touches_fails_both_protocols_in_the_time_free_fall_takes():
    # An open hand far from a free box: a 10 m/s^2 pull moves it 10 cm in sqrt(0.02) s.
    box = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    box.apply_translation([0.0, 0.0, 0.6])
    tester = GraspTester(box)
    loop = np.array([[0, 0, 0.6], [0.01, 0, 0.6], [0, 0.01, 0.6]])
    held = HeldGrasp(RigidTransform(), np.zeros(10), None, loop)
    dex = tester.run(dexgraspbench_protocol(), held)
    assert not dex.held and dex.first_failure == "pull +x"
    assert dex.outcomes[0].end_time <= 0.2 and len(dex.skipped) == 5
    cage = tester.run(cage_protocol(0.075), held)
    assert not cage.held and cage.first_failure == "gravity +x"


def test_early_verdicts_match_the_full_horizons_on_a_ring_grasp(torus_grasp):
    result, mesh, loop = torus_grasp
    tester = GraspTester(mesh)
    protocols = (cage_protocol(600 * mesh.volume), dexgraspbench_protocol())
    held = HeldGrasp.of(result, loop)
    fast = tester.run_all(protocols, held)
    full = tester.run_all(protocols, held, early=False, stop_at_failure=False)
    for name in ("cage", "dexgraspbench"):
        assert fast[name].held == full[name].held, name
        assert fast[name].simulated_time <= full[name].simulated_time
    assert fast["cage"].held  # a ring in a closed hand is caged without friction
    for outcome in full["dexgraspbench"].outcomes:
        assert outcome.end_time == pytest.approx(2.0) or not outcome.caged
    # settled outcomes stopped early and were held
    assert all(o.caged for o in fast["dexgraspbench"].outcomes if o.settled)
    doc = fast["dexgraspbench"].to_json()
    assert doc["held"] == fast["dexgraspbench"].held and "outcomes" in doc


def test_dexgraspbench_weighs_every_object_100_g_and_the_cage_keeps_its_density():
    ring = make_object("torus")
    tester = GraspTester(ring, density=600.0)
    dex = tester._setup(dexgraspbench_protocol()).scene.object_body
    cage = tester._setup(cage_protocol(1.0)).scene.object_body
    assert dex.default_mass() == pytest.approx(0.1)
    assert cage.default_mass() == pytest.approx(600.0 * ring.volume)
    np.testing.assert_allclose(dex.default_com(), cage.default_com(), atol=1e-12)


def test_settled_needs_every_sample_below_both_limits():
    assert is_settled([0.001, 0.002, 0.004], [0.01, 0.01, 0.04])
    assert not is_settled([0.001, 0.006, 0.004], [0.01, 0.01, 0.04])
    assert not is_settled([0.001, 0.002, 0.004], [0.01, 0.06, 0.04])
    assert not is_settled([], [])


def test_a_protocol_result_without_outcomes_has_not_held():
    assert not ProtocolResult("cage").held


def test_the_escape_load_ramps_rise_to_the_full_load_along_six_directions():
    p = escape_load_protocol(4.0, 0.4)
    assert (p.mu, p.fingers, p.rule, p.duration) == (0.0, "locked", "cage", 0.4)
    forces = np.array([q.force for q in p.perturbations])
    np.testing.assert_allclose(np.linalg.norm(forces, axis=1), 4.0 * GRAVITY)
    np.testing.assert_allclose(forces.sum(axis=0), 0.0)
    ramp = p.perturbations[0]
    for t, share in ((0.0, 0.0), (0.1, 0.25), (0.4, 1.0), (0.8, 1.0)):
        assert ramp.load_scale(t) == pytest.approx(share)
        np.testing.assert_allclose(ramp.wrench(t, 2.0)[3:], 2.0 * share * np.array(ramp.force))


def test_the_escape_load_is_the_load_at_the_earliest_escape():
    p = escape_load_protocol(4.0, 0.4)
    held = [Outcome(q.name, False, True, None, 0.0, 0.0, 1.0, 0.4) for q in p.perturbations]
    result = ProtocolResult("escape_load", held)
    assert escape_load_of(result, p) == pytest.approx(4.0)
    result.outcomes[2] = Outcome("ramp +y", False, False, 0.2, 0.1, 0.2, 0.1, 0.2)
    result.outcomes[4] = Outcome("ramp +z", False, False, 0.1, 0.1, 0.2, 0.1, 0.1)
    assert escape_load_of(result, p) == pytest.approx(1.0)  # 0.1 s of a 0.4 s ramp to 4 g


def test_a_ring_in_a_closed_hand_holds_the_full_escape_load_and_an_open_hand_none(
        torus_grasp):
    result, mesh, loop = torus_grasp
    tester = GraspTester(mesh)
    protocol = escape_load_protocol()
    X = np.asarray(result.start_pose)
    start = RigidTransform(RotationMatrix(X[:3, :3]), X[:3, 3])
    p_final = np.array(list(result.final_state.values()))
    load, runs = tester.escape_load(protocol, HeldGrasp(start, p_final, result.final_distal,
                                                        loop))
    assert load == pytest.approx(ESCAPE_LOAD_MAX)
    assert len(runs.outcomes) == 6 and all(o.caged for o in runs.outcomes)
    assert runs.simulated_time == pytest.approx(6 * protocol.duration)
    # The same hand opened flat: the ring falls out under the first ramp, and every later
    # direction runs no longer than that escape.
    open_hand = p_final.copy()
    open_hand[7:] = 0.0
    load, runs = tester.escape_load(protocol, HeldGrasp(start, open_hand, None, loop))
    first = runs.outcomes[0].escape_time
    assert first is not None and load < 1.0
    assert all(o.end_time <= first + 1e-9 for o in runs.outcomes[1:])


def test_a_protocol_takes_its_fingers_and_rule_as_enums_and_refuses_a_typo():
    p = cage_protocol(1.0)
    assert p.fingers is Fingers.LOCKED and p.rule is Rule.CAGE
    given = Protocol("mine", 0.3, "motors", (), 1.0, "displacement")
    assert given.fingers is Fingers.MOTORS and given.rule is Rule.DISPLACEMENT
    with pytest.raises(ValueError, match="lockd"):
        Protocol("mine", 0.3, "lockd", (), 1.0, "cage")


def test_a_protocol_result_reads_back_from_its_json():
    result = ProtocolResult("dexgraspbench",
                            [Outcome("pull +x", True, True, None, 0.01, 0.0, None, 2.0, True),
                             Outcome("pull -x", True, False, 0.3, 0.1, 0.0, None, 0.3)],
                            ["pull +y"], 2.3, 0.8)
    doc = result.to_json()
    assert (doc["held"], doc["first_failure"]) == (False, "pull -x")
    assert ProtocolResult.from_json(doc, "dexgraspbench") == result
