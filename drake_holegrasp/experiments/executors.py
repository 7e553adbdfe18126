"""Where hypotheses run: one small interface and three engines.

- ``SerialExecutor``: in this process (exceptions are isolated; hangs and crashes are not).
- ``ProcessExecutor``: a pool of spawned processes (pebble), each task isolated: an
  exception, a wall-time limit or a dead worker process fails that task alone, and
  the pool replaces the worker.
- ``DaskExecutor``: a Dask ``distributed`` cluster, an existing one (``address``) or a
  ``LocalCluster`` it starts. Each worker keeps the last object's set-up (the
  diagram) in a worker-local cache keyed by the object's hash.

``run`` yields ``(task, outcome)`` as tasks finish, in any order (callers sort by
key); an outcome is the task's result or a :class:`TaskFailure`.
"""

from __future__ import annotations

import hashlib
import logging
import multiprocessing
import pickle
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures import as_completed
from dataclasses import dataclass
from typing import Any, Protocol

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TaskFailure:
    """Why a task produced no result.

    Attributes:
        kind: ``"error"`` (it raised), ``"timeout"`` (it ran past the limit) or
            ``"worker died"`` (its process ended, e.g. a segfault or SIGKILL).
        message: what happened, for the record.
    """

    kind: str
    message: str

    @property
    def reason(self) -> str:
        return f"{self.kind}: {self.message}"


class Executor(Protocol):
    def run(self, fn: Callable[[Any], Any], tasks: Iterable[Any],
            initializer: Callable[..., None] | None = None, initargs: tuple = (),
            timeout: float | None = None) -> Iterator[tuple[Any, Any]]:
        """Apply ``fn`` to each task (after ``initializer(*initargs)`` in each worker);
        yield (task, result or TaskFailure) as each finishes. ``timeout``: wall-time
        limit per task (s)."""


def _error(exc: BaseException) -> TaskFailure:
    return TaskFailure("error", f"{type(exc).__name__}: {exc}")


class SerialExecutor:
    """Runs tasks one after another in this process. Exceptions fail their task alone;
    a hang or a crash is not isolated, so ``timeout`` is refused."""

    def close(self) -> None:
        pass

    def run(self, fn, tasks, initializer=None, initargs=(), timeout=None):
        if timeout is not None:
            raise ValueError("the serial engine cannot enforce a timeout; use 2 or more "
                             "workers or the dask engine")
        if initializer is not None:
            initializer(*initargs)
        for task in tasks:
            try:
                outcome = fn(task)
            except Exception as exc:  # noqa: BLE001  (isolated and recorded, not hidden)
                log.warning("task %s failed: %s", task, traceback.format_exc())
                outcome = _error(exc)
            yield task, outcome


class ProcessExecutor:
    """Runs tasks on a pool of spawned worker processes (Drake is not fork-safe).

    The pool lives until :meth:`close`, across runs (a batch's objects): each worker
    sets an object up once, in a cache keyed by the object's hash, so a new object
    costs no new processes.

    Args:
        workers: number of processes.
    """

    def __init__(self, workers: int = 2):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        self._pool = None

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool.join()
            self._pool = None

    def run(self, fn, tasks, initializer=None, initargs=(), timeout=None):
        from pebble import ProcessExpired, ProcessPool

        if self._pool is None:
            self._pool = ProcessPool(self.workers, context=multiprocessing.get_context("spawn"))
        key = _object_key(initargs)
        futures = {self._pool.schedule(_call_with_setup,
                                       args=(fn, initializer, key, initargs, t),
                                       timeout=timeout): t for t in tasks}
        for future in as_completed(futures):
            task = futures[future]
            try:
                yield task, future.result()
            except FutureTimeout:
                yield task, TaskFailure("timeout", f"ran longer than {timeout:g} s")
            except ProcessExpired as exc:
                yield task, TaskFailure("worker died", f"exit code {exc.exitcode}")
            except Exception as exc:  # noqa: BLE001
                yield task, _error(exc)


def _object_key(initargs) -> str:
    return hashlib.sha1(pickle.dumps(initargs)).hexdigest()


_WORKER_OBJECT: dict = {}


def _call_with_setup(fn, initializer, object_key: str, initargs, task):
    """In a worker: set the object up once per worker (a cache keyed by its hash), then
    run the task."""
    if initializer is not None and _WORKER_OBJECT.get("key") != object_key:
        initializer(*initargs)
        _WORKER_OBJECT["key"] = object_key
    return fn(task)


# -- Dask --------------------------------------------------------------------------
class DaskExecutor:
    """Runs tasks on a Dask ``distributed`` cluster.

    At most one task per worker thread is in flight, so a task's wall time is counted
    from its submission; a task past ``timeout`` is recorded as failed and its worker
    restarted (the nanny brings it back). A task whose worker dies fails with
    ``KilledWorker`` (a ``LocalCluster`` started here allows no retries; an existing
    scheduler retries as its ``distributed.scheduler.allowed-failures`` says).

    Args:
        address: an existing scheduler (e.g. ``tcp://host:8786``); None starts a
            ``LocalCluster`` of ``workers`` single-threaded processes.
        workers: processes of the local cluster.
    """

    def __init__(self, address: str | None = None, workers: int = 2):
        import dask
        from distributed import Client, LocalCluster

        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self._cluster = None
        if address is None:
            with dask.config.set({"distributed.scheduler.allowed-failures": 0,
                                  "distributed.worker.daemon": False}):
                self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                             processes=True, dashboard_address=None)
            self.client = Client(self._cluster)
        else:
            try:
                self.client = Client(address, timeout=20)
            except OSError as exc:
                raise ConnectionError(f"cannot reach the Dask scheduler at {address}: {exc}; "
                                      "start one with `dask scheduler`") from None

    def close(self) -> None:
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()

    def _slots(self) -> int:
        info = self.client.scheduler_info()["workers"]
        return max(1, sum(w.get("nthreads", 1) for w in info.values()))

    def run(self, fn, tasks, initializer=None, initargs=(), timeout=None):
        from distributed import wait

        key = _object_key(initargs)
        # Fresh keys: content-hashed ones would collide with the last object's, released
        # as this one is scattered (a shared config is the same value for every object).
        shared = (self.client.scatter(initargs, broadcast=True, hash=False) if initargs
                  else initargs)
        queue = list(tasks)
        running: dict = {}  # future -> (task, submitted at)
        while queue or running:
            # Asked at every poll, so fewer tasks go out while a restarted or killed worker
            # is away (asked once per run, the fault test lost the scattered data).
            while queue and len(running) < self._slots():
                task = queue.pop(0)
                future = self.client.submit(_call_with_setup, fn, initializer, key, shared, task,
                                            pure=False)
                running[future] = (task, time.monotonic())
            try:
                done = wait(list(running), timeout=0.5, return_when="FIRST_COMPLETED").done
            except TimeoutError:  # none finished within the poll
                done = set()
            for future in done:
                task, _ = running.pop(future)
                yield task, self._outcome(future)
            if timeout is not None:
                yield from self._expire(running, timeout)

    def _outcome(self, future):
        from distributed import KilledWorker

        try:
            return future.result()
        except KilledWorker as exc:
            return TaskFailure("worker died", str(exc))
        except Exception as exc:  # noqa: BLE001
            return _error(exc)

    def _expire(self, running: dict, timeout: float):
        now = time.monotonic()
        late = [f for f, (_, t0) in running.items() if now - t0 > timeout]
        if not late:
            return
        processing = self.client.processing()
        keys = {f.key for f in late}
        hung = [w for w, ks in processing.items() if keys & set(ks)]
        for future in late:
            task, _ = running.pop(future)
            future.cancel()
            yield task, TaskFailure("timeout", f"ran longer than {timeout:g} s")
        if hung:
            self.client.restart_workers(hung)


def make_executor(workers: int, engine: str = "local", address: str | None = None):
    """The engine for ``workers`` processes: ``"local"`` (serial for 1, else a process
    pool) or ``"dask"`` (a LocalCluster of ``workers``, or the cluster at ``address``)."""
    if engine == "dask":
        return DaskExecutor(address, workers)
    if engine != "local":
        raise ValueError(f"unknown engine {engine!r}; choose local or dask")
    return SerialExecutor() if workers <= 1 else ProcessExecutor(workers)
