"""Fault isolation on every engine: an exception, a hang, os._exit and SIGKILL each fail
their own task with the reason; every other task's result arrives."""

from __future__ import annotations

import cloudpickle
import faults
import pytest

from drake_holegrasp.runs.executors import (
    DaskExecutor,
    ProcessExecutor,
    SerialExecutor,
    TaskFailure,
    make_executor,
)

TASKS = [("ok", 1), ("raise", 2), ("ok", 3), ("hang", 4), ("exit", 5), ("ok", 6), ("kill", 7),
         ("ok", 8)]
EXPECTED_KIND = {2: "error", 4: "timeout", 5: "worker died", 7: "worker died"}


def _check(outcomes: dict) -> None:
    assert sorted(outcomes) == sorted(TASKS)
    for (kind, n), out in outcomes.items():
        if kind == "ok":
            assert out == 10 + 2 * n  # the initializer's value reached every worker
        else:
            assert isinstance(out, TaskFailure) and out.kind == EXPECTED_KIND[n], (kind, out)
    assert "injected failure on task 2" in outcomes[("raise", 2)].message


def test_process_pool_isolates_every_fault():
    ex = ProcessExecutor(2)
    try:
        outcomes = dict(ex.run(faults.add_remembered, TASKS, faults.remember, (10,), timeout=5))
        _check(outcomes)
        # The pool lives on: a second object's set-up reaches the same workers.
        again = dict(ex.run(faults.add_remembered, [("ok", 1), ("ok", 2)], faults.remember,
                            (100,)))
        assert again == {("ok", 1): 102, ("ok", 2): 104}
    finally:
        ex.close()


@pytest.fixture(scope="module")
def dask_executor():
    cloudpickle.register_pickle_by_value(faults)  # the workers need not import tests/
    ex = DaskExecutor(workers=2)
    yield ex
    ex.close()


def test_dask_local_cluster_isolates_every_fault(dask_executor):
    outcomes = dict(dask_executor.run(faults.add_remembered, TASKS, faults.remember, (10,),
                                      timeout=5))
    _check(outcomes)


def test_serial_isolates_exceptions_and_refuses_timeouts():
    tasks = [("ok", 1), ("raise", 2), ("ok", 3)]
    outcomes = dict(SerialExecutor().run(faults.add_remembered, tasks, faults.remember, (10,)))
    assert outcomes[("ok", 1)] == 12 and outcomes[("ok", 3)] == 16
    assert outcomes[("raise", 2)].kind == "error"
    with pytest.raises(ValueError, match="cannot enforce a timeout"):
        list(SerialExecutor().run(faults.faulty, tasks, timeout=1))


def test_make_executor_names_the_engines():
    assert isinstance(make_executor(1), SerialExecutor)
    assert isinstance(make_executor(2), ProcessExecutor)
    with pytest.raises(ValueError, match="unknown engine 'spark'"):
        make_executor(2, "spark")


def test_dask_keeps_the_set_up_when_every_worker_is_restarted(dask_executor):
    # Both workers hang and are restarted at once: the scattered set-up is gone from the
    # cluster, and is scattered again for the tasks after them.
    tasks = [("hang", 1), ("hang", 2), ("ok", 3), ("ok", 4), ("ok", 5)]
    outcomes = dict(dask_executor.run(faults.add_remembered, tasks, faults.remember, (10,),
                                      timeout=4))
    assert outcomes[("hang", 1)].kind == outcomes[("hang", 2)].kind == "timeout"
    assert [outcomes[("ok", n)] for n in (3, 4, 5)] == [16, 18, 20]


def test_a_listener_that_is_not_a_dask_scheduler_is_one_line_within_the_timeout(monkeypatch):
    import socket

    from drake_holegrasp.errors import HolegraspError
    from drake_holegrasp.runs import executors

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)  # accepts connections (the kernel's backlog) and never speaks Dask
    monkeypatch.setattr(executors, "CONNECT_TIMEOUT", 1.0)
    try:
        with pytest.raises(HolegraspError, match="cannot reach a Dask scheduler") as err:
            executors.make_executor(2, "dask", f"tcp://127.0.0.1:{server.getsockname()[1]}")
    finally:
        server.close()
    assert "\n" not in str(err.value)


def test_the_process_pool_is_started_anew_after_its_objects():
    # pydrake leaves part of every dropped diagram behind, so workers are replaced after
    # objects_per_pool objects rather than serving a long batch.
    ex = ProcessExecutor(1, objects_per_pool=2)
    try:
        pids = [dict(ex.run(faults.pid_of_worker, [k], faults.remember, (k,)))[k]
                for k in range(3)]
        again = dict(ex.run(faults.pid_of_worker, [9], faults.remember, (1,)))[9]
    finally:
        ex.close()
    assert pids[0] == pids[1] != pids[2]  # two objects, then a fresh pool for the third
    assert again == pids[2]  # the fresh pool serves its second object itself
