"""How Procedure 1 ranks simulated hypotheses: most likely to hold first (plain records,
no heavy imports, so the index page and the command line can use it)."""

from __future__ import annotations


def hold_rank(record: dict) -> tuple[float, float]:
    """A simulated record's sort key, best first when sorted descending: its escape load
    in g (the graded cage score; -1 if it was not scored), then its max GLI."""
    load = (record.get("escape_load") or {}).get("g")
    return (-1.0 if load is None else float(load), float(record["max_linking"]))


def ranked(records: list[dict]) -> list[dict]:
    """The simulated records, most likely to hold first (:func:`hold_rank`)."""
    return sorted((r for r in records if r.get("max_linking") is not None), key=hold_rank,
                  reverse=True)
