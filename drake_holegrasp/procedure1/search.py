"""The grasp search (issue 35): on an object none of whose hypotheses holds the escape test's
full load (or, after the confirmation, none that the reference cage test cages), the hand's
rolls and approach directions the paper does not try, spent against a budget.

The paper approaches each segment from -V1 only, with the hand's roll about that approach
chosen by the windings and its spread fixed. Here the simulated hypotheses, best first by
their score (:func:`~drake_holegrasp.evaluation.ranking.by_score`), are tried again: first
from the same approach with the hand rolled half a turn (F3 on the segment's other side),
then from the same approach with the hand at its widest pre-shape spread (the Barrett's
fingers 1 and 2 face each other, closing across a bar the spread-0 hand closes along), then
from each other quarter of the circle in the segment's plane
(``grasping.planning.FALLBACK_APPROACHES``: V1 turned a quarter turn either way, or reversed;
the paper's own where the first try was turned), each through the obstruction test. They run
``BATCH`` at a time; after each batch the search stops if a grasp holds the full load (when
that is what it looks for) or the budget (simulated seconds, every finish tried and every
escape load counted) is spent. Every variant is a hypothesis like the others (key
``LxxSyyyAzzz``, with ``R`` after it when rolled and ``Pppp`` when spread ppp degrees), stored
at once, ranked with them; a resumed run walks the same batches and skips what is stored,
so it stops where the first run did.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass

import numpy as np

from ..evaluation.ranking import by_score
from ..evaluation.records import FORCE_CLOSURE_KEY, KEY_PATTERN, HypothesisRecord
from ..grasping.hypotheses import hypothesis_key, spread_degrees
from ..grasping.planning import FALLBACK_APPROACHES
from .finishes import CONTROLLER, finish_config

log = logging.getLogger(__name__)

#: Variants run between two checks of the budget and the full load: a batch keeps two
#: workers busy and spends at most a few grasps past the point where the search could stop.
BATCH = 4

#: What starts a search: no planned hypothesis holds the full escape load (it stops at the
#: first variant that does), or some do but the confirmation caged none of the top ones (it
#: spends its budget, and the confirmation tests its best variants).
NO_FULL_LOAD, NO_CONFIRMED_CAGE = "no full load", "no confirmed cage"

#: One variant to plan: (loop, segment, approach in rad, rolled, pre-shape spread in rad or
#: None for the run's).
Candidate = tuple[int, int, float, bool, float | None]
#: One variant to simulate: (loop, segment, approach in rad, its record's key, rolled,
#: pre-shape spread in rad or None).
Variant = tuple[int, int, float, str, bool, float | None]


@dataclass
class SearchSummary:
    """What a grasp search did (JSON-ready with ``asdict``).

    Attributes:
        budget: simulated seconds allowed; spent: spent (the stored variants included).
        why: what started it: "no full load" (no planned hypothesis held the escape
            test's full load) or "no confirmed cage" (some did, but the confirmation caged
            none of the top ones).
        planned: variants planned; obstructed: those the obstruction test refused.
        run: variants simulated; stopped: "held" (one holds the full load), "budget" or
            "exhausted" (every unobstructed variant ran).
    """

    budget: float
    why: str = NO_FULL_LOAD
    planned: int = 0
    obstructed: int = 0
    run: int = 0
    spent: float = 0.0
    stopped: str = "exhausted"

    def to_json(self) -> dict:
        return asdict(self)


def holds_full_load(record: HypothesisRecord, full_load: float) -> bool:
    """Whether a simulated grasp held the escape test's full load."""
    return record.simulated and record.load_g is not None and record.load_g >= full_load


def needs_search(hypotheses: list[HypothesisRecord], config, *,
                 confirmed: bool = False) -> bool:
    """Whether a run searches: the config asks for it, the grasps are scored, some were
    simulated and none holds the full load (``confirmed``: after the confirmation, none
    that it caged, whatever their loads)."""
    full = config.test.validation.escape_max_load
    simulated = [r for r in hypotheses if r.simulated]
    found = (any(r.confirmed for r in simulated) if confirmed
             else any(holds_full_load(r, full) for r in simulated))
    return config.search.grasp_search and config.test.score and bool(simulated) and not found


def other_spread(config) -> float | None:
    """The pre-shape spread (rad) the search tries besides the run's: the widest of the
    hand's pre-shapes (``HandSpec.preshape_spreads``, the Barrett's 90 degrees: fingers 1 and
    2 turned to face each other across the palm), in the whole degrees its key names; None
    when the run already starts there."""
    from ..hand.spec import hand_spec  # the hand's facts: no Drake at import

    grasp = config.grasp
    widest = spread_degrees(max(hand_spec(grasp.scene.hand).preshape_spreads))
    if widest == spread_degrees(grasp.controller.preshape_spread):
        return None
    return float(np.deg2rad(widest))


def candidate_pairs(hypotheses: list[HypothesisRecord],
                    spread: float | None = None) -> list[Candidate]:
    """(loop, segment, approach, rolled, spread) of every variant, in the search's order:
    the hypotheses best-ranked first, each first from its own approach with the hand rolled
    half a turn, then (``spread`` given) from its own approach with the hand spread so, then
    from the other quarters of its segment's plane (the run's hand; spread None)."""
    out = []
    for parent in by_score([r for r in hypotheses if r.simulated and not r.failed]):
        tried = round(parent.approach_deg or 0.0) % 360
        own = float(np.deg2rad(tried))
        out.append((parent.loop, parent.segment, own, True, None))
        if spread is not None:
            out.append((parent.loop, parent.segment, own, False, spread))
        for approach in (*FALLBACK_APPROACHES, 0.0):
            if round(float(np.rad2deg(approach))) % 360 != tried:
                out.append((parent.loop, parent.segment, float(approach), False, None))
    return out


def plan_variants(points: np.ndarray, plan, config,
                  pairs: list[Candidate]) -> tuple[list[Variant], int]:
    """The unobstructed variants of ``pairs`` (in order) and how many were obstructed, by the
    obstruction test of ``plan`` (a Procedure1Plan: its loops and surface), each with the
    hand pre-shaped as it will start."""
    from ..hand.planning import plan_loop_approaches  # the hand's kinematics: Drake

    planning = config.grasp.planning
    free: dict[tuple, bool] = {}
    for loop, spread in dict.fromkeys((p[0], p[4]) for p in pairs):
        mine = [p[1:4] for p in pairs if p[0] == loop and p[4] == spread]
        params = finish_config(config.grasp, CONTROLLER, spread).controller
        plans = plan_loop_approaches(points, plan.loops, loop, plan.surface, pairs=mine,
                                     clearance=planning.clearance, standoff=planning.standoff,
                                     footprint=planning.footprint, params=params,
                                     table=config.grasp.scene.table,
                                     hand=config.grasp.scene.hand)
        free.update({(loop, *m, spread): not p.obstructed for m, p in zip(mine, plans)})
    variants = [(lp, s, a, hypothesis_key(lp, s, a, rolled, spread=spread), rolled, spread)
                for lp, s, a, rolled, spread in pairs if free[(lp, s, a, rolled, spread)]]
    return variants, len(pairs) - len(variants)


def run_search(points: np.ndarray, plan, hypotheses: list[HypothesisRecord], config, *,
               simulate, why: str = NO_FULL_LOAD) -> tuple[list[HypothesisRecord],
                                                            SearchSummary]:
    """The grasp search of one object (see the module).

    Args:
        plan: its Procedure1Plan; hypotheses: the records of its planned hypotheses.
        simulate: ``simulate(variants) -> {key: record}``: every record of those variants,
            the stored ones read back and the others run and stored (the run's engine).
    Returns:
        The variants' records, in the order run, and the summary.
    """
    settings, full = config.search, config.test.validation.escape_max_load
    summary = SearchSummary(settings.search_budget, why)
    variants, summary.obstructed = plan_variants(points, plan, config,
                                                 candidate_pairs(hypotheses,
                                                                 other_spread(config)))
    summary.planned = len(variants) + summary.obstructed
    records: list[HypothesisRecord] = []
    for start in range(0, len(variants), BATCH):
        batch = variants[start:start + BATCH]
        done = simulate(batch)
        records += [done[v[3]] for v in batch]
        summary.run += len(batch)
        summary.spent += sum(done[v[3]].run_cost()[0] for v in batch if done[v[3]].simulated)
        if why == NO_FULL_LOAD and any(holds_full_load(done[v[3]], full) for v in batch):
            summary.stopped = "held"
            break
        if summary.spent >= settings.search_budget:
            summary.stopped = "budget"
            break
    return records, summary


def run_keys(planned: list[str]):
    """The test of a key a run's folder may hold (``runs.store.RunStore``'s ``keys``): one of
    its ``planned`` hypotheses', a grasp-search variant of one of their segments (the
    search's keys, LxxSyyyAzzz[R][Pppp]), or the force-closure grip's. A folder's records
    imported from its ``hypotheses.jsonl`` alone keep the variants and the grip, so a rerun
    rebuilds its report without simulating them again."""
    planned = set(planned)
    segments = {(m["loop"], m["segment"]) for m in map(KEY_PATTERN.fullmatch, planned) if m}

    def belongs(key: str) -> bool:
        match = KEY_PATTERN.fullmatch(key)
        return key in planned or key == FORCE_CLOSURE_KEY or (
            match is not None and match["turned"] is not None
            and (match["loop"], match["segment"]) in segments)

    return belongs
