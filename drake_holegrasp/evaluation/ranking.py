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


def ranked(records: list[HypothesisRecord]) -> list[HypothesisRecord]:
    """The simulated records (``max_linking`` set), most likely to hold first
    (:func:`hold_rank`); a force-closure grip after every caging hypothesis (it is no
    cage). Anything with ``load_g`` and ``max_linking`` can be ranked (a table's rows)."""
    return sorted((r for r in records if r.max_linking is not None),
                  key=lambda r: (not getattr(r, "is_grip", False), *hold_rank(r)),
                  reverse=True)
