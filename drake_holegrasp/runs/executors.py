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

import asyncio
import contextlib
import hashlib
import logging
import multiprocessing
import os
import pickle
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures import as_completed
from dataclasses import dataclass
from typing import Any, Protocol

from ..errors import HolegraspError, one_line

log = logging.getLogger(__name__)

#: How long a cancelled close waits for the workers to end (s): Ctrl-C and SIGTERM stop a
#: run within about this.
STOP_TIMEOUT = 1.5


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
            *,
            timeout: float | None = None) -> Iterator[tuple[Any, Any]]:
        """Apply ``fn`` to each task (after ``initializer(*initargs)`` in each worker);
        yield (task, result or TaskFailure) as each finishes. ``timeout``: wall-time
        limit per task (s)."""

    def close(self, *, cancel: bool = False) -> None:
        """Release the workers: after the tasks in flight finish, or (``cancel``, on Ctrl-C
        or SIGTERM) at once, the tasks in flight dropped (a resumed run does them again)."""


@contextlib.contextmanager
def closed_after(executor: Executor):
    """Use ``executor`` and close it afterwards: normally once the tasks in flight finish,
    at once (``close(cancel=True)``) when the body raises (Ctrl-C, SIGTERM, a failure)."""
    try:
        yield executor
    except BaseException:
        executor.close(cancel=True)
        raise
    executor.close()


def _error(exc: BaseException) -> TaskFailure:
    return TaskFailure("error", f"{type(exc).__name__}: {exc}")


class SerialExecutor:
    """Runs tasks one after another in this process. Exceptions fail their task alone;
    a hang or a crash is not isolated, so ``timeout`` is refused."""

    def close(self, *, cancel: bool = False) -> None:
        pass

    def run(self, fn, tasks, initializer=None, initargs=(), *, timeout=None):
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

    The pool lives until ``close()``, across runs (a batch's objects): each worker
    sets an object up once, in a cache keyed by the object's hash, so a new object
    costs no new processes. Every ``objects_per_pool`` objects the pool is started anew:
    pydrake does not free a dropped diagram entirely (about 11 MB an object stays,
    benchmarks/worker_memory.py), so a long batch's workers would grow without it.

    Args:
        workers: number of processes.
        objects_per_pool: objects a pool serves before it is replaced.
    """

    def __init__(self, workers: int = 2, objects_per_pool: int = 5):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        self.objects_per_pool = objects_per_pool
        self._pool = None
        self._objects: list[str] = []  # the objects the current pool has served

    def close(self, *, cancel: bool = False) -> None:
        if self._pool is not None:
            if cancel:
                self._pool.stop()  # terminates the workers and their simulations
                self._pool.join(timeout=STOP_TIMEOUT)
                _stop_resource_tracker()
            else:
                self._pool.close()
                self._pool.join()
            self._pool = None

    def run(self, fn, tasks, initializer=None, initargs=(), *, timeout=None):
        from pebble import ProcessExpired, ProcessPool

        key = _object_key(initargs)
        if key not in self._objects:
            if len(self._objects) >= self.objects_per_pool:
                self.close()  # a fresh pool: the old workers' leftovers go with them
            self._objects.append(key)
        if self._pool is None:
            self._pool = ProcessPool(self.workers, context=multiprocessing.get_context("spawn"))
            self._objects = [key]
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


def _stop_resource_tracker() -> None:
    """End (and reap) multiprocessing's resource tracker, which would otherwise outlive a
    stopped run as a zombie until init reaps it. Private in Python 3.11-3.13, so only if
    it is there; the next pool starts a new one."""
    from multiprocessing import resource_tracker

    stop = getattr(resource_tracker._resource_tracker, "_stop", None)
    if stop is not None:
        try:
            stop()
        except Exception as exc:  # noqa: BLE001  (stopping is a courtesy, never a failure)
            log.debug("resource tracker not stopped: %s", exc)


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
    process ended (the nanny starts a fresh one). Tasks that meet that worker's end, or
    whose scattered set-up went with every worker that held it, are submitted again (up
    to twice), the set-up scattered anew. A task whose worker dies of its own fails with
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
        self._ended: set[str] = set()  # workers ended here for a timeout
        if address is None:
            with dask.config.set({"distributed.scheduler.allowed-failures": 0,
                                  "distributed.worker.daemon": False}):
                self._cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                             processes=True, dashboard_address=None)
            self.client = Client(self._cluster)
        else:
            self.client = _connect(address, CONNECT_TIMEOUT)

    def close(self, *, cancel: bool = False) -> None:
        if cancel:  # a shared scheduler keeps its workers; only this client's tasks go
            self.client.cancel(list(self.client.futures.values()), force=True)
        if cancel:
            self.client.close(timeout=STOP_TIMEOUT)
        else:
            self.client.close()
        if self._cluster is not None:
            self._cluster.close(timeout=STOP_TIMEOUT if cancel else None)

    def _slots(self) -> int:
        info = self.client.scheduler_info()["workers"]
        return max(1, sum(w.get("nthreads", 1) for w in info.values()))

    def run(self, fn, tasks, initializer=None, initargs=(), *, timeout=None):
        key = _object_key(initargs)
        shared = self._scatter(initargs)
        queue = list(tasks)
        running: dict = {}  # future -> (task, submitted at)
        resubmitted: dict = {}
        while queue or running:
            # Scattered again if every worker holding it went (all restarted at once).
            if initargs and any(f.status != "finished" for f in shared):
                shared = self._scatter(initargs)
            # Asked at every poll, so fewer tasks go out while a restarted or killed worker
            # is away (asked once per run, the fault test lost the scattered data).
            while queue and len(running) < self._slots():
                task = queue.pop(0)
                future = self.client.submit(_call_with_setup, fn, initializer, key, shared, task,
                                            pure=False)
                running[future] = (task, time.monotonic())
            for future in _finished(running):
                task, _ = running.pop(future)
                # Cancelled by the scheduler (its set-up was lost with the workers), or on a
                # worker ended for another task's timeout: not the task's fault, so it goes
                # again, up to twice.
                if self._not_its_fault(future) and resubmitted.get(id(task), 0) < 2:
                    resubmitted[id(task)] = resubmitted.get(id(task), 0) + 1
                    queue.insert(0, task)
                    continue
                yield task, self._outcome(future)
            if timeout is not None:
                yield from self._expire(running, timeout)

    def _not_its_fault(self, future) -> bool:
        from distributed import KilledWorker

        if future.status == "cancelled":
            return True
        if future.status != "error":
            return False
        exc = future.exception()
        return (isinstance(exc, KilledWorker)
                and getattr(exc.last_worker, "address", None) in self._ended)

    def _scatter(self, initargs):
        # Fresh keys: content-hashed ones would collide with the last object's, released
        # as this one is scattered (a shared config is the same value for every object).
        return (self.client.scatter(list(initargs), broadcast=True, hash=False) if initargs
                else initargs)

    def _outcome(self, future):
        from distributed import KilledWorker

        if future.status == "cancelled":
            return TaskFailure("error", "cancelled by the Dask scheduler")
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
            # The hung worker process ends at once and its nanny starts a fresh one (a
            # blocking restart_workers waited 120 s for two workers restarted together).
            self._ended.update(hung)
            self.client.run(_end_worker_process, workers=hung)


async def _end_worker_process() -> None:
    """Run in a worker's event loop: end its process a moment after answering."""
    asyncio.get_running_loop().call_later(0.1, os._exit, 1)


def _finished(running: dict, poll: float = 0.5) -> list:
    """The futures among ``running`` that finished, erred or were cancelled, waiting up to
    ``poll`` seconds for the first."""
    from distributed import wait
    from distributed.client import FuturesCancelledError

    try:
        wait(list(running), timeout=poll, return_when="FIRST_COMPLETED")
    except (TimeoutError, FuturesCancelledError):  # none finished, or one was cancelled
        pass
    return [f for f in running if f.status in ("finished", "error", "cancelled")]


#: Seconds to wait for a scheduler's answer before giving up.
CONNECT_TIMEOUT = 20.0


def _connect(address: str, timeout: float):
    """A Client of the scheduler at ``address``, or one line on why not, within ``timeout``.

    distributed's own timeout does not bound a listener that accepts the connection and never
    speaks Dask's protocol (an HTTP server, say), so the connection runs in a daemon thread
    under a deadline of our own.
    """
    import threading

    from distributed import Client

    box: dict = {}

    def attempt() -> None:
        try:
            box["client"] = Client(address, timeout=timeout)
        except Exception as exc:  # noqa: BLE001  (reported below, in one line)
            box["error"] = exc

    thread = threading.Thread(target=attempt, daemon=True)
    thread.start()
    thread.join(timeout + 5)
    if "client" in box:
        return box["client"]
    why = one_line(box["error"]) if "error" in box else f"no answer within {timeout:g} s"
    raise HolegraspError(f"cannot reach a Dask scheduler at {address} ({why}); start one "
                         "with `dask scheduler` and pass its address") from None


def make_executor(workers: int, engine: str = "local", address: str | None = None):
    """The engine for ``workers`` processes: ``"local"`` (serial for 1, else a process
    pool) or ``"dask"`` (a LocalCluster of ``workers``, or the cluster at ``address``)."""
    if engine == "dask":
        return DaskExecutor(address, workers)
    if engine != "local":
        raise ValueError(f"unknown engine {engine!r}; choose local or dask")
    return SerialExecutor() if workers <= 1 else ProcessExecutor(workers)
