"""Procedure 1: end to end on a torus, worker-count independence, resume, reports."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from conftest import assert_plot, assert_recording

from drake_holegrasp.config import GraspConfig, override
from drake_holegrasp.evaluation.ranking import ranked
from drake_holegrasp.evaluation.records import EscapeLoad, HypothesisRecord
from drake_holegrasp.experiments import paper
from drake_holegrasp.grasping.hypotheses import graspable_loops
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1
from drake_holegrasp.runs.executors import ProcessExecutor, SerialExecutor

CONFIG = override(Procedure1Config(), max_hypotheses=3, max_time=15.0)


@pytest.fixture(scope="module")
def torus():
    mesh = make_object("torus")
    return sample_surface(mesh, 1500, 0.002, seed=0), mesh


class CountingExecutor(SerialExecutor):
    """Counts the hypotheses it simulates (the confirmation's cage tests apart)."""

    def __init__(self):
        self.count = 0

    def run(self, fn, tasks, initializer=None, initargs=(), timeout=None):
        for r in super().run(fn, tasks, initializer, initargs, timeout=timeout):
            self.count += fn.__name__ == "run_hypothesis"
            yield r


def _comparable(records):
    keep = ("key", "accepted", "reason", "linking", "windings", "final_state",
            "controller_iterations", "fingers_in_contact")
    return [{k: getattr(r, k) for k in keep} for r in records]


@pytest.fixture(scope="module")
def serial_run(torus, tmp_path_factory):
    pts, mesh = torus
    out = tmp_path_factory.mktemp("serial")
    return run_procedure1(pts, mesh, out, config=CONFIG, workers=1, progress=False), out


def test_procedure1_on_a_torus(serial_run):
    result, out = serial_run
    assert result.betti == (1, 1, 0)
    assert len(result.simulated) == 3
    for r in result.simulated:
        assert r.phase == "DONE" and len(r.linking) == 2
        assert r.start_pose and r.final_state and r.wall_time > 0
    assert max(r.max_linking for r in result.simulated) >= 1.0
    assert result.grip is None  # a linked grasp: no force-closure search
    doc = json.loads((out / "hypotheses.json").read_text())
    assert len(doc["hypotheses"]) == len(result.records)
    # the scale the loops were found at, and what it cannot show, against the finger
    res = doc["resolution"]
    assert res["max_edge"] == pytest.approx(result.loop_set.max_edge)
    assert res["smallest_hole"] == pytest.approx(2 * res["max_edge"] / np.sqrt(3))
    assert res["finger_holes_visible"] == (res["smallest_hole"] <= 0.018)
    assert (res["note"] is None) == res["finger_holes_visible"]
    assert (out / "hypotheses.csv").read_text().count("\n") == len(result.records) + 1


def test_same_results_with_two_workers(torus, serial_run, tmp_path, monkeypatch):
    # An empty mesh cache: both workers write the object's mesh at the same moment.
    monkeypatch.setenv("HOLEGRASP_CACHE", str(tmp_path / "cache"))
    pts, mesh = torus
    parallel = run_procedure1(pts, mesh, tmp_path / "run", config=CONFIG,
                              executor=ProcessExecutor(2), progress=False)
    assert not [r for r in parallel.records if r.failed]
    assert _comparable(parallel.records) == _comparable(serial_run[0].records)


def test_resume_skips_finished_hypotheses(torus, serial_run, tmp_path):
    pts, mesh = torus
    _, out = serial_run
    lines = (out / "hypotheses.jsonl").read_text().splitlines()
    # A run killed after two hypotheses, the third line half written.
    (tmp_path / "hypotheses.jsonl").write_text("\n".join(lines[:2]) + "\n" + lines[2][:40])
    counter = CountingExecutor()
    resumed = run_procedure1(pts, mesh, tmp_path, config=CONFIG, executor=counter, progress=False)
    assert counter.count == 1
    assert _comparable(resumed.records) == _comparable(serial_run[0].records)


def test_hand_size_rule():
    config = GraspConfig()
    planning = config.planning
    v = graspable_loops([0.05, 0.2], planning.min_loop_length,
                        finger_thickness=planning.finger_thickness)
    assert not v[0].accepted and "too short" in v[0].reason and v[1].accepted
    # the BH8-280's fingers are 18 mm thick (its public data): loops under pi x 36 mm go
    assert planning.finger_thickness == pytest.approx(0.018)
    assert planning.min_loop_length == pytest.approx(np.pi * 0.036)


def test_report_numbers_come_from_the_results(tmp_path):
    report = paper.five_objects(tmp_path, workers=1, max_hypotheses=1, recordings=0,
                                objects=("scissors", "cup"))
    text = report.read_text()
    for name in ("scissors", "cup"):
        doc = json.loads((tmp_path / name / "hypotheses.json").read_text())
        segs = [h for h in doc["hypotheses"] if h.get("segment") is not None]
        row = next(line for line in text.splitlines() if line.startswith(f"| {name} |"))
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert int(cells[1]) == len(doc["loops"])
        assert int(cells[2]) == paper.PAPER_FIVE["loops"][name]
        assert int(cells[3]) == len(segs)
        assert int(cells[5]) == sum(not h["accepted"] for h in segs)
        assert int(cells[7]) == 1
    for png in ("gli_by_object.png", "poses_by_object.png"):
        assert_plot(tmp_path / png)
    assert re.search(r"\| scissors \| 2 \| 2 \|", text)


def test_linking_vs_caging_precision_recall():
    gli = np.array([0.2, 0.8, 1.2, 1.5, 0.9, 0.1])
    caged = np.array([False, True, True, False, False, True])
    s = paper.linking_vs_caging(gli, caged)
    # GLI >= 0.75 predicts 4 grasps, 2 caged; 3 caged in all.
    assert s["precision_0.75"] == pytest.approx(2 / 4) and s["recall_0.75"] == pytest.approx(2 / 3)
    assert s["precision_1.0"] == pytest.approx(1 / 2) and s["recall_1.0"] == pytest.approx(1 / 3)


def test_resume_refuses_a_folder_run_with_other_settings(torus, serial_run, tmp_path):

    pts, mesh = torus
    _, out = serial_run
    for name in ("hypotheses.jsonl", "run_setup.json"):
        (tmp_path / name).write_text((out / name).read_text())
    counter = CountingExecutor()
    with pytest.raises(ValueError,
                       match=r"grasp\.plant\.time_step: 0\.01 -> 0\.008.*another --out"):
        run_procedure1(pts, mesh, tmp_path, config=override(CONFIG, time_step=0.008),
                       executor=counter, progress=False)
    with pytest.raises(ValueError, match="object_sha1"):  # another cloud of the same mesh
        run_procedure1(pts + 1e-4, mesh, tmp_path, config=CONFIG, executor=counter, progress=False)
    assert counter.count == 0
    resumed = run_procedure1(pts, mesh, tmp_path, config=CONFIG, executor=counter, progress=False)
    assert counter.count == 0  # the same set-up: everything was there
    assert _comparable(resumed.records) == _comparable(serial_run[0].records)


def test_the_approach_search_grasps_pybullets_thick_torus(tmp_path, caplog):
    # pybullet's torus (a 7.4 cm tube round a 7.7 cm hole): every approach of the paper,
    # from outside in the segment's plane, crosses the tube. A quarter turn about the
    # segment comes along the torus's axis instead, and the fingers go through the hole.

    from drake_holegrasp.grasping.planning import FALLBACK_APPROACHES
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.procedure1 import plan_procedure1

    src = resolve_input("torus_pybullet", 2100, 0.003, 0)
    # at the paper's 4 cm complex, whose loop hugs the tube where every approach crosses it
    paper_plan = plan_procedure1(src.points, override(CONFIG, max_edge=0.04,
                                                      approach_search=False))
    assert paper_plan.tasks == [] and paper_plan.records
    assert all("obstructed" in r.reason for r in paper_plan.records)
    # By default the search turns the approaches of a loop the paper leaves untried, and the
    # loop says so; the per-segment fallback plans the same tasks here.
    config = override(Procedure1Config(), max_hypotheses=1, max_edge=0.04,
                      grasp_search=False, force_closure=False)  # the planned one alone
    searched = plan_procedure1(src.points, override(config, max_hypotheses=None))
    fallback = plan_procedure1(src.points, override(config, max_hypotheses=None,
                                                    approach_fallback=True))
    assert searched.tasks and searched.tasks == fallback.tasks
    assert all(abs(approach) in FALLBACK_APPROACHES for _, _, approach in searched.tasks)
    (note,) = searched.approach_notes.values()
    n = len(paper_plan.records)
    assert note.startswith(f"{n} of {n} paper approaches obstructed: ")
    result = run_procedure1(src.points, src.mesh, tmp_path, config=config, workers=1,
                            progress=False)
    (grasp,) = result.simulated
    assert np.deg2rad(abs(grasp.approach_deg)) == pytest.approx(FALLBACK_APPROACHES[0])
    assert [lp.approach for lp in result.loops if lp.accepted] == [note]
    assert grasp.max_linking >= 0.75 and grasp.phase == "DONE"
    # Its recording replays it from the same turned approach, with a plot over time.
    import logging

    from drake_holegrasp.procedure1 import record_best

    with caplog.at_level(logging.WARNING):
        (html,) = record_best(src.points, src.mesh, result, tmp_path, count=1, config=config)
    assert "does not replay" not in caplog.text
    assert_recording(html)
    assert_plot(html.with_suffix(".png"))


def test_every_simulated_grasp_is_scored_and_best_of_keeps_the_higher_escape_load(serial_run):
    from drake_holegrasp.evaluation.protocols import ESCAPE_LOAD_MAX

    result, _ = serial_run
    for r in result.simulated:
        load = r.load_g
        assert 0.0 < load <= ESCAPE_LOAD_MAX and r.finish in ("controller", "straight")
        if r.alternative is not None:  # the controller's grasp did not hold the full load
            other = r.alternative
            assert {r.finish, other.finish} == {"controller", "straight"}
            assert (load, r.max_linking) >= (other.escape_load.g, other.max_linking)
            assert r.grasp_sim_time == pytest.approx(r.sim_time + other.sim_time)
        else:
            assert r.finish == "controller" and load == ESCAPE_LOAD_MAX
            assert r.grasp_sim_time == r.sim_time


def test_ranking_puts_the_highest_escape_load_first_then_the_highest_gli():
    from drake_holegrasp.evaluation.ranking import hold_rank, ranked
    from drake_holegrasp.evaluation.records import EscapeLoad, HypothesisRecord

    def record(key, gli, load=None):
        return HypothesisRecord(key, 0, 0, True, max_linking=gli,
                                escape_load=None if load is None else EscapeLoad(load))

    records = [record("a", 1.9, 1.0), record("b", 0.4, 4.0), record("c", 1.2, 4.0),
               record("d", 2.0),  # not scored: after every scored one
               record("e", None)]  # not simulated: left out
    assert [r.key for r in ranked(records)] == ["c", "b", "a", "d"]
    assert hold_rank(records[3]) == (-1.0, 2.0)


def test_the_controller_finish_runs_one_grasp_and_best_of_needs_the_score(torus, tmp_path):

    pts, mesh = torus
    config = override(CONFIG, max_hypotheses=1, finish="controller", score=False)
    result = run_procedure1(pts, mesh, tmp_path, config=config, workers=1, progress=False)
    (r,) = result.simulated
    assert r.finish == "controller" and r.escape_load is None and r.alternative is None
    assert "escape_load" not in r.to_json() and "alternative" not in r.to_json()
    with pytest.raises(ValueError, match="score=True"):
        override(CONFIG, score=False)
    with pytest.raises(ValueError, match="best-of, controller"):
        override(CONFIG, finish="squeeze")


def test_the_confirmation_cage_tests_the_top_grasps_by_score_until_one_cages(serial_run):
    from drake_holegrasp.evaluation.ranking import by_score

    result, _ = serial_run
    order = by_score(result.simulated)
    tested = [r for r in order if r.confirmed is not None]
    assert tested == order[:len(tested)] and 1 <= len(tested) <= 3  # a prefix, in order
    assert all(r.confirmed is False for r in tested[:-1])  # it stops at the first cage
    for r in tested:
        assert r.cage is not None and r.confirmed == r.cage.caged_without_friction
        # what it cost: every perturbation of both halves until it ended (0.4 s at most)
        ends = [o.end_time for h in (r.cage.without_friction, r.cage.with_friction)
                for o in h.outcomes]
        assert r.confirmation_cost() == pytest.approx(sum(ends))
        assert 0 < r.confirmation_cost() <= 0.4 * len(ends) + 1e-9
    if tested[-1].confirmed:
        assert ranked(result.simulated)[0] is tested[-1]
    assert len(tested) == 3 or tested[-1].confirmed


def test_a_confirmed_cage_ranks_first_and_a_failed_one_keeps_its_place():
    def rec(key, load, confirmed=None):
        return HypothesisRecord(key, 0, int(key[-1]), True, max_linking=1.0,
                                escape_load=EscapeLoad(load, [], 0.0, 0.0), confirmed=confirmed)

    failed, untested, caged = rec("L00S001", 4.0, False), rec("L00S002", 2.0), \
        rec("L00S003", 1.0, True)
    assert ranked([untested, failed, caged]) == [caged, failed, untested]
