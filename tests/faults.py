"""Tasks that fail on purpose, for the executors' fault-isolation tests (imported by
worker processes, so they live in a module of their own)."""

from __future__ import annotations

import os
import signal
import time


def faulty(task: tuple[str, int]) -> int:
    """("ok", n) -> 2 n; "raise" raises; "hang" sleeps a minute; "exit" ends the process
    with os._exit; "kill" sends itself SIGKILL."""
    kind, n = task
    if kind == "raise":
        raise RuntimeError(f"injected failure on task {n}")
    if kind == "hang":
        time.sleep(60)
    if kind == "exit":
        os._exit(3)
    if kind == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    return 2 * n


_STATE: dict = {}


def remember(value) -> None:
    """An initializer: the worker keeps ``value``."""
    _STATE["value"] = value


def add_remembered(task: tuple[str, int]) -> int:
    return _STATE["value"] + faulty(task)


def pid_of_worker(task) -> int:
    """The worker process's PID (for the pool-recycling test)."""
    return os.getpid()
