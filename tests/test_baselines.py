"""The baselines: sampled power-grasp start poses, and the three-method experiment read
back from its result files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from drake_holegrasp.experiments.ablation import read_ablation
from drake_holegrasp.experiments.baselines import (
    METHODS,
    baselines_experiment,
    baselines_table,
    cage_margin,
    method_configs,
    read_baselines,
)
from drake_holegrasp.grasping.baselines import sampled_direction, sampled_start_pose


def test_sampled_start_pose_faces_its_target_from_outside():
    target, outward = np.array([0.1, 0.2, 0.3]), np.array([0.0, 0.0, 1.0])
    for seed in range(20):
        pose = sampled_start_pose(target, outward, 0.08, 0.5, np.random.default_rng(seed))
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


def test_approach_and_close_has_no_controller_and_reaches_far_enough():
    configs = method_configs(4, False)
    assert list(configs) == list(METHODS)
    direct = configs["approach-and-close"]
    assert direct.controller.max_iterations == 0 and direct.controller.preshape_fingers == 0
    assert direct.auto_grasp.max_travel > direct.standoff
    assert configs["sampled-power"].start_mode == "sampled"


def test_small_baselines_run_reads_its_results(tmp_path):
    report = baselines_experiment(tmp_path, objects=("torus",), max_hypotheses=1, cage=False,
                                  workers=1)
    table = json.loads((tmp_path / "baselines.json").read_text())
    assert table.pop("provenance")["versions"]["drake"]
    assert table == json.loads(json.dumps(read_baselines(tmp_path, ("torus",))))
    assert table["topological"]["torus"]["share_075"] == read_ablation(
        tmp_path, METHODS, ("torus",))["topological"]["torus"]["share_075"]
    docs = {m: json.loads((tmp_path / m / "torus" / "hypotheses.json").read_text())
            for m in METHODS}
    sims = {m: [h for h in d["hypotheses"] if h.get("max_linking") is not None]
            for m, d in docs.items()}
    assert all(len(s) == 1 for s in sims.values())
    assert sims["approach-and-close"][0]["controller_iterations"] == 0
    assert sims["topological"][0]["controller_iterations"] > 50
    # The paper's start pose for both first methods; a sampled one for the third.
    assert sims["topological"][0]["start_pose"] == sims["approach-and-close"][0]["start_pose"]
    assert sims["sampled-power"][0]["start_pose"] != sims["topological"][0]["start_pose"]
    text = report.read_text()
    for line in baselines_table(table, ("torus",)):
        assert line in text
    assert cage_margin(table, ("torus",)) == (None, [])  # no cage test in this run


RESULTS = Path(__file__).resolve().parent.parent / "results" / "baselines"


@pytest.mark.skipif(not (RESULTS / "baselines.json").exists(), reason="no baselines results")
def test_committed_baselines_report_matches_its_result_files():
    table = json.loads((RESULTS / "baselines.json").read_text())
    table.pop("provenance", None)  # runs before provenance was recorded have none
    objects = [n for n in table["topological"] if n != "all"]
    assert json.loads(json.dumps(read_baselines(RESULTS, objects))) == table
    text = (RESULTS / "report.md").read_text()
    for line in baselines_table(table, objects):
        assert line in text
    margin, _ = cage_margin(table, objects)
    assert f"{margin:+.0f} points" in text
