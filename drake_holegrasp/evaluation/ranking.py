"""How Procedure 1 ranks simulated hypotheses: most likely to hold first (typed records, no
heavy imports, so the index page and the command line can use it)."""

from __future__ import annotations

from .records import HypothesisRecord


def hold_key(load_g: float | None, max_linking: float) -> tuple[float, float]:
    """The sort key of a grasp, best first when sorted descending: its escape load in g (the
    graded cage score; -1 if it was not scored), then its max GLI."""
    return (-1.0 if load_g is None else float(load_g), float(max_linking))


def hold_rank(record: HypothesisRecord) -> tuple[float, float]:
    """A simulated record's :func:`hold_key` (anything with ``load_g`` and ``max_linking``:
    a record, or a row of a table of them)."""
    return hold_key(record.load_g, record.max_linking)


def by_score(records: list[HypothesisRecord]) -> list[HypothesisRecord]:
    """The simulated records by their score alone (:func:`hold_rank`), best first: the
    order the run's own steps walk (the grasp search's parents, the confirmation's
    candidates), which nothing they find changes, so a resumed run walks it again."""
    return sorted((r for r in records if r.max_linking is not None), key=hold_rank,
                  reverse=True)


def confirmation_rank(record) -> int:
    """1 for a grasp the run's confirmation caged (the reference cage test of its top grasps
    by score, procedure1.steps), else 0: one it did not cage keeps its place by score (it
    may still grip with friction; an untested one below it is no likelier to cage)."""
    return int(getattr(record, "confirmed", None) is True)


def ranked(records: list[HypothesisRecord]) -> list[HypothesisRecord]:
    """The simulated records (``max_linking`` set), most likely to hold first: a grasp the
    run's confirmation caged, then a force-closure grip (a run has one only when it found
    no cage: procedure1.steps.found_cage), then the others by :func:`hold_rank`.
    Anything with ``load_g`` and ``max_linking`` can be ranked (a table's rows)."""
    return sorted((r for r in records if r.max_linking is not None),
                  key=lambda r: (confirmation_rank(r), bool(getattr(r, "is_grip", False)),
                                 *hold_rank(r)), reverse=True)
