"""The pick test (issue 37): its lift in time, the HoldSource's lifted hand in isolation, and
its verdicts on the cup resting on a table: a linked grasp carries the cup up with the hand,
a hand that does not go round the handle leaves it on the table."""

from __future__ import annotations

import numpy as np
import pytest

from drake_holegrasp.evaluation.protocols import (
    PICK_HOLD,
    PICK_LIFT,
    PICK_LIFT_TIME,
    Perturbation,
    Rule,
    pick_protocol,
)


def test_the_lift_rises_smoothly_to_its_height_and_the_shake_waits():
    pick = pick_protocol(0.0).perturbations[0]
    t = np.linspace(0.0, 4.0, 401)
    rise = np.array([pick.lift_height(s) for s in t])
    assert rise[0] == 0.0 and np.isclose(pick.lift_height(PICK_LIFT_TIME), PICK_LIFT)
    assert np.all(np.diff(rise) >= -1e-15) and rise.max() == pytest.approx(PICK_LIFT)
    speed = np.gradient(rise, t)  # starts and ends at rest (a smoothstep): no jerk to the cup
    assert max(abs(speed[0]), abs(speed[t.searchsorted(PICK_LIFT_TIME)])) < 0.05 * speed.max()
    assert all(np.allclose(pick.shake(s), 0.0) for s in t[t < PICK_LIFT_TIME + PICK_HOLD])
    assert np.abs([pick.shake(s) for s in t[t > PICK_LIFT_TIME + PICK_HOLD]]).max() > 0.009
    assert pick.moves_hand and not Perturbation("gravity -z").moves_hand
    assert pick_protocol(0.0).rule == Rule.IN_HAND


def test_hold_source_lifts_the_hand_along_the_worlds_up_in_its_start_frame():
    from pydrake.math import RollPitchYaw

    from drake_holegrasp.diagrams.scene import make_hand_scene
    from drake_holegrasp.evaluation.tester import HoldSource
    from drake_holegrasp.objects import make_object

    scene = make_hand_scene(object_mesh=make_object("torus"), object_welded=False,
                            object_gravity=False)
    source = HoldSource(scene.hand, scene.object_body, 1.0)
    context = source.CreateDefaultContext()
    pick = pick_protocol(0.0).perturbations[0]
    p_hold = np.r_[0.01, -0.02, 0.03, np.zeros(3), 0.3, 1.0, 1.1, 1.2]
    R_WS = RollPitchYaw(0.3, -1.1, 0.7).ToRotationMatrix()
    up = R_WS.inverse() @ np.array([0.0, 0.0, 1.0])
    source.set_hold(context, pick, p_hold, None, up=up)
    for t in (0.0, 0.4, PICK_LIFT_TIME, 2.5):
        context.SetTime(t)
        lifted = p_hold.copy()
        lifted[:3] += pick.lift_height(t) * up
        np.testing.assert_allclose(source.GetOutputPort("desired_state").Eval(context),
                                   scene.hand.desired_state(lifted))
    # expressed in the world, the base's offset at the lift's end is straight up
    np.testing.assert_allclose(R_WS @ (pick.lift_height(PICK_LIFT_TIME) * up),
                               [0.0, 0.0, PICK_LIFT], atol=1e-12)


@pytest.fixture(scope="module")
def cup_on_table():
    from drake_holegrasp.config import GraspConfig, override, table_under
    from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
    from drake_holegrasp.diagrams.grasp_run import run_grasp
    from drake_holegrasp.evaluation.tester import GraspTester, HeldGrasp
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.topology import compute_loop_set

    src = resolve_input("cup", 2100)
    table = table_under(src.mesh.vertices)
    config = override(GraspConfig(), table=table)
    loops = compute_loop_set(src.points, config.loops)
    diagram = build_grasp_diagram(src.points, src.mesh, loops=loops, config=config)
    tester = GraspTester(src.mesh)
    held = {}
    for segment in range(len(loops.loops[0].vertices)):
        grasp = run_grasp(diagram, 0, segment)
        kind = "linked" if grasp.max_linking >= 1.0 else "unlinked"
        held.setdefault(kind, HeldGrasp.of(grasp, loops.loops[0].points))
        if len(held) == 2:
            break
    return tester, table, held


def test_a_linked_grasp_carries_the_cup_up_and_one_round_nothing_leaves_it(cup_on_table):
    tester, table, held = cup_on_table
    assert set(held) == {"linked", "unlinked"}
    protocol = pick_protocol(table)
    picked = tester.run(protocol, held["linked"], early=False)
    setup = next(iter(tester._setups.values()))
    plant, body = setup.scene.plant, setup.scene.object_body
    pc = plant.GetMyContextFromRoot(setup.simulator.get_context())
    rise = plant.EvalBodyPoseInWorld(pc, body).translation()[2]
    print(f"linked: picked {picked.held}, in-hand motion {picked.outcomes[0].displacement:.3f} m,"
          f" the cup {rise:.3f} m up at the end")
    assert picked.held and rise > PICK_LIFT - protocol.max_lag
    left = tester.run(protocol, held["unlinked"], early=False)
    assert not left.held and left.outcomes[0].escape_time < PICK_LIFT_TIME
    pc = plant.GetMyContextFromRoot(setup.simulator.get_context())
    assert plant.EvalBodyPoseInWorld(pc, body).translation()[2] < protocol.max_lag


def test_grasp_on_a_table_says_whether_it_was_picked(tmp_path, capsys):
    import json

    from drake_holegrasp.cli import main

    assert main(["grasp", "cup", "--table", "--json", str(tmp_path / "g.json")]) == 0
    verdict = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("verdict:")]
    assert len(verdict) == 1 and "from the table" in verdict[0]
    doc = json.loads((tmp_path / "g.json").read_text())
    assert doc["pick"]["held"] == ("; picked from" in verdict[0])
    assert doc["config"]["scene"]["table"] == pytest.approx(0.0, abs=1e-9)  # the cup's base


def test_a_batch_with_the_pick_test_reports_what_it_picked(tmp_path):
    import csv

    from drake_holegrasp.cli import main

    out = tmp_path / "out"
    assert main(["batch", "cup", "--table", "--pick", "--max-hypotheses", "2", "--workers", "1",
                 "--no-force-closure", "--no-grasp-search", "--out", str(out)]) == 0
    row = next(csv.DictReader((out / "summary.csv").open()))
    assert row["best_picked"] in ("True", "False") and 0 <= int(row["picked"]) <= 2
    assert "best-ranked picked (picked)" in (out / "report.md").read_text()


def test_on_a_table_the_confirmation_is_the_pick_test_and_a_resumed_run_keeps_it(
        tmp_path, monkeypatch):
    """On a table, the run's confirmation picks its top grasps by score, in order until one
    is picked (each verdict the pick test's own, in ``pick_check``); a picked grasp ranks
    first; a resumed run tests nothing again."""
    from drake_holegrasp.config import override, table_under
    from drake_holegrasp.evaluation.ranking import by_score, ranked
    from drake_holegrasp.objects import make_object
    from drake_holegrasp.objects.sampling import sample_mesh
    from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1, steps

    mesh = make_object("cup")
    points = sample_mesh(mesh, 0.018, points=2100, noise=0.0, seed=0, cap=40_000).points
    config = override(Procedure1Config(), table=table_under(mesh.vertices), max_hypotheses=2,
                      grasp_search=False, force_closure=False, confirm_top=2)
    result = run_procedure1(points, mesh, tmp_path, config=config, workers=1, progress=False)
    order = by_score(result.records)
    tested = [r for r in order if r.confirmed is not None]
    assert tested and tested == order[:len(tested)]  # the top ones, in order
    assert all(r.pick_check is not None and r.confirmed == r.pick_check.held
               and r.cage is None for r in tested)
    assert all(not r.confirmed for r in tested[:-1])  # it stops at the first picked
    if any(r.confirmed for r in tested):
        assert ranked(result.records)[0].key == tested[-1].key
    else:
        assert len(tested) == min(2, len(order))

    def again(record):
        raise AssertionError(f"{record.key} was confirmed again")

    monkeypatch.setattr(steps, "confirm_grasp", again)
    resumed = run_procedure1(points, mesh, tmp_path, config=config, workers=1, progress=False)
    assert [r.confirmed for r in by_score(resumed.records)] == [r.confirmed for r in order]
