"""The solved-versus-budget curve (issue 35 item 5): the answer a run would give had it
stopped after B simulated seconds, walked in the run's order."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drake_holegrasp.evaluation.records import (
    FORCE_CLOSURE,
    FORCE_CLOSURE_KEY,
    EscapeLoad,
    HypothesisRecord,
)
from drake_holegrasp.evaluation.results import Outcome, ProtocolResult
from drake_holegrasp.experiments.budget_curve import anytime_points, budget_lines, solved_at


def _verdict(name: str, held: bool) -> ProtocolResult:
    return ProtocolResult(name, [Outcome("pull", True, held, None if held else 0.1, 0.0, 0.0,
                                         None)])


def _record(key: str, load: float, *, cage: bool, dgb: bool, sim: float = 5.0):
    return HypothesisRecord(key, 0, 0, True, max_linking=1.0, sim_time=sim,
                            escape_load=EscapeLoad(load, [], 1.0, 0.0),
                            validation={"cage": _verdict("cage", cage),
                                        "dexgraspbench": _verdict("dexgraspbench", dgb)})


def test_the_answer_at_each_step_is_the_best_ranked_so_far():
    records = [_record("L00S000", 0.5, cage=False, dgb=True),
               _record("L00S001", 4.0, cage=True, dgb=True),
               _record("L00S002", 1.0, cage=False, dgb=False)]
    steps = anytime_points(records)
    assert [s[0] for s in steps] == [6.0, 12.0, 18.0]  # grasp 5 s + escape load 1 s each
    assert [s[1] for s in steps] == [False, True, True]  # the 4 g grasp stays the answer
    assert [s[2] for s in steps] == [True, True, True]
    rows = [{"anytime": steps}, {"anytime": []}, {}]
    assert list(solved_at(rows, [5.9, 6.0, 12.0, 100.0], 1)) == [0, 0, 1, 1]
    assert list(solved_at(rows, [5.9, 6.0, 12.0, 100.0], 2)) == [0, 1, 1, 1]
    (line, _) = budget_lines(rows, Path("curve.png"))
    assert "15 s: 1 / 1" in line and "median 18 s" in line  # of the objects run


def test_the_grip_counts_for_dexgraspbench_only_once_reached():
    records = [_record("L00S000", 0.25, cage=False, dgb=False)]
    grip = HypothesisRecord(FORCE_CLOSURE_KEY, None, None, True, max_linking=0.0,
                            kind=FORCE_CLOSURE, sim_time=3.0, grasp_sim_time=30.0,
                            validation={"dexgraspbench": _verdict("dexgraspbench", True)})
    steps = anytime_points(records, grip)
    assert steps == [[6.0, False, False], [36.0, False, True]]
    assert anytime_points([], grip) == [[30.0, False, True]]
    # once reached, the grip is the answer (it ranks first where the run found no cage)
    held = [_record("L00S000", 0.25, cage=False, dgb=True)]
    dropped = HypothesisRecord(FORCE_CLOSURE_KEY, None, None, True, max_linking=0.0,
                               kind=FORCE_CLOSURE, sim_time=3.0, grasp_sim_time=30.0,
                               validation={"dexgraspbench": _verdict("dexgraspbench", False)})
    assert anytime_points(held, dropped) == [[6.0, False, True], [36.0, False, False]]
    assert list(solved_at([{"anytime": steps}], np.array([35.0, 36.0]), 2)) == [0, 1]
