"""The grasp search (issue 35 item 2): an object none of whose hypotheses holds the full
escape load gets its hypotheses tried again from the other quarters of their segment's plane,
a batch at a time, until one holds or the budget is spent."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from drake_holegrasp.config import override
from drake_holegrasp.errors import SettingError
from drake_holegrasp.evaluation.records import EscapeLoad, HypothesisRecord
from drake_holegrasp.grasping.hypotheses import hypothesis_key
from drake_holegrasp.objects import make_object
from drake_holegrasp.objects.sampling import sample_mesh
from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1
from drake_holegrasp.procedure1 import search as search_module
from drake_holegrasp.procedure1.config import SMALLEST_SEARCH_BUDGET, SearchSettings
from drake_holegrasp.procedure1.search import BATCH, candidate_pairs, run_search


def test_a_variants_key_names_its_approach_and_reads_back():
    assert hypothesis_key(3, 7) == "L03S007"
    assert hypothesis_key(3, 7, np.pi / 2) == "L03S007A090"
    assert hypothesis_key(3, 7, -np.pi / 2) == "L03S007A270"
    assert hypothesis_key(3, 7, np.pi) == "L03S007A180"
    assert hypothesis_key(3, 7, 0.0, rolled=True) == "L03S007A000R"
    assert hypothesis_key(3, 7, np.pi / 2, rolled=True) == "L03S007A090R"
    rolled = HypothesisRecord("L03S007A000R", 3, 7, True, approach_deg=0.0, max_linking=0.1)
    assert rolled.problems() == [] and rolled.rolled
    assert not HypothesisRecord("L03S007A090", 3, 7, True).rolled
    assert hypothesis_key(3, 7, 0.0, spread=np.pi / 2) == "L03S007A000P090"
    assert hypothesis_key(3, 7, np.pi, rolled=True, spread=0.349) == "L03S007A180RP020"
    spread = HypothesisRecord("L03S007A000P090", 3, 7, True, approach_deg=0.0, max_linking=0.1)
    assert spread.problems() == [] and not spread.rolled
    assert spread.preshape_spread == pytest.approx(np.pi / 2)
    both = HypothesisRecord("L03S007A180RP020", 3, 7, True, approach_deg=180.0)
    assert both.rolled and both.preshape_spread == pytest.approx(np.deg2rad(20))
    assert HypothesisRecord("L03S007A090", 3, 7, True).preshape_spread is None
    assert HypothesisRecord("L03S007", 3, 7, True).preshape_spread is None
    ok = HypothesisRecord("L03S007A270", 3, 7, True, approach_deg=-90.0, max_linking=0.1)
    assert ok.problems() == []
    wrong = HypothesisRecord("L03S007A090", 3, 7, True, approach_deg=-90.0, max_linking=0.1)
    assert any("approach" in p for p in wrong.problems())


@pytest.mark.parametrize("budget", [0.0, -5.0, SMALLEST_SEARCH_BUDGET - 0.5])
def test_a_budget_too_small_for_one_grasp_is_refused_with_the_smallest_useful(budget):
    with pytest.raises(SettingError) as info:
        SearchSettings(search_budget=budget)
    assert "\n" not in str(info.value) and "search_budget" in str(info.value)
    if budget > 0:
        assert f"at least {SMALLEST_SEARCH_BUDGET:g}" in str(info.value)


def _record(segment: int, load: float, approach: float = 0.0, sim: float = 3.0):
    key = hypothesis_key(0, segment, None if approach == 0.0 else np.deg2rad(approach))
    return HypothesisRecord(key, 0, segment, True, max_linking=0.5, approach_deg=approach,
                            sim_time=sim, escape_load=EscapeLoad(load, [], 1.0, 0.1))


def test_candidates_follow_the_ranking_rolled_first_then_spread_then_the_other_quarters():
    hyps = [_record(1, 0.25), _record(2, 1.5, approach=90.0), _record(3, 0.5)]
    pairs = candidate_pairs(hyps, np.pi / 2)
    assert [p[1] for p in pairs] == [2] * 5 + [3] * 5 + [1] * 5  # best escape load first
    degrees = [round(np.rad2deg(p[2])) % 360 for p in pairs]
    assert [p[3] for p in pairs] == [True, False, False, False, False] * 3
    assert [p[4] for p in pairs] == [None, np.pi / 2, None, None, None] * 3
    assert degrees[:5] == [90, 90, 270, 180, 0]  # segment 2 was tried at 90 deg: rolled,
    assert degrees[5:10] == [0, 0, 90, 270, 180]  # then spread there
    # a run that starts at the widest spread already: no spread variants
    assert [p[:4] for p in candidate_pairs(hyps)] == [p[:4] for p in pairs if p[4] is None]


def test_the_spread_variant_is_the_hands_widest_preshape_unless_the_run_starts_there():
    from drake_holegrasp.config import with_hand
    from drake_holegrasp.procedure1.search import other_spread

    assert other_spread(Procedure1Config()) == pytest.approx(np.pi / 2)
    base = Procedure1Config()
    shadow = replace(base, grasp=with_hand(base.grasp, "shadow"))
    assert np.rad2deg(other_spread(shadow)) == pytest.approx(20.0)
    controller = replace(base.grasp.controller, preshape_spread=np.pi / 2)
    wide = override(base, controller=controller)
    assert other_spread(wide) is None


def _fake_search(monkeypatch, loads: list[float], budget: float):
    """run_search on planned variants whose grasps have these escape loads (no Drake)."""
    config = override(Procedure1Config(), search_budget=budget)
    hyps = [_record(s, 0.25) for s in range(len(loads))]
    pairs = candidate_pairs(hyps, search_module.other_spread(config))
    per_parent = len(pairs) // len(hyps)
    loads = dict(zip([hypothesis_key(*p[:4], spread=p[4]) for p in pairs],
                     [loads[k // per_parent] for k in range(len(pairs))]))
    monkeypatch.setattr(search_module, "plan_variants", lambda points, plan, cfg, prs: (
        [(*p[:3], hypothesis_key(*p[:4], spread=p[4]), *p[3:]) for p in prs], 0))
    asked = []

    def simulate(batch):
        asked.append([v[3] for v in batch])
        return {v[3]: _record(v[1], loads[v[3]], np.rad2deg(v[2]) % 360) for v in batch}

    records, summary = run_search(None, None, hyps, config, simulate=simulate)
    return records, summary, asked


def test_the_search_stops_after_the_batch_that_holds_the_full_load(monkeypatch):
    records, summary, asked = _fake_search(monkeypatch, [0.5, 0.5, 4.0, 0.5], budget=1000.0)
    # five variants a hypothesis, BATCH a batch: the third hypothesis's first ones (10, 11)
    # end the third batch
    assert summary.stopped == "held" and summary.run == 3 * BATCH
    assert len(asked) == 3 and all(len(b) == BATCH for b in asked)
    assert any(r.load_g >= 4.0 for r in records[2 * BATCH:]) and len(records) == 3 * BATCH


def test_the_search_stops_once_the_budget_is_spent_and_else_runs_every_variant(monkeypatch):
    _, summary, asked = _fake_search(monkeypatch, [0.5] * 4, budget=SMALLEST_SEARCH_BUDGET)
    per_batch = BATCH * (3.0 + 1.0)  # each variant: its grasp and its escape load
    assert summary.stopped == "budget" and len(asked) == int(np.ceil(10.0 / per_batch))
    assert summary.spent == pytest.approx(len(asked) * per_batch)
    _, summary, asked = _fake_search(monkeypatch, [0.5] * 2, budget=1000.0)
    assert summary.stopped == "exhausted" and summary.run == 10 and summary.planned == 10


@pytest.fixture(scope="module")
def short_torus():
    """A torus whose grasps are cut short (1 s): none holds the full load."""
    mesh = make_object("torus")
    points = sample_mesh(mesh, 0.018, points=2100, noise=0.0, seed=0, cap=40_000).points
    config = override(Procedure1Config(), max_hypotheses=2, max_time=1.0,
                      search_budget=SMALLEST_SEARCH_BUDGET)
    return points, mesh, config


def test_the_search_runs_turned_variants_stored_and_resumed(short_torus, tmp_path):
    points, mesh, config = short_torus
    result = run_procedure1(points, mesh, tmp_path, config=config, workers=1, progress=False)
    search = result.search
    assert search["stopped"] in ("budget", "held", "exhausted") and search["run"] >= 1
    assert search["spent"] >= SMALLEST_SEARCH_BUDGET or search["stopped"] != "budget"
    variants = [r for r in result.records if "A" in r.key]
    assert len(variants) == search["run"] and all(r.simulated for r in variants)
    for r in variants:
        assert r.problems() == [] and round(r.approach_deg) % 360 == int(r.key[8:11])
    # the first batch has the best hypothesis rolled, then spread: its hand closes spread
    # (within 0.2 rad after these 1 s grasps; the run's own hand stays at 0)
    spread = [r for r in variants if r.preshape_spread is not None]
    assert spread and all(abs(r.final_state["spread"] - np.pi / 2) < 0.2 for r in spread)
    assert all(abs(r.final_state["spread"]) < 0.05 for r in variants if r.preshape_spread is None)
    doc = json.loads((tmp_path / "hypotheses.json").read_text())
    assert doc["search"] == search and len(doc["hypotheses"]) == len(result.records)
    again = run_procedure1(points, mesh, tmp_path, config=config, workers=1, progress=False)
    assert again.search == search  # the same batches, read back, the same stop
    assert [r.to_json() for r in again.records] == [r.to_json() for r in result.records]


def test_no_search_when_asked_for_none(short_torus, tmp_path):
    points, mesh, config = short_torus
    result = run_procedure1(points, mesh, tmp_path, config=override(config, grasp_search=False),
                            workers=1, progress=False)
    assert result.search is None and not [r for r in result.records if "A" in r.key]


def test_the_rolled_start_is_the_paper_start_turned_half_a_turn_about_its_approach():
    from drake_holegrasp.grasping.frames import segment_frame
    from drake_holegrasp.grasping.start_pose import start_pose

    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    loop = np.c_[0.1 * np.cos(t), 0.1 * np.sin(t), 0 * t]
    rng = np.random.default_rng(0)
    for segment in (0, 7, 21):
        frame = segment_frame(loop, segment)
        curves = rng.normal(scale=0.05, size=(2, 8, 3)) + [0, 0, 0.1]
        paper = start_pose(frame, curves, 0.08, 0.3)
        rolled = start_pose(frame, curves, 0.08, 0.3, rolled=True)
        assert rolled.sign == -paper.sign
        np.testing.assert_allclose(rolled.rotation, paper.rotation @ np.diag([-1, -1, 1]),
                                   atol=1e-12)
        np.testing.assert_allclose(rolled.base_position, paper.base_position)
        np.testing.assert_allclose(rolled.palm_centre, paper.palm_centre)
        # the paper's choice is the one whose smallest winding is larger (ties: +T)
        assert paper.windings.min() >= rolled.windings.min()


def test_a_full_load_no_cage_test_confirms_starts_the_search_and_its_variants_are_confirmed(
        tmp_path, monkeypatch):
    """The torus's grasps hold the full load; with a cage test that cages nothing, the run
    searches anyway (why: no confirmed cage), spends its budget, and confirms its best
    variants; a resumed run repeats it exactly."""
    from drake_holegrasp.procedure1 import steps

    tested = []

    def nothing_cages(record):
        tested.append(record.key)
        record.confirmed = False
        return record

    monkeypatch.setattr(steps, "confirm_grasp", nothing_cages)
    mesh = make_object("torus")
    points = sample_mesh(mesh, 0.018, points=2100, noise=0.0, seed=0, cap=40_000).points
    config = override(Procedure1Config(), max_hypotheses=2, max_time=15.0,
                      search_budget=SMALLEST_SEARCH_BUDGET)
    result = run_procedure1(points, mesh, tmp_path, config=config, workers=1, progress=False)
    assert any(r.load_g >= 4.0 for r in result.records if "A" not in r.key)
    search = result.search
    assert search["why"] == "no confirmed cage" and search["stopped"] in ("budget", "exhausted")
    variants = [r.key for r in result.records if "A" in r.key]
    assert variants and len(tested) == 2 + min(3, len(variants))  # both planned, 3 variants
    assert set(tested[2:]) <= set(variants)
    again = run_procedure1(points, mesh, tmp_path, config=config, workers=1, progress=False)
    assert again.search == search and len(tested) == 2 + min(3, len(variants))  # none again


def test_a_records_grasp_config_is_the_one_it_ran_with():
    from drake_holegrasp.procedure1.finishes import record_config

    grasp = Procedure1Config().grasp
    plain = HypothesisRecord("L00S001", 0, 1, True, finish="controller")
    assert record_config(plain, grasp) == grasp
    spread = HypothesisRecord("L00S001A000P090", 0, 1, True, finish="straight")
    config = record_config(spread, grasp)
    assert config.controller.preshape_spread == pytest.approx(np.pi / 2)
    assert config.controller.max_iterations == 0  # approach-and-close, as it ran
    assert config.controller.preshape_fingers == 0.0
