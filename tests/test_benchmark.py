"""The benchmark experiment end to end on two objects (fast), and its bookkeeping on
made-up records: outcomes by failure mode, solved and any, pooled shares."""

from __future__ import annotations

import json

import numpy as np
import pytest

from drake_holegrasp.evaluation.records import EscapeLoad, HypothesisRecord, LoopRecord
from drake_holegrasp.evaluation.results import Outcome, ProtocolResult
from drake_holegrasp.experiments.caging import benchmark_experiment, grasp_outcome, object_row
from drake_holegrasp.experiments.caging_figures import pooled
from drake_holegrasp.objects.caging_set import benchmark_object
from drake_holegrasp.procedure1 import Procedure1Result
from drake_holegrasp.runs.executors import SerialExecutor


def _record(key, gli, cage, dex, palm=0.01, load=0.25):
    def verdict(name, held):
        return ProtocolResult(name, [Outcome("pull +x", True, held, None, 0.0, 0.0, None)],
                              wall_time=0.5)

    return HypothesisRecord(key, 0, int(key[-1]), True, max_linking=gli,
                            palm_to_target_m=palm, wall_time=1.0, sim_time=3.0,
                            escape_load=EscapeLoad(load, simulated_time=0.5),
                            validation={"cage": verdict("cage", cage),
                                        "dexgraspbench": verdict("dexgraspbench", dex)})


def test_outcomes_solved_and_any_follow_the_best_ranked_grasp():
    # The best-ranked grasp is the one with the highest escape load, not the highest GLI.
    records = [_record("L00S0", 1.6, False, True), _record("L00S1", 1.2, True, True, load=4.0),
               _record("L00S2", 0.3, False, False, palm=0.2),
               _record("L00S3", 0.5, False, False)]
    assert [grasp_outcome(r, "cage") for r in records] == [
        "escaped", "held", "blocked", "unlinked"]
    loops = [LoopRecord(0, 0.3, True)]
    row = object_row("x", benchmark_object("hoop_mw"),
                     Procedure1Result(records, loops, (1, 1)), None)
    assert row["best"] == "L00S1"
    assert row["cage"]["solved"] is True and row["cage"]["any"] is True
    assert row["cage"]["solved_by_gli"] is False  # GLI alone would rank L00S0 first
    assert row["grasp_sim_s"] == pytest.approx(12.0) and row["score_sim_s"] == pytest.approx(2.0)
    assert row["dexgraspbench"]["solved"] is True and row["dexgraspbench"]["held"] == 2
    summary = pooled([row, {**row, "object": "y"}])
    assert summary["cage"]["held_share"]["k"] == 2 and summary["cage"]["held_share"]["n"] == 8
    assert summary["gli_precision"]["predicted"] == 4 and summary["gli_precision"]["caged"] == 2
    # One caged grasp of four per object: the escape load puts it above every other.
    a = summary["auroc"]
    assert a["all"]["escape load"] == 1.0 and a["all"]["escape load, then GLI"] == 1.0
    assert a["grasps"] == 8 and a["all"]["max GLI"] == pytest.approx(4 / 6)
    # Linked (GLI >= 1): L00S0 escaped at 1.6, L00S1 held at 1.2, in each object.
    assert a["linked"] == 4 and a["linked_only"]["max GLI"] == 0.0
    lo, hi = summary["cage"]["held_share"]["low"], summary["cage"]["held_share"]["high"]
    assert lo < 0.25 < hi


def test_an_object_without_a_usable_loop_is_recorded_with_its_reason():
    loops = [LoopRecord(0, 0.3, False, reason="hole narrower than a finger")]
    row = object_row("x", benchmark_object("hoop_mw"), Procedure1Result([], loops, (1, 1)),
                     None)
    assert row["simulated"] == 0 and "narrower than a finger" in row["why_nothing"]
    assert pooled([row])["not_run"] == {"x": row["why_nothing"]}


@pytest.mark.slow
def test_benchmark_on_every_object_one_hypothesis(tmp_path):
    """Every object of the set runs (or says why not), every simulated grasp is judged by
    both protocols, and the pooled figures count the rows."""
    from drake_holegrasp.config import override
    from drake_holegrasp.objects.caging_set import benchmark_objects
    from drake_holegrasp.procedure1 import Procedure1Config
    from drake_holegrasp.procedure1.config import PAPER_STEPS_ONLY

    # one planned hypothesis each, no search beyond it (tests/test_grasp_search.py has that)
    report = benchmark_experiment(tmp_path, SerialExecutor(), max_hypotheses=1,
                                  record=False, progress=False,
                                  base=override(Procedure1Config(), **PAPER_STEPS_ONLY))
    summary = json.loads((tmp_path / "summary.json").read_text())
    rows = summary["objects"]
    assert [r["object"] for r in rows] == [o.name for o in benchmark_objects()]
    text = report.read_text()
    for row in rows:
        assert f"| {row['object']} |" in text
        assert row["simulated"] <= 1
        if not row["simulated"]:
            assert row["why_nothing"], row["object"]
            continue
        for protocol in ("cage", "dexgraspbench"):
            figures = row[protocol]
            assert sum(figures["modes"].values()) == row["simulated"]
            assert figures["held"] == figures["modes"]["held"]
            assert figures["solved"] <= figures["any"]
    pooled = summary["pooled"]
    assert pooled["objects"] == len(rows)
    assert pooled["simulated"] == sum(r["simulated"] for r in rows)
    for protocol in ("cage", "dexgraspbench"):
        p = pooled[protocol]
        assert p["solved"] <= p["any"] <= pooled["objects_with_grasps"] <= pooled["objects"]
        assert p["held"] == sum(r[protocol]["held"] for r in rows if r["simulated"])


def test_benchmark_end_to_end_on_two_objects(tmp_path):
    names = ["peg_ring_mw", "stove_rim_gr"]
    turn = (0.0, 0.0, 30.0)  # the set's objects turned (yaw 30 deg) before anything else
    report = benchmark_experiment(tmp_path, SerialExecutor(), max_hypotheses=1, names=names,
                                  progress=False, object_pose=turn)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [r["object"] for r in summary["objects"]] == names
    assert summary["pooled"]["objects"] == 2
    text = report.read_text()
    assert "Wilson" in text and "DexGraspBench" in text and "commit" in text
    assert "peg_ring_mw by roll 0, pitch 0, yaw 30 deg" in text  # the turn is reported
    for row in summary["objects"]:
        assert (tmp_path / "thumbnails" / f"{row['object']}.png").exists()
        if row["simulated"]:
            v = json.loads((tmp_path / row["object"] / "hypotheses.json").read_text())
            sim = [h for h in v["hypotheses"] if h.get("validation")]
            assert {"cage", "dexgraspbench"} <= set(sim[0]["validation"])
            assert row["recording"] and (tmp_path / row["recording"][0]).exists()
            assert row["object_pose"]["how"] == "roll 0, pitch 0, yaw 30 deg"
            grasps = json.loads((tmp_path / row["object"] / "grasps.json").read_text())
            np.testing.assert_allclose(grasps["X_WO"], row["object_pose"]["X_WO"])
            assert np.degrees(np.arctan2(grasps["X_WO"][1][0], grasps["X_WO"][0][0])) == \
                pytest.approx(30.0)
    assert (tmp_path / "index.html").exists()
    # resumable: a second run simulates nothing new and reports the same figures
    again = benchmark_experiment(tmp_path, SerialExecutor(), max_hypotheses=1, names=names,
                                 progress=False, record=False, object_pose=turn)
    summary2 = json.loads((again.parent / "summary.json").read_text())
    assert summary2["pooled"]["cage"] == summary["pooled"]["cage"]


def test_the_time_to_the_first_holding_grasp_sums_the_run_costs_in_order():
    """Each hypothesis costs its grasp (every finish) and escape load; the walk stops at the
    first grasp the frictionless cage holds, and adds the plan to the wall time."""
    from drake_holegrasp.evaluation.records import AlternativeFinish
    from drake_holegrasp.experiments.caging import first_hold

    records = [_record("L00S0", 1.6, False, True), _record("L00S1", 1.2, False, True),
               _record("L00S2", 1.4, True, True), _record("L00S3", 1.5, True, True)]
    records[1].alternative = AlternativeFinish("straight", 0.4, EscapeLoad(0.1, [], 0.25, 0.2),
                                               2.0, 0.75, "DONE")
    records[1].grasp_sim_time = 5.0
    assert records[0].run_cost() == (3.5, 1.0)  # 3 s grasp + 0.5 s score; 1 s wall
    assert records[1].run_cost() == (5.75, 1.95)  # both finishes, both scores
    first = first_hold(records, plan_time=0.4)
    assert first == {"sim_s": pytest.approx(3.5 + 5.75 + 3.5),
                     "wall_s": pytest.approx(0.4 + 1.0 + 1.95 + 1.0), "hypotheses": 3}
    assert first_hold(records[:2], plan_time=0.4) is None


def test_grips_count_for_the_friction_protocols_where_no_caging_grasp_holds():
    from drake_holegrasp.experiments.caging_figures import grip_figures

    def grip(dex, pick):
        return {"simulated": True, "sim_s": 30.0, "held": {"dexgraspbench": dex, "pick": pick}}

    rows = [{"dexgraspbench": {"solved": True}, "pick": {"solved": False}},  # caging grasp
            {"dexgraspbench": {"solved": False}, "pick": {"solved": False},
             "grip": grip(True, True)},
            {"grip": grip(False, True)},  # nothing simulated but the grip
            {"grip": grip(True, False)}]
    out = grip_figures(rows, 5)
    assert out["objects"] == 3 and out["median_sim_s"] == 30.0
    assert out["dexgraspbench_held"] == 2 and out["dexgraspbench_solved_with_grips"] == 3
    assert out["pick_held"] == 2 and out["pick_solved_with_grips"] == 2
    assert out["pick_solved_with_grips_share"]["n"] == 5
    without_pick = grip_figures([{k: v for k, v in r.items() if k != "pick"} for r in rows], 5)
    assert "pick_held" not in without_pick and without_pick["dexgraspbench_held"] == 2
