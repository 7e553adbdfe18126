"""What a Procedure 1 run simulates after its plan, each record stored as it finishes: the
planned hypotheses, the grasp search's variants (:mod:`.search`), the confirmation of the
top-ranked grasps by the reference cage test, and the force-closure grip of an object the run
found no cage on (:mod:`.grip`). :mod:`.run` sets the run up and writes its results."""

from __future__ import annotations

import logging

import numpy as np
from tqdm import tqdm

from ..evaluation.ranking import by_score
from ..evaluation.records import FORCE_CLOSURE_KEY, HypothesisRecord
from ..runs.executors import Executor, TaskFailure
from ..runs.store import RunStore
from ..topology.linking import LINKED_GLI
from .config import Procedure1Config
from .grip import PRESHAPE_SPREADS, grip_record
from .plan import Procedure1Plan, Task, task_key
from .search import NO_CONFIRMED_CAGE, NO_FULL_LOAD, holds_full_load, needs_search, run_search
from .top_down import TOP_DOWN_CLOSE, TOP_DOWN_CURLS
from .worker import confirm_grasp, init_worker, judge_grip, run_hypothesis, search_grip

log = logging.getLogger(__name__)


def failure_record(task: tuple, failure: TaskFailure) -> HypothesisRecord:
    """The record of a hypothesis that produced no result (it raised, timed out, or its
    worker died): accepted, not simulated, with the reason."""
    return HypothesisRecord(task_key(task), task[0], task[1], True, reason=failure.reason,
                            failed=True)


def simulate_plan(plan: Procedure1Plan, points: np.ndarray, store: RunStore, *,
                  executor: Executor, initargs, config: Procedure1Config, progress,
                  label: str) -> tuple:
    """(records of the plan's hypotheses and the search's variants, the search's summary or
    None, the force-closure grip or None): everything a run simulates, each record stored
    as it finishes."""
    timeout = config.run.hypothesis_timeout
    done = _run_hypotheses(plan.tasks, store, executor, initargs, progress, label, timeout)
    hypotheses = [done[task_key(t)] for t in plan.tasks]

    def search(why: str):
        variants, summary = run_search(points, plan, hypotheses, config, why=why, simulate=(
            lambda batch: _run_hypotheses(batch, store, executor, initargs, False, label,
                                          timeout)))
        log.info("%s: grasp search (%s): %d of %d variants run, %.0f of %g simulated s, "
                 "stopped: %s", label, why, summary.run, summary.planned, summary.spent,
                 summary.budget, summary.stopped)
        return variants, summary

    summary = None
    if needs_search(hypotheses, config):
        variants, summary = search(NO_FULL_LOAD)
        hypotheses = hypotheses + variants
    if config.test.confirm_top:
        hypotheses = _confirm(hypotheses, store, executor, initargs, config, label)
        # a full load that no cage test confirms: search all the same, its whole budget,
        # and confirm its best variants (the planned ones keep their verdicts)
        if summary is None and needs_search(hypotheses, config, confirmed=True):
            variants, summary = search(NO_CONFIRMED_CAGE)
            hypotheses = hypotheses + _confirm(variants, store, executor, initargs, config,
                                               label)
    grip = (_force_closure_grip(store, executor, initargs, config, label)
            if needs_grip(hypotheses, config) else None)
    return hypotheses, summary, grip


def _confirm(hypotheses: list[HypothesisRecord], store: RunStore, executor: Executor,
             initargs, config: Procedure1Config, label: str) -> list[HypothesisRecord]:
    """The confirmation: the run's reference test on the top-ranked grasps
    (``test.confirm_top`` of them), in rank order until one holds, each stored with its
    verdict: on a table the pick test, in the air the reference cage test (a grasp ``--cage``
    already tested keeps its test). Returns the hypotheses with the confirmed ones replaced."""
    by_key = {r.key: r for r in hypotheses}
    on_table = config.grasp.scene.table is not None
    for record in by_score(hypotheses)[:config.test.confirm_top]:
        # a verdict stands unless it is the cage test's where a table asks for the pick test
        if record.confirmed is None or (on_table and record.pick_check is None):
            tested = record.pick_check if on_table else record.cage
            if tested is None:
                record = _run_one(executor, confirm_grasp, record, initargs,
                                  f"{label}: confirming {record.key}")
            else:
                record.confirmed = bool(tested.held if on_table
                                        else tested.caged_without_friction)
            if record.confirmed is not None:
                record.layout = None  # written as a record built with its test is
            store.add(record)
            by_key[record.key] = record
        if record.confirmed:
            break
    return [by_key[r.key] for r in hypotheses]


def needs_grip(hypotheses: list[HypothesisRecord], config: Procedure1Config) -> bool:
    """Whether a run gives its object the force-closure grip: the config asks for it and the
    run's own tests found no cage (:func:`found_cage`)."""
    return config.grip.force_closure and not found_cage(hypotheses, config)


def found_cage(hypotheses: list[HypothesisRecord], config: Procedure1Config) -> bool:
    """Whether the run stands behind one of its grasps: the confirmation passed one (when the
    run confirms: the reference cage test, whose rule has the loop stay linked, or on a
    table the pick test);
    else a simulated grasp links a loop (max GLI at least LINKED_GLI) and held the escape
    test's full load (when the run scores). Linking alone is all a run that does neither can
    go on. The benchmark's validations are never consulted: they judge the run's answer."""
    if config.test.confirm_top:
        return any(r.confirmed for r in hypotheses if r.simulated)
    linked = [r for r in hypotheses if r.simulated and r.max_linking >= LINKED_GLI]
    if config.test.score:
        return any(holds_full_load(r, config.test.validation.escape_max_load) for r in linked)
    return bool(linked)


def _force_closure_grip(store: RunStore, executor: Executor, initargs,
                        config: Procedure1Config, label: str) -> HypothesisRecord:
    """The object's force-closure grip: the stored one if it was searched with this budget,
    seed and table, else a new search (one task per pre-shape, and on a table one per
    top-down curl, each an equal share of the budget), its best judged by the run's tests
    and stored."""
    settings = config.grip
    stored = store.records().get(FORCE_CLOSURE_KEY)
    table = config.grasp.scene.table
    searched = {"budget": settings.force_closure_budget, "seed": settings.force_closure_seed,
                "table": table, "top_down_close": None if table is None else TOP_DOWN_CLOSE}
    summary = (stored.grip or {}) if stored is not None else {}
    if stored is not None and all(summary.get(k) == v for k, v in searched.items()):
        return stored
    log.info("%s: no cage found: searching %g simulated s for a force-closure grip", label,
             settings.force_closure_budget)
    tasks = [(k, settings.force_closure_seed) for k in range(len(PRESHAPE_SPREADS))]
    if table is not None:  # and top-down, in the tight pre-shape
        tasks += [(0, settings.force_closure_seed, c) for c in range(len(TOP_DOWN_CURLS))]
    share = settings.force_closure_budget / len(tasks)
    tasks = [(t[0], share, *t[1:]) for t in tasks]
    parts = []
    for task, outcome in executor.run(search_grip, tasks, init_worker, initargs):
        if isinstance(outcome, TaskFailure):
            log.warning("%s: the grip search in pre-shape %d failed: %s", label, task[0],
                        outcome.reason)
        else:
            parts.append(outcome)
    parts.sort(key=lambda p: (p.top_down, p.spread, p.curl))
    record = grip_record(parts, budget=settings.force_closure_budget,
                         seed=settings.force_closure_seed, table=config.grasp.scene.table)
    if record.simulated and (config.test.validate or config.test.pick):
        record = _run_one(executor, judge_grip, record, initargs, f"{label}: the grip's tests")
    store.add(record)
    return record


def _run_one(executor: Executor, fn, record: HypothesisRecord, initargs,
             what: str) -> HypothesisRecord:
    """``fn(record)`` on the run's engine: its record, or ``record`` as it was if the task
    failed (said in a warning that starts with ``what``)."""
    for _, outcome in executor.run(fn, [record], init_worker, initargs):
        if isinstance(outcome, TaskFailure):
            log.warning("%s failed: %s", what, outcome.reason)
            return record
        return outcome
    return record


def _run_hypotheses(tasks: list[Task], store: RunStore, executor: Executor, initargs,
                    progress: bool | tqdm, label: str,
                    timeout: float | None = None) -> dict[str, dict]:
    """Simulate the tasks not yet in ``store``, storing each record as it finishes (a
    failed one too, with its reason: the run goes on).

    Returns:
        Every record of the store by key, the earlier ones and the new.
    """
    done = store.records()
    todo = [t for t in tasks if task_key(t) not in done]
    if len(todo) < len(tasks):
        log.info("%s: %d of %d hypotheses already done", label, len(tasks) - len(todo),
                 len(tasks))
    own_bar = not isinstance(progress, tqdm)
    bar = (tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc=label,
                disable=not progress, unit="grasp") if own_bar else progress)
    if not own_bar:
        bar.update(len(tasks) - len(todo))
    best = max((r.max_linking for r in done.values() if r.simulated), default=None)
    try:
        for task, outcome in executor.run(run_hypothesis, todo, init_worker, initargs,
                                          timeout=timeout):
            if isinstance(outcome, TaskFailure):
                log.warning("%s: hypothesis %s failed: %s", label, task_key(task),
                            outcome.reason)
                rec = failure_record(task, outcome)
            else:
                rec = outcome
                best = rec.max_linking if best is None else max(best, rec.max_linking)
                bar.set_postfix(best_gli=f"{best:.2f}")  # the best so far, not the last
            store.add(rec)
            done[rec.key] = rec
            bar.update(1)
    finally:
        if own_bar:
            bar.close()
    return done


