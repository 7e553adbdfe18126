"""A run folder as a small database: crash-safe records, one writer at a time.

Procedure 1 writes each finished hypothesis as it comes. Those records must survive a crash at
any instant (SIGKILL, power loss, a full disk) and must never mix two runs. So a folder holds:

- ``run.sqlite``: the set-up (one row) and the records (one row per hypothesis key), in
  SQLite's WAL mode with full syncs, one transaction per record. A crash loses at most the
  record being written; SQLite rolls a torn transaction back on the next open.
- ``run.lock``: held with ``flock`` while a run writes, and naming its process. A second run on
  the folder is refused in one line; the kernel drops the lock of a process that died, and the
  next run takes the folder over with a warning.
- ``hypotheses.jsonl`` and ``run_setup.json``: exports for people and scripts, each replaced
  atomically when the run ends (and read once, to import a folder from before the database).

The set-up check and the first write are one transaction: the set-up is compared and stored
while the database is locked against any other connection.
"""

from __future__ import annotations

import json
import logging
import os
import socket
import sqlite3
import time
from collections.abc import Callable, Collection
from pathlib import Path

from ..errors import RunFolderError
from ..evaluation.loop_record import LoopRecord
from ..evaluation.records import HypothesisRecord
from ..objects.cache import write_atomically
from ..provenance import provenance_differences
from .folder import upgrade_setup

log = logging.getLogger(__name__)

DATABASE = "run.sqlite"
LOCK = "run.lock"
RUN_SETUP = "run_setup.json"
RECORDS = "hypotheses.jsonl"


def setup_differences(old: dict, new: dict, prefix: str = "") -> list[str]:
    """The settings that differ between two run set-ups, as ``name: old -> new``.

    Only settings both record are compared: one added to the package since the old run
    defaults to what the package did before it existed, except the loop set's digest, which
    a folder from before it was recorded cannot show to be the same (its records are keyed by
    loop index). The versions that made a run are not settings (see :class:`RunStore`)."""
    out = []
    if prefix == "" and "loops_sha1" in new and "loops_sha1" not in old:
        out.append("loops_sha1: not recorded -> " + new["loops_sha1"][:12])
    return out + [f"{name}: {a} -> {b}" for name, a, b in changed_settings(old, new, prefix)]


def changed_settings(old: dict, new: dict, prefix: str = "") -> list[tuple[str, object, object]]:
    """(dotted name, old value, new value) of every setting both nested documents record
    and that differs, in name order (the versions that made a run are not settings)."""
    out = []
    for key in sorted((set(old) & set(new)) - {"provenance", "earlier_provenance"}):
        a, b = old.get(key), new.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            out += changed_settings(a, b, f"{prefix}{key}.")
        elif a != b:
            out.append((f"{prefix}{key}", a, b))
    return out


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class RunStore:
    """The records of one run folder. Use as a context manager; see the module docstring.

    Args:
        folder: the run folder (created if needed).
        setup: what the records depend on (``run_folder.run_setup``).
        retry_failed: forget the failed records (timeout, worker died, error), so that the
            run computes them again.
        keys: the keys a ``hypotheses.jsonl`` imported without its database may hold: a
            collection (the plan's), or a test of a key; None: any.

    Raises:
        RunFolderError: the folder is in use by another run, was run with another set-up, or
            holds an unreadable database or set-up file.
    """

    def __init__(self, folder: str | Path, setup: dict, retry_failed: bool = False, *,
                 keys: Collection[str] | Callable[[str], bool] | None = None):
        self.folder = Path(folder)
        if keys is None or callable(keys):
            self._belongs = keys
        else:
            planned = set(keys)
            self._belongs = planned.__contains__
        self.folder.mkdir(parents=True, exist_ok=True)
        self._lock_fd = self._take_lock()
        try:
            self._db = self._open_database()
            self.setup = self._claim(setup)
            if retry_failed:
                with self._db:
                    gone = self._db.execute("DELETE FROM records WHERE failed = 1").rowcount
                if gone:
                    log.info("%s: %d failed hypotheses will be run again", self.folder, gone)
        except BaseException:
            self._release_lock()
            raise

    # -- the lock ------------------------------------------------------------------
    def _take_lock(self) -> int:
        import fcntl

        path = self.folder / LOCK
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 4096, 0).decode(errors="replace").split()
            os.close(fd)
            who = (f"PID {holder[0]} on {holder[2]} since {holder[1]}" if len(holder) >= 3
                   else "another process")
            raise RunFolderError(f"{self.folder} is in use by {who}: wait for that run to "
                                 "finish, or use another --out") from None
        previous = os.pread(fd, 4096, 0).decode(errors="replace").split()
        if previous and previous[0].isdigit() and len(previous) >= 3 \
                and previous[2] == socket.gethostname() and not _pid_alive(int(previous[0])):
            log.warning("%s: taking the folder over from PID %s (started %s), which is no "
                        "longer running", self.folder, previous[0], previous[1])
        stamp = time.strftime("%Y-%m-%dT%H:%M:%S")
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()} {stamp} {socket.gethostname()}\n".encode(), 0)
        return fd

    def _release_lock(self) -> None:
        if self._lock_fd is not None:
            # A run that closes the store cleanly leaves no PID behind, so the next run does
            # not take the folder over from it with a warning. The file stays: removing it
            # would let two runs lock two different files.
            os.ftruncate(self._lock_fd, 0)
            os.close(self._lock_fd)  # closing drops the flock
            self._lock_fd = None

    # -- the database ----------------------------------------------------------------
    def _open_database(self) -> sqlite3.Connection:
        path = self.folder / DATABASE
        db = None
        try:
            db = sqlite3.connect(path, isolation_level=None, timeout=30)
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=FULL")
            db.execute("CREATE TABLE IF NOT EXISTS setup (id INTEGER PRIMARY KEY CHECK (id = 1),"
                       " json TEXT NOT NULL)")
            db.execute("CREATE TABLE IF NOT EXISTS records (key TEXT PRIMARY KEY, "
                       "json TEXT NOT NULL, failed INTEGER NOT NULL)")
            damage = [row[0] for row in db.execute("PRAGMA integrity_check(5)")]
        except sqlite3.DatabaseError as exc:
            damage = [str(exc)]
        if damage != ["ok"]:
            if db is not None:
                db.close()
            raise RunFolderError(
                f"{path} is damaged ({'; '.join(_lines(damage)[:2])}): move it out of the "
                "folder and "
                f"rerun; the records are then read again from {RECORDS}, as the last run "
                "that ended wrote them") from None
        return db

    def _claim(self, setup: dict) -> dict:
        """Compare ``setup`` with the folder's and store it, in one transaction."""
        db = self._db
        db.execute("BEGIN IMMEDIATE")
        try:
            row = db.execute("SELECT json FROM setup WHERE id = 1").fetchone()
            old = json.loads(row[0]) if row else self._legacy_setup()
            if old is not None:
                setup = self._compare(old, setup, legacy=row is None)
            db.execute("INSERT OR REPLACE INTO setup (id, json) VALUES (1, ?)",
                       (json.dumps(setup),))
            if row is None:
                self._import_legacy_records()
            db.execute("COMMIT")
        except BaseException:
            db.execute("ROLLBACK")
            raise
        return setup

    def _compare(self, old: dict, setup: dict, legacy: bool) -> dict:
        diff = setup_differences(upgrade_setup(old), upgrade_setup(setup))
        has_records = bool(self._db.execute("SELECT 1 FROM records LIMIT 1").fetchone()) or \
            legacy
        if diff and has_records:
            shown = "; ".join(diff[:4]) + ("; ..." if len(diff) > 4 else "")
            raise RunFolderError(
                f"{self.folder} holds hypotheses run with another set-up ({shown}); resuming "
                f"would mix the two. Use another --out, or move {DATABASE}, {RECORDS} and "
                f"{RUN_SETUP} out of it to start this folder again.")
        versions = provenance_differences(old.get("provenance"), setup["provenance"])
        if has_records and versions:
            log.warning("%s: resuming records made with other versions (%s)", self.folder,
                        "; ".join(versions))
            earlier = old.get("earlier_provenance", []) + [old.get("provenance")]
            setup = {**setup, "earlier_provenance": earlier}
        return setup

    def _legacy_setup(self) -> dict | None:
        """The ``run_setup.json`` of a folder from before the database, if any."""
        path = self.folder / RUN_SETUP
        if not (self.folder / RECORDS).exists():
            return None
        if not path.exists():
            log.warning("%s has no %s (an older run): resuming without checking that its "
                        "set-up is this one", self.folder, RUN_SETUP)
            return None
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise RunFolderError(f"{path} is not readable ({exc}); delete it and "
                                 f"{self.folder / RECORDS} to start this folder again") from None

    def _import_legacy_records(self) -> None:
        """Read ``hypotheses.jsonl`` into a new database (a folder from before it, or one
        whose database was moved away), verifying each line: a record it can read, with
        possible values, of a key of this run (``keys``: the plan's keys, or whether a key
        is one the run makes), once. What is refused is
        counted in one warning and run again."""
        path = self.folder / RECORDS
        if not path.exists():
            return
        refused: dict[str, list[str]] = {}
        seen: set[str] = set()
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if not line.strip():
                continue
            kind, detail = None, ""
            try:
                doc = json.loads(line)
                rec = HypothesisRecord.from_json(doc)
            except (ValueError, KeyError, TypeError, AttributeError):
                kind = "unreadable"  # a line cut short by a crash, say
            else:
                problems = rec.problems()
                if problems:
                    kind, detail = "impossible", f": {problems[0]}"
                elif self._belongs is not None and not self._belongs(rec.key):
                    kind, detail = "not of this run's plan", f": {rec.key}"
                elif rec.key in seen:
                    kind, detail = "a second record of one key", f": {rec.key}"
            if kind is not None:
                refused.setdefault(kind, []).append(f"line {number}{detail}")
                continue
            seen.add(rec.key)
            self._db.execute("INSERT INTO records (key, json, failed) VALUES (?, ?, ?)",
                             (rec.key, json.dumps(doc), int(rec.failed)))
        if refused:
            total = sum(map(len, refused.values()))
            what = "; ".join(f"{len(v)} {k} ({', '.join(v[:3])}{', ...' if len(v) > 3 else ''})"
                             for k, v in refused.items())
            log.warning("%s: %d of %d line(s) of %s refused, those hypotheses run again: %s",
                        self.folder, total, total + len(seen), RECORDS, what)

    # -- records ---------------------------------------------------------------------
    def _documents(self) -> dict[str, dict]:
        rows = self._db.execute("SELECT key, json FROM records ORDER BY key").fetchall()
        return {key: json.loads(text) for key, text in rows}

    def records(self) -> dict[str, HypothesisRecord]:
        """Every stored record, by key."""
        return {key: HypothesisRecord.from_json(doc) for key, doc in self._documents().items()}

    def add(self, record: HypothesisRecord) -> None:
        """Store one record durably (its own transaction), replacing one of the same key.

        Raises:
            RunFolderError: the record could not be written (a full disk, say); the ones
                before it are safe and a rerun resumes after them.
        """
        text = json.dumps(record.to_json(), allow_nan=False)
        try:
            with self._db:
                self._db.execute("INSERT OR REPLACE INTO records (key, json, failed) "
                                 "VALUES (?, ?, ?)", (record.key, text, int(record.failed)))
        except sqlite3.OperationalError as exc:
            raise RunFolderError(f"{self.folder}: could not save hypothesis {record.key} "
                                 f"({exc}); the records before it are kept, rerun to resume")\
                from None

    def export(self) -> None:
        """Replace ``hypotheses.jsonl`` and ``run_setup.json`` with the database's contents."""
        lines = "".join(json.dumps(r, allow_nan=False) + "\n"
                        for r in self._documents().values())
        write_atomically(self.folder / RECORDS, lines)
        write_atomically(self.folder / RUN_SETUP, json.dumps(self.setup, indent=1))

    def close(self) -> None:
        if getattr(self, "_db", None) is not None:
            self._db.close()
            self._db = None
        self._release_lock()

    def __enter__(self) -> RunStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _lines(rows: list[str]) -> list[str]:
    """SQLite's integrity report as lines (one row may hold several)."""
    return [line.strip() for row in rows for line in str(row).splitlines() if line.strip()]


def read_records(path: str | Path) -> list[HypothesisRecord]:
    """The records of a run's exported file: ``hypotheses.json`` (its ``hypotheses``) or
    ``hypotheses.jsonl`` (a record a line), typed."""
    path = Path(path)
    text = path.read_text()
    if path.suffix == ".jsonl":
        return [HypothesisRecord.from_json(json.loads(line)) for line in text.splitlines()
                if line.strip()]
    return records_of(json.loads(text))


def records_of(run: dict) -> list[HypothesisRecord]:
    """The typed records of a run's ``hypotheses.json`` document, already read (for a reader
    that wants its loops and timings too)."""
    return [HypothesisRecord.from_json(d) for d in run["hypotheses"]]


def loops_of(run: dict) -> list[LoopRecord]:
    """The typed loops of a run's ``hypotheses.json`` document."""
    return [LoopRecord.from_json(d) for d in run["loops"]]
