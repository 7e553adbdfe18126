"""The controller ablation's table is read back from its result files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from drake_holegrasp.experiments.ablation import (
    ABLATION_ROWS,
    ablation_table,
    controller_ablation,
    read_ablation,
)

RESULTS = Path(__file__).resolve().parent.parent / "results" / "controller_ablation"


def _check_against_files(out: Path, table: dict) -> None:
    for row, per in table.items():
        for name, figures in per.items():
            if name == "all":
                continue
            doc = json.loads((out / row / name / "hypotheses.json").read_text())
            sims = [h for h in doc["hypotheses"] if h.get("max_linking") is not None]
            gli = np.array([h["max_linking"] for h in sims])
            assert figures["simulated"] == len(sims)
            assert figures["share_075"] == pytest.approx((gli >= 0.75).mean())
            assert figures["share_100"] == pytest.approx((gli >= 1.0).mean())
            # The row's configuration is the one recorded with its results (flat in the
            # folders from before the settings had groups: read either way).
            from drake_holegrasp.grasping.task_map import CONTROLLERS

            assert _recorded_controller(doc) == CONTROLLERS[row]


def _recorded_controller(doc):
    """The controller a hypotheses.json was run with, as its config records it."""
    from drake_holegrasp.config import config_from_dict
    from drake_holegrasp.procedure1 import Procedure1Config

    return config_from_dict(doc["config"], Procedure1Config).grasp.controller


def test_small_ablation_reads_its_results(tmp_path):
    report = controller_ablation(tmp_path, objects=("cup",), rows=("paper", "ours-with-band"),
                                 max_hypotheses=1, cage=False, workers=1)
    table = json.loads((tmp_path / "ablation.json").read_text())
    assert table.pop("provenance")["versions"]["drake"]
    _check_against_files(tmp_path, table)
    text = report.read_text()
    for line in ablation_table(table):
        assert line in text
    paper = json.loads((tmp_path / "paper" / "cup" / "hypotheses.json").read_text())
    ours = json.loads((tmp_path / "ours-with-band" / "cup" / "hypotheses.json").read_text())
    assert paper["config"]["grasp"]["controller"]["tracking_band"] is None
    assert _recorded_controller(ours).tracking_band is not None
    # Same hypotheses in both rows: the plans do not depend on the controller.
    keys = [[h["key"] for h in d["hypotheses"]] for d in (paper, ours)]
    assert keys[0] == keys[1]


@pytest.mark.skipif(not (RESULTS / "ablation.json").exists(), reason="no ablation results")
def test_committed_ablation_table_matches_its_result_files():
    table = json.loads((RESULTS / "ablation.json").read_text())
    table.pop("provenance", None)  # runs before provenance was recorded have none
    assert list(table) == list(ABLATION_ROWS)
    objects = [n for n in table["ours"] if n != "all"]
    assert read_ablation(RESULTS, ABLATION_ROWS, objects) == table
    _check_against_files(RESULTS, table)
    text = (RESULTS / "report.md").read_text()
    for line in ablation_table(table):
        assert line in text
