"""Fault injection on the run store: kills, two writers, full disks, corrupt files."""

from __future__ import annotations

import json
import logging
import os
import signal
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pytest

from drake_holegrasp.config import override
from drake_holegrasp.errors import RunFolderError
from drake_holegrasp.evaluation.records import HypothesisRecord
from drake_holegrasp.runs.folder import run_setup
from drake_holegrasp.runs.store import DATABASE, RUN_SETUP, RunStore


def _setup(max_time=25.0):
    return run_setup({"max_time": max_time}, False, None, np.zeros((3, 3)),
                     vertices=np.zeros((3, 3)), faces=np.zeros((1, 3), dtype=int))


def _rec(k: int, failed: bool = False) -> HypothesisRecord:
    return HypothesisRecord(f"L00S{k:03d}", 0, k, True, failed=failed,
                            max_linking=None if failed else 0.1 * k)


HOLDER = """
import sys, time
import numpy as np
from drake_holegrasp.runs.folder import run_setup
from drake_holegrasp.runs.store import RunStore
from drake_holegrasp.evaluation.records import HypothesisRecord
setup = run_setup({"max_time": 25.0}, False, None, np.zeros((3, 3)), vertices=np.zeros((3, 3)),
                  faces=np.zeros((1, 3), dtype=int))
store = RunStore(sys.argv[1], setup)
store.add(HypothesisRecord("L00S000", 0, 0, True, max_linking=1.0))
print("holding", flush=True)
time.sleep(60)
"""


def _hold(folder):
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(folder)], stdout=subprocess.PIPE,
                            text=True)
    assert proc.stdout.readline().strip() == "holding"
    return proc


def test_a_second_writer_is_refused_in_one_line_and_a_dead_ones_lock_is_taken_over(tmp_path,
                                                                                    caplog):
    proc = _hold(tmp_path)
    try:
        with pytest.raises(RunFolderError, match=rf"in use by PID {proc.pid} on .* since ") \
                as err:
            RunStore(tmp_path, _setup())
        assert "\n" not in str(err.value) and "another --out" in str(err.value)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    with caplog.at_level(logging.WARNING), RunStore(tmp_path, _setup()) as store:
        assert list(store.records()) == ["L00S000"]  # what the killed writer committed
    assert f"from PID {proc.pid}" in caplog.text and "no longer running" in caplog.text


def test_records_survive_and_the_set_up_is_checked(tmp_path):
    with RunStore(tmp_path, _setup()) as store:
        for k in range(3):
            store.add(_rec(k))
        store.export()
    lines = (tmp_path / "hypotheses.jsonl").read_text().splitlines()
    assert [json.loads(x)["key"] for x in lines] == ["L00S000", "L00S001", "L00S002"]
    with pytest.raises(RunFolderError, match=r"max_time: 25.0 -> 5.0.*another --out"):
        RunStore(tmp_path, _setup(5.0))
    with RunStore(tmp_path, _setup()) as store:
        assert len(store.records()) == 3


def test_failed_records_are_kept_until_retried(tmp_path):
    with RunStore(tmp_path, _setup()) as store:
        store.add(_rec(0))
        store.add(_rec(1, failed=True))
    with RunStore(tmp_path, _setup()) as store:
        assert store.records()["L00S001"].failed
    with RunStore(tmp_path, _setup(), retry_failed=True) as store:
        assert list(store.records()) == ["L00S000"]
        store.add(_rec(1))
    with RunStore(tmp_path, _setup()) as store:
        assert not store.records()["L00S001"].failed


def test_a_full_disk_is_one_line_and_keeps_the_earlier_records(tmp_path, monkeypatch):
    store = RunStore(tmp_path, _setup())
    store.add(_rec(0))

    class FullDisk:
        def __init__(self, db):
            self._db = db

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def execute(self, *args):
            raise sqlite3.OperationalError("database or disk is full")

    real = store._db
    store._db = FullDisk(real)
    with pytest.raises(RunFolderError, match="could not save hypothesis L00S001 .*disk is full"):
        store.add(_rec(1))
    store._db = real
    store.close()
    with RunStore(tmp_path, _setup()) as again:
        assert list(again.records()) == ["L00S000"]


def test_corrupt_files_are_one_line(tmp_path):
    (tmp_path / DATABASE).write_bytes(b"this is not a database" * 100)
    with pytest.raises(RunFolderError, match="is damaged") as err:
        RunStore(tmp_path, _setup())
    assert "\n" not in str(err.value)
    legacy = tmp_path / "legacy"
    legacy.mkdir()
    (legacy / "hypotheses.jsonl").write_text(json.dumps(_rec(0).to_json()) + "\n")
    (legacy / RUN_SETUP).write_text("{ not json")
    with pytest.raises(RunFolderError, match="is not readable"):
        RunStore(legacy, _setup())


def test_a_clean_finish_leaves_no_pid_to_take_over_from(tmp_path, caplog):
    """A run that closed its store cleanly is not a dead run: the next one on the folder
    starts without a takeover warning, and a concurrent one is still refused."""
    from drake_holegrasp.runs.store import LOCK

    with RunStore(tmp_path, _setup()) as store:
        store.add(_rec(0))
        assert (tmp_path / LOCK).read_text().split()[0] == str(os.getpid())
    assert (tmp_path / LOCK).read_text() == ""
    with caplog.at_level(logging.WARNING), RunStore(tmp_path, _setup()) as store:
        assert list(store.records()) == ["L00S000"]
        with pytest.raises(RunFolderError, match="in use by PID"):
            RunStore(tmp_path, _setup())
    assert "taking the folder over" not in caplog.text


def test_a_legacy_log_with_a_cut_line_imports_the_complete_records(tmp_path, caplog):
    lines = [json.dumps(_rec(k).to_json()) for k in range(3)]
    (tmp_path / "hypotheses.jsonl").write_text("\n".join(lines[:2]) + "\n" + lines[2][:25])
    (tmp_path / RUN_SETUP).write_text(json.dumps(_setup()))
    with caplog.at_level(logging.WARNING), RunStore(tmp_path, _setup()) as store:
        assert list(store.records()) == ["L00S000", "L00S001"]
    assert "1 unreadable (line" in caplog.text


def _keys_and_results(folder):
    keep = ("key", "accepted", "reason", "linking", "windings", "controller_iterations")
    with sqlite3.connect(folder / DATABASE) as db:
        rows = [json.loads(t) for (t,) in db.execute("SELECT json FROM records ORDER BY key")]
    return [{k: r.get(k) for k in keep} for r in rows]


def _hypotheses_cmd(out):
    return [sys.executable, "-m", "drake_holegrasp.cli", "hypotheses", "torus", "--out",
            str(out), "--max-hypotheses", "4", "--workers", "1", "--record-best", "0",
            "--max-time", "3", "--no-grasp-search", "--no-force-closure"]


def test_kill_9_at_random_instants_then_rerun_gives_every_record_once(tmp_path):
    """The fast version of the fault-injection run (benchmarks/kill_resume.py runs 50 kills
    of a 20-hypothesis run): three kills at seeded instants of a 4-hypothesis run."""
    reference = tmp_path / "reference"
    subprocess.run(_hypotheses_cmd(reference), check=True, capture_output=True)
    expected = _keys_and_results(reference)
    assert len(expected) == 4
    rng = np.random.default_rng(0)
    out = tmp_path / "killed"
    for delay in rng.uniform(2.0, 9.0, 3):
        proc = subprocess.Popen(_hypotheses_cmd(out), stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        time.sleep(delay)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    subprocess.run(_hypotheses_cmd(out), check=True, capture_output=True)
    assert _keys_and_results(out) == expected


def test_a_resumed_run_with_another_escape_radius_is_refused(tmp_path):
    """The physics tests' settings are part of a run's set-up: a folder run with one escape
    radius refuses a rerun with another instead of mixing the two."""
    from drake_holegrasp.evaluation.protocols import ValidationParams
    from drake_holegrasp.procedure1 import Procedure1Config

    def setup(config):
        cloud = np.zeros((4, 3))
        return run_setup(config.grasp.to_json(), config.test.cage, None, cloud, vertices=cloud,
                         faces=np.zeros((1, 3), int), procedure=config.procedure_settings())

    first = Procedure1Config()
    with RunStore(tmp_path, setup(first)) as store:
        store.add(HypothesisRecord("L00S000", 0, 0, False, reason="test"))
    other = override(Procedure1Config(), validation=ValidationParams(escape_radius=0.2))
    with pytest.raises(RunFolderError, match="escape_radius: 0.15 -> 0.2"):
        RunStore(tmp_path, setup(other))


def test_a_folder_recorded_before_the_settings_had_groups_resumes_and_compares(tmp_path):
    """A run set-up stored flat (``max_edge`` beside ``controller``, as folders from before
    the groups hold it) is read in today's form: the same settings resume, another value of
    a setting that moved into a group is still refused, by its path."""
    from dataclasses import asdict, fields

    from drake_holegrasp.config import GraspConfig

    def flat(config: GraspConfig) -> dict:
        doc = {}
        for f in fields(config):
            value = getattr(config, f.name)
            doc.update(asdict(value) if f.metadata.get("group") else {f.name: value})
        return json.loads(json.dumps(doc, default=asdict))

    def setup(grasp: dict) -> dict:
        return run_setup(grasp, False, None, np.zeros((3, 3)), vertices=np.zeros((3, 3)),
                         faces=np.zeros((1, 3), dtype=int))

    config = GraspConfig()
    assert "max_edge" in flat(config) and "loops" not in flat(config)
    with RunStore(tmp_path, setup(flat(config))) as store:
        store.add(_rec(0))
    with RunStore(tmp_path, setup(config.to_json())) as store:  # today's form: resumes
        assert list(store.records()) == ["L00S000"]
    with pytest.raises(RunFolderError, match=r"grasp\.loops\.max_edge: spacing -> 0\.03"):
        RunStore(tmp_path, setup(override(config, max_edge=0.03).to_json()))
    # A setting added since is not compared (the approach search only plans loops that had
    # no task, so the folder's records are a fresh run's): a folder from before it resumes.
    older = {k: v for k, v in flat(config).items() if k != "approach_search"}
    with RunStore(tmp_path / "older", setup(older)) as store:
        store.add(_rec(0))
    with RunStore(tmp_path / "older", setup(config.to_json())) as store:
        assert list(store.records()) == ["L00S000"]
