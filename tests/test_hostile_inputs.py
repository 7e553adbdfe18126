"""Fault injection beyond one bad option (issue 41): signals at any moment, damaged and
hand-edited run folders, advice that is followed, warnings where what the user said is kept.
The one-line refusals of bad values are in test_bad_options.py's CASES."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from drake_holegrasp.errors import RunFolderError
from drake_holegrasp.evaluation.records import MAX_LINKING, HypothesisRecord
from drake_holegrasp.runs.folder import run_setup
from drake_holegrasp.runs.store import DATABASE, RECORDS, RUN_SETUP, RunStore

HOLEGRASP = Path(sys.executable).with_name("holegrasp")


def _setup(max_time=25.0):
    return run_setup({"max_time": max_time}, False, None, np.zeros((3, 3)),
                     vertices=np.zeros((3, 3)), faces=np.zeros((1, 3), dtype=int))


def _rec(k: int, linking: float = 1.0) -> HypothesisRecord:
    return HypothesisRecord(f"L00S{k:03d}", 0, k, True, max_linking=linking,
                            linking=[linking, 0.5])


def _group_processes(pgid: int) -> list[str]:
    found = subprocess.run(["pgrep", "-g", str(pgid)], capture_output=True, text=True)
    return found.stdout.split()


def _as_in_a_terminal() -> None:
    """A command started from a terminal has Ctrl-C's default; one started in the background
    (CI, ``&``) inherits it ignored, and Python then ignores Ctrl-C too."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


#: A run of eight hypotheses on two workers, each the controller's grasp alone (the signal
#: handling is the same for every finish; the grasp's own is the quickest to wait through).
RUN = ("hypotheses", "torus", "--workers", "2", "--max-hypotheses", "8", "--record-best", "0",
       "--finish", "controller", "--no-score", "--no-grasp-search", "--no-force-closure")


def _start(out: Path) -> subprocess.Popen:
    return subprocess.Popen([str(HOLEGRASP), *RUN, "--out", str(out)],
                            start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, preexec_fn=_as_in_a_terminal)


def _wait_for_records(out: Path, proc: subprocess.Popen, timeout: float = 120.0) -> int:
    """Wait until the run has stored a record; returns how many."""
    import sqlite3

    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        if (out / DATABASE).exists():
            try:
                with sqlite3.connect(out / DATABASE, timeout=1) as db:
                    n = db.execute("SELECT COUNT(*) FROM records").fetchone()[0]
            except sqlite3.Error:
                n = 0
            if n:
                return n
        time.sleep(0.2)
    pytest.fail(f"no record stored within {timeout:g} s (exit {proc.poll()})")


@pytest.mark.parametrize("signum, to_group, code", [(signal.SIGTERM, False, 143),
                                                    (signal.SIGINT, True, 130)],
                         ids=["SIGTERM to the command", "Ctrl-C to its process group"])
def test_a_signal_mid_run_stops_the_workers_and_keeps_what_finished(tmp_path, signum,
                                                                    to_group, code):
    """SIGTERM (to the command alone) and Ctrl-C (to the whole process group, as a terminal
    sends it) while two workers simulate: one line, the exit code of the signal, no process
    of the group left, the finished hypotheses kept, and a rerun completes each key once."""
    out = tmp_path / "run"
    proc = _start(out)
    _wait_for_records(out, proc)
    sent = time.monotonic()
    (os.killpg if to_group else os.kill)(proc.pid, signum)
    assert proc.wait(timeout=20) == code
    print(f"stopped {time.monotonic() - sent:.2f} s after the signal")
    err = proc.stderr.read()
    assert "Traceback" not in err and "finished hypotheses are kept" in err
    time.sleep(0.5)
    assert _group_processes(proc.pid) == []
    kept = _stored_keys(out)
    assert kept
    again = subprocess.run([str(HOLEGRASP), *RUN, "--out", str(out)], capture_output=True,
                           text=True)
    assert again.returncode == 0, again.stderr
    lines = (out / RECORDS).read_text().splitlines()
    keys = [json.loads(line)["key"] for line in lines]
    assert len(keys) == len(set(keys)) >= len(kept)


def _stored_keys(folder: Path) -> list[str]:
    import sqlite3

    with sqlite3.connect(folder / DATABASE) as db:
        return [row[0] for row in db.execute("SELECT key FROM records")]


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_the_imports_is_one_line(signum, code):
    """The console script's imports take most of a second; a signal in them ends the
    command at once, without a traceback (libraries' optional imports would swallow an
    exception raised there)."""
    results = []
    # The delays count from when a bare interpreter is up on this machine now (a loaded
    # machine, e.g. the suite on both cores, takes longer): a signal before that lands in
    # CPython's own start-up, before any of the package runs.
    t0 = time.perf_counter()
    subprocess.run([str(HOLEGRASP.parent / "python"), "-c", "pass"], check=True)
    start_up = time.perf_counter() - t0
    for delay in (start_up + 0.05, start_up + 0.2, start_up + 0.4):
        proc = subprocess.Popen([str(HOLEGRASP), "loops", "double_torus"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                preexec_fn=_as_in_a_terminal)
        time.sleep(delay)
        proc.send_signal(signum)
        rc = proc.wait(timeout=30)
        err = proc.stderr.read()
        results.append(rc)
        assert "Traceback" not in err, err
        assert rc in (code, 0), (delay, rc, err)  # 0: it finished before the signal
    assert code in results


def test_a_damaged_database_is_refused_and_the_advice_recovers_the_records(tmp_path):
    with RunStore(tmp_path, _setup()) as store:
        for k in range(200):
            store.add(_rec(k))
        store.export()
    size = (tmp_path / DATABASE).stat().st_size
    with open(tmp_path / DATABASE, "r+b") as fh:  # a page in the middle overwritten
        fh.seek(size // 2)
        fh.write(np.random.default_rng(0).bytes(4096))
    with pytest.raises(RunFolderError, match="is damaged") as err:
        RunStore(tmp_path, _setup())
    assert "\n" not in str(err.value) and "move it out" in str(err.value)
    (tmp_path / DATABASE).rename(tmp_path / "damaged.sqlite")  # as the message says
    with RunStore(tmp_path, _setup()) as store:
        assert len(store.records()) == 200


def test_a_hand_edited_export_is_verified_on_import(tmp_path, caplog):
    """Lines of hypotheses.jsonl read into a new database: impossible values, keys not of the
    plan, a second record of a key and broken lines are refused and counted; the rest kept."""
    good = [_rec(k) for k in range(4)]
    lines = [json.dumps(r.to_json()) for r in good]
    lines.append(json.dumps(_rec(5, linking=9.99).to_json()))  # beyond any hand
    lines.append(json.dumps(_rec(6, linking=float("nan")).to_json()))  # json's NaN
    lines.append(json.dumps(_rec(77).to_json()))  # not a key of the plan
    lines.append(json.dumps(_rec(1, linking=1.5).to_json()))  # key L00S001 again
    lines.append(json.dumps({**_rec(7).to_json(), "key": "L03S007"}))  # key not its target
    lines.append('{"key": "L00S008", "loop": 0, "segm')  # cut short
    (tmp_path / RECORDS).write_text("\n".join(lines) + "\n")
    (tmp_path / RUN_SETUP).write_text(json.dumps(_setup()))
    plan = [f"L00S{k:03d}" for k in range(10)]
    with caplog.at_level(logging.WARNING), RunStore(tmp_path, _setup(), keys=plan) as store:
        kept = store.records()
    assert sorted(kept) == [r.key for r in good]
    assert kept["L00S001"].max_linking == 1.0  # the first of the two
    warning = [r.getMessage() for r in caplog.records if RECORDS in r.getMessage()]
    assert len(warning) == 1 and "6 of 10 line(s)" in warning[0], warning
    for what in ("impossible", "not of this run's plan", "a second record", "unreadable"):
        assert what in warning[0]


def test_an_export_keeps_the_search_variants_and_the_grip_of_its_plans_segments(tmp_path,
                                                                                caplog):
    """A run's folder holds more than its plan: the grasp search's variants of its segments
    and the force-closure grip. Imported from hypotheses.jsonl alone (a committed results
    folder), they are kept, so that a rerun rebuilds its report without simulating them; a
    variant of a segment the plan does not have is still refused."""
    from drake_holegrasp.evaluation.records import FORCE_CLOSURE, FORCE_CLOSURE_KEY
    from drake_holegrasp.procedure1.search import run_keys

    plan = ["L00S000", "L00S001A090"]  # the second planned from a turned approach
    made = [HypothesisRecord(key, 0, int(key[4:7]), True, max_linking=1.0, linking=[1.0, 0.5])
            for key in ("L00S000", "L00S001A090", "L00S000A000R", "L00S001A270P090")]
    grip = HypothesisRecord(FORCE_CLOSURE_KEY, None, None, True, max_linking=0.0,
                            kind=FORCE_CLOSURE)
    stranger = HypothesisRecord("L00S002A000R", 0, 2, True, max_linking=1.0,
                                linking=[1.0, 0.5])
    lines = [json.dumps(r.to_json()) for r in (*made, grip, stranger)]
    (tmp_path / RECORDS).write_text("\n".join(lines) + "\n")
    (tmp_path / RUN_SETUP).write_text(json.dumps(_setup()))
    belongs = run_keys(plan)
    assert not belongs("L00S001") and not belongs("L01S000A000R") and not belongs("XX")
    with caplog.at_level(logging.WARNING), RunStore(tmp_path, _setup(), keys=belongs) as store:
        kept = store.records()
    assert sorted(kept) == sorted([r.key for r in made] + [FORCE_CLOSURE_KEY])
    (warning,) = [r.getMessage() for r in caplog.records if RECORDS in r.getMessage()]
    assert "1 of 6 line(s)" in warning and "L00S002A000R" in warning


def test_records_procedure1_writes_have_no_problems():
    """The import's checks refuse nothing a run writes: every committed record passes."""
    root = Path(__file__).resolve().parent.parent / "results"
    checked = 0
    for path in sorted(root.rglob(RECORDS)):
        for line in path.read_text().splitlines():
            rec = HypothesisRecord.from_json(json.loads(line))
            assert rec.problems() == [], (path, rec.key, rec.problems())
            if rec.max_linking is not None:
                assert abs(rec.max_linking) < MAX_LINKING
            checked += 1
    assert checked > 1000


def test_the_set_up_refusal_advice_starts_the_folder_again(tmp_path):
    with RunStore(tmp_path, _setup(25.0)) as store:
        store.add(_rec(0))
        store.export()
    with pytest.raises(RunFolderError, match="another set-up") as err:
        RunStore(tmp_path, _setup(9.0))
    moved = tmp_path / "old"
    moved.mkdir()
    for name in (DATABASE, RECORDS, RUN_SETUP):  # the files the message names
        assert name in str(err.value)
        (tmp_path / name).rename(moved / name)
    with RunStore(tmp_path, _setup(9.0)) as store:
        assert store.records() == {}


def test_implausible_sizes_with_explicit_units_are_kept_with_one_warning(tmp_path, caplog):
    from drake_holegrasp.objects import resolve_input

    cloud = tmp_path / "cup.npy"
    np.save(cloud, np.random.default_rng(0).uniform(0, 0.15, size=(500, 3)))  # metres
    with caplog.at_level(logging.WARNING):
        src = resolve_input(str(cloud), units="mm")
    assert np.ptp(src.points, axis=0).max() < 2e-4
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 1 and "--units" in warnings[0]


def test_a_persistence_threshold_no_loop_reaches_keeps_one_and_says_so(caplog):
    from drake_holegrasp.objects import resolve_input
    from drake_holegrasp.topology.loops import compute_loops

    points = resolve_input("torus").points
    with caplog.at_level(logging.WARNING):
        result = compute_loops(points, min_persistence=1e308)
    assert len(result.loops) == 1
    assert any("no loop reaches min_persistence" in r.getMessage() for r in caplog.records)


def test_grasping_a_loop_procedure1_would_not_try_is_done_as_asked_with_a_warning(caplog):
    from drake_holegrasp.cli import main

    with caplog.at_level(logging.WARNING):
        assert main(["grasp", "cup", "--scale", "0.2", "--max-time", "0.4"]) == 0
    warned = [r.getMessage() for r in caplog.records if "does not try" in r.getMessage()]
    assert len(warned) == 1 and "too short for the hand" in warned[0]
