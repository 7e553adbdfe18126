"""What a physics test of a grasp found, as typed values with their JSON form (maths only).

One result type for every protocol: a :class:`ProtocolResult` of :class:`Outcome` s, one per
perturbation run. The reference cage test (``--cage``) is the cage protocol run twice, without
and with friction; :class:`CageTest` holds the pair and reads and writes the ``cage`` JSON that
records have always carried.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields


@dataclass
class Outcome:
    """One perturbation's run.

    Attributes:
        name: the perturbation's name.
        friction: whether the hand-object contact had friction.
        caged: the grasp held (the protocol's rule never failed).
        escape_time: when the rule failed (s), None if it never did.
        displacement: the object's centre-of-mass travel at the end (m), for information.
        loop_to_palm: the loop's nearest point to the palm centre at the end (m).
        min_linking: the smallest max abs GLI seen (None under a rule that does not check).
        end_time: when the run stopped (s): escaped, settled or the horizon; None in
            records written before it was kept.
        settled: stopped early because the object had come to rest, held.
        peak_loop_to_palm: the farthest the loop got from the palm (m), cage rule only.
    """

    name: str
    friction: bool
    caged: bool
    escape_time: float | None
    displacement: float
    loop_to_palm: float
    min_linking: float | None
    end_time: float | None = None
    settled: bool = False
    peak_loop_to_palm: float | None = None

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, doc: dict) -> Outcome:
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in doc.items() if k in known})


@dataclass
class ProtocolResult:
    """One protocol's outcomes on one grasp.

    Attributes:
        protocol: the protocol's name.
        outcomes: those run, in order (a run may stop at the first failure: the verdict is
            decided then).
        skipped: perturbations not run because an earlier one failed.
        simulated_time: seconds simulated over all outcomes.
        wall_time: seconds it took.
    """

    protocol: str
    outcomes: list[Outcome] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    simulated_time: float = 0.0
    wall_time: float = 0.0

    @property
    def held(self) -> bool:
        """Every perturbation run held (and at least one ran)."""
        return bool(self.outcomes) and all(o.caged for o in self.outcomes)

    @property
    def first_failure(self) -> str | None:
        return next((o.name for o in self.outcomes if not o.caged), None)

    def to_json(self) -> dict:
        return {"held": self.held, "first_failure": self.first_failure,
                "outcomes": [o.to_json() for o in self.outcomes], "skipped": self.skipped,
                "simulated_time": self.simulated_time, "wall_time": self.wall_time}

    @classmethod
    def from_json(cls, doc: dict, protocol: str) -> ProtocolResult:
        """A result read back (``held`` and ``first_failure`` follow from the outcomes)."""
        return cls(protocol, [Outcome.from_json(o) for o in doc.get("outcomes", [])],
                   list(doc.get("skipped", [])), doc.get("simulated_time", 0.0),
                   doc.get("wall_time", 0.0))


@dataclass
class CageTest:
    """The reference cage test of a grasp: the cage protocol without friction (the verdict)
    and with friction, every perturbation to its horizon.

    Attributes:
        without_friction: the frictionless run.
        with_friction: the run with friction (None if it was not run).
    """

    without_friction: ProtocolResult
    with_friction: ProtocolResult | None = None

    @property
    def caged_without_friction(self) -> bool:
        return all(o.caged for o in self.without_friction.outcomes)

    @property
    def caged_with_friction(self) -> bool:
        return self.with_friction is None or all(o.caged for o in self.with_friction.outcomes)

    @property
    def outcomes(self) -> list[Outcome]:
        return self.without_friction.outcomes + (self.with_friction.outcomes
                                                 if self.with_friction else [])

    @property
    def wall_time(self) -> float:
        return self.without_friction.wall_time + (self.with_friction.wall_time
                                                  if self.with_friction else 0.0)

    def to_json(self) -> dict:
        """The record's ``cage`` entry."""
        return {"caged_without_friction": self.caged_without_friction,
                "caged_with_friction": self.caged_with_friction,
                "outcomes": [o.to_json() for o in self.outcomes], "wall_time": self.wall_time}

    @classmethod
    def from_json(cls, doc: dict) -> CageTest:
        """Read a record's ``cage`` entry (the wall time is kept whole on the first half)."""
        outcomes = [Outcome.from_json(o) for o in doc.get("outcomes", [])]
        dry = ProtocolResult("cage", [o for o in outcomes if not o.friction],
                             wall_time=doc.get("wall_time", 0.0))
        wet = [o for o in outcomes if o.friction]
        return cls(dry, ProtocolResult("cage_with_friction", wet) if wet else None)
