"""The escape analysis of linked grasps: where the loop sits in the final hand (against
an independent computation) and how a failed cage test says it left."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from drake_holegrasp.diagrams.grasp_run import grasp_object
from drake_holegrasp.evaluation.records import HypothesisRecord
from drake_holegrasp.evaluation.results import CageTest, Outcome, ProtocolResult
from drake_holegrasp.hand.layout import STATE_NAMES
from drake_holegrasp.hand.planning import hand_curves
from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.reports.escape_analysis import (
    escape_lines,
    grasp_geometry,
    how_it_left,
    linked_grasps,
)
from drake_holegrasp.topology import compute_loop_set


@pytest.fixture(scope="module")
def torus_record():
    mesh = make_object("torus")
    pts = sample_surface(mesh, 1500, 0.002, seed=0)
    loops = compute_loop_set(pts)
    result = grasp_object(pts, mesh, 0, 0, loops=loops)
    record = HypothesisRecord.of_grasp(result, key="L00S000", finish="controller")
    return record, loops.loops[0].points


def test_the_loop_sits_where_the_hand_kinematics_put_it(torus_record):
    record, loop = torus_record
    geometry = grasp_geometry(record, loop)
    # Independently: the palm centre is the 5th control point of both curves, computed in
    # the start frame and moved to the world by the start pose.
    X = np.asarray(record.start_pose)
    p = np.array([record.final_state[n] for n in STATE_NAMES])
    palm = X[:3, :3] @ hand_curves(p)[0, 4] + X[:3, 3]
    assert geometry["palm_to_loop"] == pytest.approx(
        np.linalg.norm(loop - palm, axis=1).min(), abs=2e-3)  # distal angles differ a little
    assert len(geometry["finger_gaps"]) == 3 and min(geometry["finger_gaps"]) >= 0.0
    assert geometry["loosest_gap"] == max(geometry["finger_gaps"])
    # A gap is a finger's clearance from the loop: within its radius of one is zero.
    assert geometry["loosest_gap"] < 0.1
    linked = [abs(v) >= 0.5 for v in record.linking]
    assert geometry["enclosing"] == (" and ".join(
        f"F{j + 1}-F3" for j in range(2) if linked[j]) or "none")


def test_linked_grasps_keep_only_the_linked_cage_tested_ones(torus_record):
    record, loop = torus_record
    held = replace(record, key="L00S000", cage=CageTest(ProtocolResult("cage")))
    unscored = replace(record, key="L00S001")
    weak = replace(held, key="L00S002", max_linking=0.6)
    rows = linked_grasps([held, unscored, weak], {0: loop})
    assert [r["key"] for r in rows] == ["L00S000"] and rows[0]["held"]


def test_how_it_left_reads_the_first_failing_perturbation():
    outcomes = [Outcome("gravity +x", False, True, None, 0.0, 0.05, 1.4),
                Outcome("gravity -x", False, False, 0.15, 0.1, 0.2, 0.2),
                Outcome("gravity +y", False, False, 0.3, 0.1, 0.2, 1.2)]
    assert how_it_left(outcomes) == {"perturbation": "gravity -x", "mode": "unlinked",
                                     "time": 0.15}
    assert how_it_left(outcomes[2:])["mode"] == "left the hand"
    assert how_it_left(outcomes[:1])["mode"] is None


def test_the_section_counts_and_lists_every_escape():
    row = {"object": "cup", "key": "L00S005", "max_linking": 1.3, "held": False,
           "fingers_in_contact": 3, "palm_to_loop": 0.06, "enclosing": "F1-F3 and F2-F3",
           "finger_gaps": [0.005, 0.006, 0.0], "loosest_gap": 0.006,
           "perturbation": "gravity +z", "mode": "unlinked", "time": 0.2}
    held = {**row, "key": "L00S006", "held": True, "palm_to_loop": 0.03}
    text = "\n".join(escape_lines({"ours": [row, held]}))
    assert "1 of 2 linked grasps" in text
    assert "| escaped | 1 | 60 | 6 | 3: 1 |" in text and "| held | 1 | 30 |" in text
    assert "| ours | cup | L00S005 | 1.30 | 60 | 5 / 6 / 0 |" in text
    assert escape_lines({"ours": []}) == []
