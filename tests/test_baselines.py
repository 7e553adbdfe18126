"""The baselines: sampled power-grasp start poses, and the three-method experiment read
back from its result files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from drake_holegrasp.experiments.ablation import read_ablation
from drake_holegrasp.experiments.baselines import (
    baselines_experiment,
    baselines_table,
    cage_margin,
    method_configs,
    read_baselines,
    spent_simulated_time,
)
from drake_holegrasp.experiments.methods import METHODS, PROCEDURE_METHODS
from drake_holegrasp.grasping.sampled_grasps import sampled_direction, sampled_start_pose
from drake_holegrasp.grasping.task_map import CONTROLLERS
from drake_holegrasp.runs.store import read_records


def test_sampled_start_pose_faces_its_target_from_outside():
    target, outward = np.array([0.1, 0.2, 0.3]), np.array([0.0, 0.0, 1.0])
    for seed in range(20):
        pose = sampled_start_pose(target, outward, 0.08, 0.5, rng=np.random.default_rng(seed))
        R = pose.rotation
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        to_target = target - pose.palm_centre
        assert np.linalg.norm(to_target) == pytest.approx(0.5)
        np.testing.assert_allclose(R[:, 2], to_target / 0.5, atol=1e-12)  # palm faces it
        assert (pose.palm_centre - target) @ outward > 0  # from outside the surface
        np.testing.assert_allclose(pose.base_position, pose.palm_centre - 0.08 * R[:, 2])
    a = sampled_direction(outward, np.random.default_rng(3))
    b = sampled_direction(outward, np.random.default_rng(3))
    np.testing.assert_array_equal(a, b)


def test_the_methods_differ_in_their_finish_and_start_only():
    configs = method_configs(4, False)
    assert list(configs) == list(PROCEDURE_METHODS)
    assert configs["ours"].finish == "best-of" and configs["ours"].test.score
    assert configs["topological"].finish == "controller"
    assert configs["paper"].grasp.controller == CONTROLLERS["paper"]
    direct = configs["approach-and-close"]
    assert direct.finish == "controller"
    straight = direct.grasp
    assert straight.controller.max_iterations == 0 and straight.controller.preshape_fingers == 0
    assert straight.auto_grasp.max_travel > straight.planning.standoff
    assert configs["sampled-power"].grasp.planning.start_mode == "sampled"
    assert all(c.test.score for c in configs.values())  # every method ranked the same way


def test_an_unknown_method_is_refused_with_the_list(tmp_path):
    with pytest.raises(ValueError, match="unknown method.*squeeze.*the methods are ours"):
        baselines_experiment(tmp_path, objects=("torus",), methods=("ours", "squeeze"))


def test_small_baselines_run_reads_its_results(tmp_path):
    methods = ("ours", "approach-and-close", "sampled-power", "graspit")
    report = baselines_experiment(tmp_path, objects=("torus",), max_hypotheses=1, cage=False,
                                  workers=1, methods=methods)
    table = json.loads((tmp_path / "baselines.json").read_text())
    assert table.pop("provenance")["versions"]["drake"]
    assert table == json.loads(json.dumps(read_baselines(tmp_path, ("torus",), methods)))
    assert table["ours"]["torus"]["share_075"] == read_ablation(
        tmp_path, ["ours"], ("torus",))["ours"]["torus"]["share_075"]
    sims = {m: [h for h in read_records(tmp_path / m / "torus" / "hypotheses.json")
                if h.simulated] for m in methods[:3]}
    assert all(len(s) == 1 for s in sims.values())
    assert sims["approach-and-close"][0].controller_iterations == 0
    # The paper's start pose for ours and approach-and-close; a sampled one for the third.
    assert sims["ours"][0].start_pose == sims["approach-and-close"][0].start_pose
    assert sims["sampled-power"][0].start_pose != sims["ours"][0].start_pose
    # GraspIt!-style: ours' simulated time is its budget, spent to within one attempt.
    plan = json.loads((tmp_path / "graspit" / "torus" / "graspit.json").read_text())
    assert plan["budget"] == pytest.approx(spent_simulated_time(sims["ours"]))
    runs = [a for a in plan["attempts"] if a.get("result")]
    assert plan["simulated_time"] >= plan["budget"] > plan["simulated_time"] - runs[-1]["sim_time"]
    best = max(runs, key=lambda a: (a["epsilon"], len(a["result"]["contact_points"])))
    assert plan["best"] == best["attempt"] and plan["judged"]["epsilon"] == best["epsilon"]
    assert isinstance(plan["judged"]["cage"]["caged_without_friction"], bool)
    text = report.read_text()
    for line in baselines_table(table, ("torus",), methods):
        assert line in text
    assert "GraspIt!-style search at the same simulated time" in text
    scores = json.loads((tmp_path / "scores.json").read_text())
    assert scores["grasps"] == 0  # no cage test of the methods: nothing to compare
    assert cage_margin(table, ("torus",)) == (None, [])  # no cage test of the methods


RESULTS = Path(__file__).resolve().parent.parent / "results" / "baselines"


@pytest.mark.skipif(not (RESULTS / "baselines.json").exists(), reason="no baselines results")
def test_committed_baselines_report_matches_its_result_files():
    table = json.loads((RESULTS / "baselines.json").read_text())
    table.pop("provenance", None)  # runs before provenance was recorded have none
    methods = [m for m in METHODS if m in table]
    objects = [n for n in table["ours"] if n != "all"]
    assert json.loads(json.dumps(read_baselines(RESULTS, objects, methods))) == table
    text = (RESULTS / "report.md").read_text()
    for line in baselines_table(table, objects, methods):
        assert line in text
    margin, _ = cage_margin(table, objects)
    assert f"{margin:+.0f} points" in text
