"""Procedure 1's typed records (evaluation.records) at the one JSON boundary: every committed
record reads back and writes again byte for byte, a new record has the layout records have
always had, and what a record says (verdicts, loads, times) is read from its typed parts."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from drake_holegrasp.evaluation.records import (
    GRASP_FIELDS,
    AlternativeFinish,
    EscapeLoad,
    HypothesisRecord,
)
from drake_holegrasp.evaluation.results import CageTest, Outcome, ProtocolResult
from drake_holegrasp.runs.store import read_records

RESULTS = Path(__file__).resolve().parent.parent / "results"


def _committed_documents():
    for path in sorted(RESULTS.glob("**/hypotheses.json*")):
        text = path.read_text()
        if path.suffix == ".jsonl":
            yield from (json.loads(line) for line in text.splitlines() if line.strip())
        else:
            yield from json.loads(text)["hypotheses"]


def test_every_committed_record_reads_back_and_writes_again_byte_for_byte():
    docs = list(_committed_documents())
    assert len(docs) > 3000  # every results folder, old layouts included
    differ = [d["key"] for d in docs
              if json.dumps(HypothesisRecord.from_json(d).to_json()) != json.dumps(d)]
    assert not differ, differ[:5]


def test_a_new_record_has_the_layout_of_the_committed_ones():
    """Built from its parts (no layout read back), a record of today's kind writes the keys
    in the order the committed records of that kind have them, with the same values."""
    kinds = {}
    for d in _committed_documents():
        kind = ("failed" if d.get("failed") else "simulated" if d.get("max_linking") is not None
                else "obstructed" if "start_pose" in d else "rejected")
        if kind != "simulated" or "grasp_sim_time" in d and "contact_points" in d:
            kinds.setdefault((kind, tuple(d)), d)
    assert {k for k, _ in kinds} >= {"simulated", "obstructed"}
    for d in kinds.values():
        fresh = HypothesisRecord.from_json(d)
        fresh.layout = None  # as if built by the worker
        assert json.dumps(fresh.to_json()) == json.dumps(d), list(d)


def test_a_failed_record_and_a_grasp_record_write_their_own_layouts():
    failed = HypothesisRecord("L01S002", 1, 2, True, reason="timeout after 5 s", failed=True)
    assert list(failed.to_json()) == ["key", "loop", "segment", "accepted", "failed",
                                      "reason", "max_linking"]
    assert not failed.simulated and failed.load_g is None and failed.caged_without_friction is None
    rejected = HypothesisRecord("L00S---", 0, None, False, reason="loop too short for the hand")
    assert list(rejected.to_json()) == ["key", "loop", "segment", "accepted", "reason"]

    class Grasp:  # the fields of a GraspResult
        pass

    grasp = Grasp()
    for name in GRASP_FIELDS:
        setattr(grasp, name, 0.5 if name == "max_linking" else None)
    record = HypothesisRecord.of_grasp(grasp, key="L00S000", finish="controller")
    record.escape_load = EscapeLoad(2.5, [Outcome("ramp +x", False, False, 0.25, 0.1, 0.2, 0.4)],
                                    1.2, 0.3)
    record.alternative = AlternativeFinish("straight", 0.2, EscapeLoad(0.5), 6.0, 0.9, "DONE")
    record.grasp_sim_time = 12.0
    doc = record.to_json()
    assert list(doc)[:len(GRASP_FIELDS)] == list(GRASP_FIELDS)
    assert list(doc)[len(GRASP_FIELDS):] == ["key", "accepted", "reason", "finish",
                                             "escape_load", "alternative", "grasp_sim_time"]
    back = HypothesisRecord.from_json(json.loads(json.dumps(doc)))
    assert back.load_g == 2.5 and back.alternative.escape_load.g == 0.5
    assert back.escape_load.outcomes[0].escape_time == 0.25
    assert back.spent_sim_time == 12.0 and back.to_json() == doc


def test_a_record_says_its_verdicts_from_its_typed_parts():
    held = [Outcome("gravity +x", False, True, None, 0.01, 0.05, 1.2, 0.4)]
    record = HypothesisRecord(
        "L00S000", 0, 0, True, max_linking=1.3, sim_time=4.0,
        cage=CageTest(ProtocolResult("cage", held),
                      ProtocolResult("cage_with_friction",
                                     [Outcome("gravity +x", True, False, 0.2, 0.1, 0.2, 0.3)])),
        validation={"cage": ProtocolResult("cage", held),
                    "dexgraspbench": ProtocolResult("dexgraspbench")})
    assert record.caged_without_friction and not record.caged_with_friction
    assert record.held("cage") and not record.held("dexgraspbench")
    assert record.spent_sim_time == 4.0  # older records: only the kept finish's time
    assert record.simulated


def test_unknown_fields_of_a_newer_version_are_kept(tmp_path):
    doc = {"key": "L00S---", "loop": 0, "segment": None, "accepted": False,
           "reason": "loop too short for the hand", "wrist": "some-future-field"}
    record = HypothesisRecord.from_json(doc)
    assert record.extra == {"wrist": "some-future-field"} and record.to_json() == doc
    path = tmp_path / "hypotheses.jsonl"
    path.write_text(json.dumps(doc) + "\n")
    (back,) = read_records(path)
    assert back.reason == "loop too short for the hand" and back.segment is None


@pytest.mark.parametrize("missing", ["finish", "contact_points", "grasp_sim_time"])
def test_records_from_before_a_field_existed_read_as_none(missing):
    doc = next(d for d in _committed_documents() if d.get("max_linking") is not None
               and "contact_points" in d and "grasp_sim_time" in d)
    old = {k: v for k, v in doc.items() if k != missing}
    record = HypothesisRecord.from_json(old)
    assert getattr(record, missing) is None and record.to_json() == old


def test_every_committed_loop_document_reads_back_as_a_loop_record():
    from drake_holegrasp.evaluation.records import LoopRecord
    from drake_holegrasp.runs.store import loops_of

    runs = [json.loads(p.read_text()) for p in sorted(RESULTS.glob("**/hypotheses.json"))]
    loops = [(doc, lp) for run in runs for doc, lp in zip(run["loops"], loops_of(run))]
    assert len(loops) > 100
    assert all(lp.to_json() == doc for doc, lp in loops)
    assert all(isinstance(lp, LoopRecord) and len(lp.points) >= 3 for _, lp in loops)


def test_the_grasp_fields_are_the_grasp_results():
    """records.py names a GraspResult's fields itself (it imports no Drake): they must stay
    the dataclass's, in its order, with its hand and its path apart (named by a record when
    it is not the BH8-280, the package's default; the path written only when there is one)."""
    from dataclasses import fields

    from drake_holegrasp.diagrams.grasp_run import GraspResult
    from drake_holegrasp.evaluation.records import NAMELESS_HAND
    from drake_holegrasp.hand.spec import DEFAULT_HAND

    assert GRASP_FIELDS + ("hand", "path") == tuple(f.name for f in fields(GraspResult))
    assert NAMELESS_HAND == DEFAULT_HAND


def test_a_record_names_its_hand_unless_it_is_the_barrett():
    doc = {"key": "L00S---", "loop": 0, "segment": None, "accepted": False,
           "reason": "loop too short for the hand", "hand": "shadow"}
    record = HypothesisRecord.from_json(doc)
    assert record.hand == "shadow" and record.extra == {} and record.to_json() == doc
    barrett = {k: v for k, v in doc.items() if k != "hand"}
    back = HypothesisRecord.from_json(barrett)
    assert back.hand is None and back.to_json() == barrett
