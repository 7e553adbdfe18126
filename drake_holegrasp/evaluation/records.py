"""Procedure 1's records as typed values (maths only): one :class:`HypothesisRecord` per
hypothesis, rejected, failed or simulated, with its grasp, escape load, alternative finish,
cage test and validations typed too; one
:class:`~drake_holegrasp.evaluation.loop_record.LoopRecord` per loop of the run.

``from_json`` / ``to_json`` are used at the run store (:mod:`drake_holegrasp.runs.store`), the
one JSON boundary: a record's JSON keeps the layout every earlier run wrote, so records read
back and written again are the same, and old records (fields missing, or fields of a newer
version) are read as they are.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, fields

from .loop_record import LoopRecord as LoopRecord  # re-exported: records read it from here
from .results import CageTest, Outcome, ProtocolResult

#: A record's key: loop and segment ("---" for a loop the hand-size rule rejected), and for
#: the grasp search's variants the approach angle in degrees, R for a rolled hand and P with
#: the pre-shape spread in degrees for a hand spread otherwise (grasping.hypotheses).
KEY_PATTERN = re.compile(r"L(?P<loop>\d{2,})S(?P<segment>\d{3,}|---)"
                         r"(?:A(?P<turned>\d{3})(?P<rolled>R)?(?:P(?P<spread>\d{3}))?)?")
#: The kind and key of the one record that is not a caging hypothesis: the force-closure
#: grip of an object the run finds no cage on (procedure1.grip).
FORCE_CLOSURE, FORCE_CLOSURE_KEY = "force-closure", "FC"
#: No grasp links its loop more: a control curve has 7 straight segments, and a straight
#: segment's Gauss integral with a closed loop is below 1 in magnitude.
MAX_LINKING = 7.0
#: The record's numbers that are durations or lengths, so never negative.
NON_NEGATIVE = ("sim_time", "wall_time", "grasp_sim_time", "converged_time",
                "palm_to_target_m", "penetration_estimate_mm", "max_linking")

#: The hand a record that names none was made by (``hand.spec.DEFAULT_HAND``).
NAMELESS_HAND = "bh8_280"

#: The fields of a simulated grasp, in the order its record has always listed them
#: (diagrams.grasp_run.GraspResult's, its ``hand`` apart: a record names it only when it is
#: not the BH8-280).
GRASP_FIELDS = ("loop", "segment", "start_pose", "final_state", "final_distal", "windings",
                "gamma", "linking", "max_linking", "fingers_in_contact", "contact_patches",
                "penetration_estimate_mm", "palm_to_target_m", "controller_iterations",
                "converged_time", "sim_time", "wall_time", "phase", "approach_deg", "timings",
                "recording", "traces", "contact_points")


@dataclass
class EscapeLoad:
    """A grasp's graded cage score.

    Attributes:
        g: the load (in multiples of gravity) at which the object first escaped; the ramps'
            full load if it never did.
        outcomes: the ramps run.
        simulated_time, wall_time: seconds.
    """

    g: float
    outcomes: list[Outcome] = field(default_factory=list)
    simulated_time: float = 0.0
    wall_time: float = 0.0

    def to_json(self) -> dict:
        return {"g": self.g, "outcomes": [o.to_json() for o in self.outcomes],
                "simulated_time": self.simulated_time, "wall_time": self.wall_time}

    @classmethod
    def from_json(cls, doc: dict | None) -> EscapeLoad | None:
        if doc is None:
            return None
        return cls(doc["g"], [Outcome.from_json(o) for o in doc.get("outcomes", [])],
                   doc.get("simulated_time", 0.0), doc.get("wall_time", 0.0))


@dataclass
class AlternativeFinish:
    """The finish a best-of hypothesis tried and did not keep.

    Attributes:
        finish: "controller" or "straight".
        max_linking: its max abs GLI.
        escape_load: its score.
        sim_time, wall_time: seconds of its grasp.
        phase: the auto-grasp phase it ended in.
    """

    finish: str
    max_linking: float
    escape_load: EscapeLoad | None
    sim_time: float
    wall_time: float
    phase: str

    def to_json(self) -> dict:
        return {"finish": self.finish, "max_linking": self.max_linking,
                "escape_load": None if self.escape_load is None else self.escape_load.to_json(),
                "sim_time": self.sim_time, "wall_time": self.wall_time, "phase": self.phase}

    @classmethod
    def from_json(cls, doc: dict | None) -> AlternativeFinish | None:
        if doc is None:
            return None
        return cls(doc["finish"], doc["max_linking"], EscapeLoad.from_json(doc.get("escape_load")),
                   doc["sim_time"], doc["wall_time"], doc["phase"])


@dataclass
class HypothesisRecord:
    """One hypothesis of Procedure 1: rejected (``accepted`` False, with its ``reason``),
    failed (``failed``: it raised, timed out or its worker died) or simulated (its grasp's
    fields set, ``max_linking`` not None).

    Attributes:
        key: "LxxSyyy" (loop, segment), or "LxxS---" for a loop the hand-size rule rejected.
        loop, segment: the target (segment None for a rejected loop).
        accepted: it passed the hand-size rule and the obstruction test.
        reason: why it was rejected or failed (None otherwise).
        failed: it produced no result.
        start_pose: (4, 4) X_WS as nested lists (a simulated grasp's, or an obstructed
            segment's planned start).
        final_state: the final hand state p by name; final_distal: (3,) distal angles.
        windings, gamma, linking, max_linking: the task map and GLI at the end.
        fingers_in_contact, contact_patches, contact_points: contact at the end.
        penetration_estimate_mm, palm_to_target_m, controller_iterations, converged_time,
        sim_time, wall_time, phase, approach_deg, timings, recording, traces: as
            diagrams.grasp_run.GraspResult has them.
        finish: which finish this grasp is ("controller" or "straight").
        escape_load: its graded cage score (None if not scored).
        alternative: the other finish a best-of run tried (None if it tried none).
        grasp_sim_time: simulated seconds of every finish tried.
        cage: the reference cage test (``--cage``), None if not run.
        validation: the benchmark's protocols by name, None if not run.
        pick_check: the run's own pick test of this grasp (its confirmation on a table),
            None if not run.
        confirmed: the run's confirmation of its top-ranked grasps: the reference cage
            test's frictionless verdict (the test in ``cage``), or on a table the pick
            test's (in ``pick_check``); None if not tested.
        kind: None for a caging hypothesis (every record before the grip), FORCE_CLOSURE
            for the force-closure grip (key FORCE_CLOSURE_KEY), never counted as a cage.
        grip: the grip search's summary (its epsilon, pre-shape, attempts, budget, seed);
            None for a hypothesis.
        hand: the hand that made the grasp (``hand.spec.HANDS``); None for the BH8-280, whose
            records have never named it (so they read and write as they always have).
        path: the hand's simulated path (``GraspResult.path``); None in older records.
        extra: fields this version does not know (kept, written back after the known ones).
        layout: the fields of the JSON it was read from, in their order (None: built here),
            so that a record read back writes the same JSON.
    """

    key: str
    loop: int
    segment: int | None
    accepted: bool
    reason: str | None = None
    failed: bool = False
    start_pose: list | None = None
    final_state: dict | None = None
    final_distal: list | None = None
    windings: list | None = None
    gamma: list | None = None
    linking: list | None = None
    max_linking: float | None = None
    fingers_in_contact: list | None = None
    contact_patches: int | None = None
    penetration_estimate_mm: float | None = None
    palm_to_target_m: float | None = None
    controller_iterations: int | None = None
    converged_time: float | None = None
    sim_time: float | None = None
    wall_time: float | None = None
    phase: str | None = None
    approach_deg: float | None = None
    timings: dict | None = None
    recording: str | None = None
    traces: dict | None = None
    contact_points: list | None = None
    finish: str | None = None
    escape_load: EscapeLoad | None = None
    alternative: AlternativeFinish | None = None
    grasp_sim_time: float | None = None
    cage: CageTest | None = None
    validation: dict[str, ProtocolResult] | None = None
    pick_check: ProtocolResult | None = None
    confirmed: bool | None = None
    kind: str | None = None
    grip: dict | None = None
    hand: str | None = None
    path: dict | None = None
    extra: dict = field(default_factory=dict)
    layout: tuple[str, ...] | None = field(default=None, repr=False, compare=False)

    # -- what the record says ----------------------------------------------------------
    @property
    def simulated(self) -> bool:
        """A grasp was simulated (and scored by its linking)."""
        return self.max_linking is not None

    @property
    def load_g(self) -> float | None:
        """The escape load in g, None if not scored."""
        return None if self.escape_load is None else self.escape_load.g

    @property
    def caged_without_friction(self) -> bool | None:
        """The reference cage test's verdict (None if it was not run)."""
        return None if self.cage is None else self.cage.caged_without_friction

    @property
    def caged_with_friction(self) -> bool | None:
        return None if self.cage is None else self.cage.caged_with_friction

    def held(self, protocol: str) -> bool:
        """Whether the grasp held under a validation protocol ("cage", "dexgraspbench");
        False where that protocol was not run (a force-closure grip has no cage test)."""
        return bool(self.validation and protocol in self.validation
                    and self.validation[protocol].held)

    @property
    def rolled(self) -> bool:
        """A grasp-search variant with the hand rolled half a turn about its approach (its
        key ends in R)."""
        match = self._key_match()
        return match is not None and match["rolled"] is not None

    @property
    def preshape_spread(self) -> float | None:
        """A grasp-search variant's pre-shape spread (rad) when its hand starts spread
        otherwise than the run's (its key ends in Pppp, ppp in degrees); None if not."""
        match = self._key_match()
        spread = None if match is None else match["spread"]
        return None if spread is None else math.radians(int(spread))

    def _key_match(self):
        return KEY_PATTERN.fullmatch(self.key) if isinstance(self.key, str) else None

    @property
    def is_grip(self) -> bool:
        """The force-closure grip, not a caging hypothesis."""
        return self.kind == FORCE_CLOSURE

    @property
    def spent_sim_time(self) -> float:
        """Simulated seconds of every finish tried (older records: the kept one's)."""
        return self.sim_time if self.grasp_sim_time is None else self.grasp_sim_time

    def run_cost(self) -> tuple[float, float]:
        """(simulated s, wall s) a Procedure 1 run spent on this hypothesis: every finish
        tried and its escape load (not the benchmark's validations or the cage test)."""
        scores = [self.escape_load] + ([self.alternative.escape_load]
                                       if self.alternative is not None else [])
        sim = self.spent_sim_time + sum(s.simulated_time for s in scores if s is not None)
        wall = (self.wall_time or 0.0) + sum(s.wall_time for s in scores if s is not None)
        if self.alternative is not None:
            wall += self.alternative.wall_time
        return sim, wall

    def confirmation_cost(self) -> float:
        """Simulated seconds of the run's confirmation of this grasp (its pick test, or its
        reference cage test, both halves), 0 if it was not confirmed."""
        if self.confirmed is not None and self.pick_check is not None:
            return float(self.pick_check.simulated_time)
        if self.confirmed is None or self.cage is None:
            return 0.0
        # its JSON keeps each perturbation's end, not the halves' totals
        halves = (self.cage.without_friction, self.cage.with_friction)
        return float(sum(o.end_time or 0.0 for h in halves if h is not None
                         for o in h.outcomes))

    def problems(self) -> list[str]:
        """What makes the record impossible, for records read from a file people can edit
        (an import): a key that is not its loop and segment, numbers that are not finite,
        negative durations, linking beyond :data:`MAX_LINKING`, an escape load below 0.
        Empty for every record Procedure 1 writes."""
        out = []
        match = self._key_match()
        if self.is_grip or self.key == FORCE_CLOSURE_KEY:
            if self.key != FORCE_CLOSURE_KEY or not self.is_grip:
                out.append(f"a force-closure grip is keyed {FORCE_CLOSURE_KEY}, and only it")
        elif match is None:
            out.append(f"key {self.key!r} is not LxxSyyy")
        elif (int(match["loop"]) != self.loop
              or (None if match["segment"] == "---" else int(match["segment"])) != self.segment):
            out.append(f"key {self.key} is not loop {self.loop}, segment {self.segment}")
        elif match["turned"] is not None and self.approach_deg is not None and \
                round(self.approach_deg) % 360 != int(match["turned"]):
            out.append(f"key {self.key} is not its approach, {self.approach_deg:g} deg")
        for name in NON_NEGATIVE:
            value = getattr(self, name)
            if value is not None and not _finite(value, minimum=0.0):
                out.append(f"{name} {value!r} is not a finite number >= 0")
        linking = [self.max_linking] if self.max_linking is not None else []
        if isinstance(self.linking, list):
            linking += self.linking
        if any(_finite(v) and abs(v) > MAX_LINKING for v in linking):
            out.append(f"linking {max(abs(v) for v in linking if _finite(v)):g} is beyond "
                       f"{MAX_LINKING:g}, more than a hand links a loop")
        if self.escape_load is not None and not _finite(self.escape_load.g, minimum=0.0):
            out.append(f"escape load {self.escape_load.g!r} is not a finite number >= 0")
        return out

    # -- JSON ---------------------------------------------------------------------------
    @classmethod
    def from_json(cls, doc: dict) -> HypothesisRecord:
        known = {f.name for f in fields(cls)} - {"extra", "layout"}
        values = {k: v for k, v in doc.items() if k in known}
        values["escape_load"] = EscapeLoad.from_json(doc.get("escape_load"))
        values["alternative"] = AlternativeFinish.from_json(doc.get("alternative"))
        values["cage"] = None if doc.get("cage") is None else CageTest.from_json(doc["cage"])
        if doc.get("pick_check") is not None:
            values["pick_check"] = ProtocolResult.from_json(doc["pick_check"], "pick")
        if doc.get("validation") is not None:
            values["validation"] = {name: ProtocolResult.from_json(v, name)
                                    for name, v in doc["validation"].items()}
        values.setdefault("segment", None)
        values["failed"] = bool(doc.get("failed", False))
        return cls(**values, extra={k: v for k, v in doc.items() if k not in known},
                   layout=tuple(doc))

    def to_json(self) -> dict:
        """The record's JSON, in the layout records have (a record read back keeps its own)."""
        default = self._default_layout()
        layout = self.layout or default
        out = {}
        for name in layout:
            out[name] = self.extra[name] if name in self.extra else self._json_value(name)
        for name in default:  # set since it was read back
            if name not in out and getattr(self, name) is not None:
                out[name] = self._json_value(name)
        for name, value in self.extra.items():
            out.setdefault(name, value)
        return out

    def _default_layout(self) -> tuple[str, ...]:
        if self.failed:
            return ("key", "loop", "segment", "accepted", "failed", "reason", "max_linking")
        if not self.simulated:
            head = ("key", "loop", "segment", "accepted", "reason")
            return head + (("start_pose",) if self.start_pose is not None else ())
        tail = [name for name in ("finish", "escape_load", "alternative", "grasp_sim_time",
                                  "cage", "validation", "pick_check", "confirmed", "kind",
                                  "grip", "hand", "path")
                if getattr(self, name) is not None]
        return GRASP_FIELDS + ("key", "accepted", "reason", *tail)

    def _json_value(self, name: str):
        value = getattr(self, name)
        if name == "validation" and value is not None:
            return {k: v.to_json() for k, v in value.items()}
        if hasattr(value, "to_json"):
            return value.to_json()
        return value

    @classmethod
    def of_grasp(cls, grasp, *, key: str, finish: str) -> HypothesisRecord:
        """The record of a finished grasp (a ``GraspResult``: its fields by name)."""
        values = {name: getattr(grasp, name) for name in GRASP_FIELDS}
        hand = getattr(grasp, "hand", None)
        return cls(key=key, accepted=True, finish=finish, **values,
                   hand=None if hand == NAMELESS_HAND else hand, path=getattr(grasp, "path", None))


def _finite(value, minimum: float = -math.inf) -> bool:
    """A real number (not a bool), finite and at least ``minimum``."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and value >= minimum)
