"""One loop of a Procedure 1 run as a typed record (maths only; read and written at the run
store, as :mod:`.records`' hypotheses are)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields


@dataclass
class LoopRecord:
    """One loop of a run, as Procedure 1 planned on it.

    Attributes:
        loop: its index in the run's loop set.
        length: its length (m).
        accepted: it passed the hand-size rule (its hypotheses were planned).
        graspable: True, False or "unknown" (a cloud too sparse to tell).
        hole: its hole evidence (topology.holes, JSON), None if not computed.
        reason: why it was rejected (None if accepted).
        persistence: [birth, death] in the edge-length filtration (m).
        points: (k, 3) its points, as nested lists.
        approach: how its segments were approached where not as the paper does (the
            approach search, ``PlanningSettings.approach_search``); None: the paper's.
    """

    loop: int
    length: float
    accepted: bool
    graspable: bool | str | None = None
    hole: dict | None = None
    reason: str | None = None
    persistence: list | None = None
    points: list | None = None
    approach: str | None = None

    def to_json(self) -> dict:
        doc = asdict(self)
        if doc["approach"] is None:  # as loops were recorded before the approach search
            del doc["approach"]
        return doc

    @classmethod
    def from_json(cls, doc: dict) -> LoopRecord:
        return cls(**{f.name: doc.get(f.name) for f in fields(cls)})
