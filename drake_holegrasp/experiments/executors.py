"""Where hypotheses run: one small interface, a serial and a process-pool engine.

A cluster engine plugs in by implementing :class:`Executor` (``run`` yields
results as they finish; order does not matter, callers sort by key).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Protocol


class Executor(Protocol):
    def run(self, fn: Callable[[Any], Any], tasks: Iterable[Any],
            initializer: Callable[..., None] | None = None,
            initargs: tuple = ()) -> Iterator[Any]:
        """Apply ``fn`` to each task (after ``initializer(*initargs)`` in each worker)."""


class SerialExecutor:
    """Runs tasks one after another in this process."""

    def run(self, fn, tasks, initializer=None, initargs=()):
        if initializer is not None:
            initializer(*initargs)
        for task in tasks:
            yield fn(task)


class ProcessExecutor:
    """Runs tasks on a pool of worker processes (spawned: Drake is not fork-safe).

    Args:
        workers: number of processes.
    """

    def __init__(self, workers: int = 2):
        if workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers}")
        self.workers = workers

    def run(self, fn, tasks, initializer=None, initargs=()):
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=initializer,
                                 initargs=initargs) as pool:
            futures = [pool.submit(fn, t) for t in tasks]
            for f in as_completed(futures):
                yield f.result()


def make_executor(workers: int) -> Executor:
    return SerialExecutor() if workers <= 1 else ProcessExecutor(workers)
