"""The physics tests of a finished grasp, as data: perturbations, protocols and their
rules (maths only; :mod:`.tester` runs them in Drake).

A grasp cages the object if, with the hand frozen, the released object cannot
get away under any of: gravity along six directions, short impulse wrenches,
and a wrist shake, first without friction (a cage must hold without it) and
then with friction. "Get away": the loop leaves a ball around the hand (its
nearest point is farther than the escape radius from the palm centre), or it
unlinks from the fingers (max Gauss linking of the control curves with the
moving loop < 0.5). A ring may slide round through a caging hand: that moves
the object far, but keeps its loop in the hand, so it does not count.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from enum import StrEnum

import numpy as np

from ..errors import check_setting

log = logging.getLogger(__name__)

GRAVITY = 9.81
SIX_DIRECTIONS = (("+x", (1, 0, 0)), ("-x", (-1, 0, 0)), ("+y", (0, 1, 0)),
                  ("-y", (0, -1, 0)), ("+z", (0, 0, 1)), ("-z", (0, 0, -1)))


@dataclass(frozen=True)
class Perturbation:
    """One perturbation of the cage test.

    Attributes:
        name: e.g. "gravity -z", "impulse 2", "shake".
        force: (3,) constant force per unit mass (m/s^2) on the object's centre of mass.
        impulse: (6,) torque (N m) and force (N) applied for ``impulse_time`` at t = 0.
        shake_amplitude: (3,) wrist (base) oscillation amplitude (m); zero for none.
        shake_frequency: Hz.
        ramp: if > 0, ``force`` grows from zero at t = 0 to its full value at t = ramp
            (s), then stays (the escape-load test's slowly rising load).
        lift: the hand's base rises this far (m, along the world's z) over ``lift_time``
            (s), smoothly, then stays there (the pick test's lift).
        shake_after: the wrist shake starts at this time (s).
    """

    name: str
    force: tuple = (0.0, 0.0, 0.0)
    impulse: tuple = (0.0,) * 6
    impulse_time: float = 0.02
    shake_amplitude: tuple = (0.0, 0.0, 0.0)
    shake_frequency: float = 3.0
    ramp: float = 0.0
    lift: float = 0.0
    lift_time: float = 1.0
    shake_after: float = 0.0

    @property
    def moves_hand(self) -> bool:
        """The hand's base moves (a shake or a lift): the object never comes to rest."""
        return bool(np.any(self.shake_amplitude)) or self.lift > 0

    def load_scale(self, t: float) -> float:
        """The share of ``force`` acting at time t (1 without a ramp)."""
        return min(t / self.ramp, 1.0) if self.ramp > 0 else 1.0

    def wrench(self, t: float, mass: float) -> np.ndarray:
        """(6,) torque and force on the object at time t."""
        w = np.zeros(6)
        w[3:] = mass * self.load_scale(t) * np.asarray(self.force, float)
        if t < self.impulse_time:
            w += np.asarray(self.impulse, float)
        return w

    def shake(self, t: float) -> np.ndarray:
        """(3,) base offset in the start frame at time t (zero before ``shake_after``)."""
        if t < self.shake_after:
            return np.zeros(3)
        phase = np.sin(2 * np.pi * self.shake_frequency * (t - self.shake_after))
        return np.asarray(self.shake_amplitude, float) * phase

    def lift_height(self, t: float) -> float:
        """The base's rise (m, world z) at time t: a smoothstep to ``lift``."""
        if self.lift <= 0:
            return 0.0
        s = min(max(t / self.lift_time, 0.0), 1.0)
        return self.lift * s * s * (3 - 2 * s)


def standard_perturbations(mass: float, seed: int = 0, impulses: int = 3) -> list[Perturbation]:
    """Gravity along six directions, ``impulses`` random impulse wrenches, one wrist shake.

    Impulses: 0.02 s of a random force giving the object a 0.5 m/s kick, and a
    random torque, drawn from ``seed`` (so the test is deterministic).
    """
    rng = np.random.default_rng(seed)
    out = [Perturbation(f"gravity {n}", force=tuple(GRAVITY * np.asarray(d, float)))
           for n, d in SIX_DIRECTIONS]
    for k in range(impulses):
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        force = mass * 0.5 / 0.02 * direction
        torque = 0.05 * rng.normal(size=3)
        out.append(Perturbation(f"impulse {k + 1}", force=(0.0, 0.0, -GRAVITY),
                                impulse=tuple(np.r_[torque, force])))
    out.append(Perturbation("shake", force=(0.0, 0.0, -GRAVITY),
                            shake_amplitude=(0.01, 0.01, 0.01)))
    return out


# -- validation protocols ----------------------------------------------------------
DEXGRASPBENCH_ACCELERATION = 10.0  # m/s^2: the force is this times the object's mass
DEXGRASPBENCH_DURATION = 2.0  # s per direction
DEXGRASPBENCH_FAIL_DISTANCE = 0.10  # m of centre-of-mass travel
# DexGraspBench gives every object the same mass: 100 g on its main branch (30 g in the
# BODex paper's version), whatever its size.
DEXGRASPBENCH_MASS = 0.1  # kg


#: The test plant's discrete step (s) of every protocol. ``benchmarks/validation_speed.py``
#: compares the verdicts at this step and at a coarser one.
TEST_TIME_STEP = 0.004


class Fingers(StrEnum):
    """How the hand holds during a test."""

    #: the worm drives hold the posture: every finger joint locked.
    LOCKED = "locked"
    #: the finger drives keep pushing towards closing, ``Protocol.squeeze`` past the grasp.
    MOTORS = "motors"


class Rule(StrEnum):
    """When a test's perturbation has made the grasp fail."""

    #: the loop leaves the ball of ``escape_radius`` around the palm, or unlinks from the
    #: fingers (max abs GLI of the control curves with the moving loop < ``min_linking``).
    CAGE = "cage"
    #: the object's centre of mass travels ``fail_distance`` or more.
    DISPLACEMENT = "displacement"
    #: the pick test's: while the hand lifts, the object lags its rise by more than
    #: ``max_lag`` (left on the table, or falling); after the lift, its centre of mass moves
    #: ``fail_distance`` or more in the hand's base frame (it slips in, or out of, the hand).
    IN_HAND = "in_hand"


@dataclass(frozen=True)
class Protocol:
    """A way to validate a final grasp: its perturbations, contact and failure rule.

    Attributes:
        name: "cage", "escape_load" or "dexgraspbench" (the JSON key of its result).
        mu: Coulomb friction between hand and object.
        fingers: how the hand holds (:class:`Fingers`).
        perturbations: applied one at a time, each from the grasp's final state.
        duration: simulated seconds per perturbation at most.
        rule: when a perturbation has made the grasp fail (:class:`Rule`).
        squeeze: finger drive offset past the final proximal angles (motors only): with
            the finger drives' 8 N m/rad that is 1.2 N m, under their 1.8 N m limit.
        mass: the object's mass for this protocol (kg), its inertia scaled to match;
            None: the object's own (its density times its solid's volume).
        time_step: the plant's step (s), the same for both protocols;
            ``benchmarks/validation_speed.py`` compares the verdicts at this step and at a
            coarser one with full-horizon runs.
        table: the height (m) of a table top under the object, or None: no table.
        max_lag: the in-hand rule's largest lag of the object behind the hand's lift (m).
    """

    name: str
    mu: float
    fingers: Fingers
    perturbations: tuple
    duration: float
    rule: Rule
    fail_distance: float = DEXGRASPBENCH_FAIL_DISTANCE
    escape_radius: float = 0.15
    min_linking: float = 0.5
    squeeze: float = 0.15
    mass: float | None = None
    time_step: float = TEST_TIME_STEP
    table: float | None = None
    max_lag: float = 0.10

    def __post_init__(self):
        # Strings are accepted and stored as the enums (a typo fails here, not mid-run).
        object.__setattr__(self, "fingers", Fingers(self.fingers))
        object.__setattr__(self, "rule", Rule(self.rule))


def cage_protocol(mass: float, seed: int = 0, duration: float = 0.4) -> Protocol:
    """Ours: fingers locked, no friction, :func:`standard_perturbations` (a cage in the
    paper's sense must hold without friction)."""
    return Protocol("cage", 0.0, Fingers.LOCKED, tuple(standard_perturbations(mass, seed)),
                    duration, Rule.CAGE)


#: The reference cage test's friction with it (the second half of :func:`reference_cage`).
REFERENCE_FRICTION = 0.6


def reference_cage(mass: float, seed: int = 0, duration: float = 0.4) -> tuple[Protocol,
                                                                              Protocol]:
    """The reference cage test (``--cage``): :func:`cage_protocol` without friction and again
    with friction 0.6, every perturbation run to its horizon (no early verdicts). Its
    frictionless half is the verdict; the with-friction half is reported beside it."""
    cage = cage_protocol(mass, seed, duration)
    return cage, replace(cage, name="cage_with_friction", mu=REFERENCE_FRICTION)


def dexgraspbench_protocol(duration: float = DEXGRASPBENCH_DURATION,
                           mass: float | None = DEXGRASPBENCH_MASS) -> Protocol:
    """DexGraspBench's (BODex, Dexonomy) test, in Drake: friction 0.6, the hand holding with
    its motors, the free object (100 g, as DexGraspBench sets every object) pulled along
    +-x, +-y, +-z by 10 m/s^2 times its mass for 2 s each; a grasp fails if the object moves
    10 cm or more. ``mass=None`` uses the object's own mass instead."""
    perturbations = tuple(
        Perturbation(f"pull {n}", force=tuple(DEXGRASPBENCH_ACCELERATION * np.asarray(d, float)))
        for n, d in SIX_DIRECTIONS)
    return Protocol("dexgraspbench", 0.6, Fingers.MOTORS, perturbations, duration,
                    Rule.DISPLACEMENT, mass=mass)


#: The pick test (issue 37): lift the closed hand this far (m) over PICK_LIFT_TIME, hold it
#: PICK_HOLD s, then shake the wrist for PICK_SHAKE s. The object must come along: lag the
#: lift by at most PICK_MAX_LAG, half of it (a caging grasp holds loosely: the object sags
#: into the cage as it leaves the table, 2-8 cm on the mugs), and, PICK_SETTLE s after the
#: lift, move at most PICK_FAIL_DISTANCE in the hand.
PICK_LIFT, PICK_LIFT_TIME, PICK_HOLD, PICK_SHAKE = 0.20, 1.0, 2.0, 1.0
PICK_FAIL_DISTANCE = 0.02
PICK_MAX_LAG = 0.10
PICK_SETTLE = 0.5
PICK_SHAKE_AMPLITUDE = (0.01, 0.01, 0.01)  # m, at 3 Hz: the cage test's wrist shake


def pick_protocol(table: float, *, mu: float = REFERENCE_FRICTION,
                  mass: float | None = None) -> Protocol:
    """The pick test, from a table: the hand closed as planned and its motors holding, the
    object resting on the table under gravity with friction ``mu``; the hand lifts
    PICK_LIFT m in PICK_LIFT_TIME s, holds PICK_HOLD s, then shakes PICK_SHAKE s. The grasp
    fails if the object lags the lift by more than PICK_MAX_LAG (it is left on the table,
    or falls), or, once lifted and settled, its centre of mass moves PICK_FAIL_DISTANCE or
    more in the hand's frame (``mass`` None: the object's own)."""
    pick = Perturbation("lift, hold, shake", force=(0.0, 0.0, -GRAVITY), lift=PICK_LIFT,
                        lift_time=PICK_LIFT_TIME, shake_after=PICK_LIFT_TIME + PICK_HOLD,
                        shake_amplitude=PICK_SHAKE_AMPLITUDE)
    return Protocol("pick", mu, Fingers.MOTORS, (pick,),
                    PICK_LIFT_TIME + PICK_HOLD + PICK_SHAKE, Rule.IN_HAND,
                    fail_distance=PICK_FAIL_DISTANCE, mass=mass, table=float(table),
                    max_lag=PICK_MAX_LAG)


#: The escape-load test's largest load, in g, reached at the end of its ramp.
ESCAPE_LOAD_MAX = 4.0
ESCAPE_LOAD_DURATION = 0.4  # s per direction, the cage test's horizon


def escape_load_protocol(max_load: float = ESCAPE_LOAD_MAX,
                         duration: float = ESCAPE_LOAD_DURATION) -> Protocol:
    """The graded cage score's test: as the cage test (no friction, fingers locked, the
    loop must stay in the hand), but a load along each of +-x, +-y, +-z rising from 0 to
    ``max_load`` g over ``duration``. The escape load is the load when the first
    direction lets the object go (:func:`escape_load_of`)."""
    perturbations = tuple(
        Perturbation(f"ramp {n}", force=tuple(max_load * GRAVITY * np.asarray(d, float)),
                     ramp=duration) for n, d in SIX_DIRECTIONS)
    return Protocol("escape_load", 0.0, Fingers.LOCKED, perturbations, duration, Rule.CAGE)


@dataclass(frozen=True)
class ValidationParams:
    """The physics tests' settings that a run's records depend on (recorded with the run,
    so a resumed run with other ones is refused rather than mixed).

    Attributes:
        escape_max_load: the escape-load ramps' full load (in multiples of g).
        escape_duration: each escape-load ramp's length (s).
        escape_radius: the cage rule's ball around the palm (m) the loop must stay in.
        min_linking: the cage rule's smallest abs(GLI) that still counts as linked.
        time_step: the test plant's step (s).
    """

    escape_max_load: float = ESCAPE_LOAD_MAX
    escape_duration: float = ESCAPE_LOAD_DURATION
    escape_radius: float = Protocol.escape_radius
    min_linking: float = Protocol.min_linking
    time_step: float = Protocol.time_step

    def __post_init__(self):
        for name in ("escape_max_load", "escape_duration", "escape_radius", "time_step"):
            check_setting(name, getattr(self, name), minimum=0, above=True)
        check_setting("min_linking", self.min_linking, minimum=0)
        if self.time_step > TEST_TIME_STEP + 1e-12:
            log.warning("validation time_step %g s is coarser than the %g s the physics "
                        "tests' verdicts were checked at (benchmarks/escape_load.py "
                        "--compare-step, benchmarks/validation_speed.py): verdicts may differ",
                        self.time_step, TEST_TIME_STEP)

    def escape_load(self) -> Protocol:
        """The escape-load protocol with these settings."""
        return self.rule(escape_load_protocol(self.escape_max_load, self.escape_duration))

    def rule(self, protocol: Protocol) -> Protocol:
        """``protocol`` with these settings' cage rule and time step."""
        return replace(protocol, escape_radius=self.escape_radius,
                       min_linking=self.min_linking, time_step=self.time_step)


def escape_load_of(result, protocol: Protocol) -> float:
    """The load (in g) at which the object first escaped under ``protocol``'s ramps; the
    ramps' full load if it never did (a grasp that holds every direction to the end).
    ``result``: its :class:`~.results.ProtocolResult`."""
    full = max(float(np.linalg.norm(p.force)) for p in protocol.perturbations) / GRAVITY
    times = [o.escape_time for o in result.outcomes if o.escape_time is not None]
    if not times:
        return full
    pert = protocol.perturbations[0]
    return round(full * pert.load_scale(min(times)), 6)


def is_settled(speed: np.ndarray, angular_speed: np.ndarray, speed_limit: float = 0.005,
               angular_limit: float = 0.05) -> bool:
    """Whether an object under a constant load has come to rest: its last samples of
    speed (m/s) and angular speed (rad/s), shapes (k,), all below the limits.

    A held object at rest under a constant force and a held hand is at an equilibrium
    of the simulated system, so its verdict cannot change any more.
    """
    return bool(len(speed) and np.all(np.asarray(speed) < speed_limit)
                and np.all(np.asarray(angular_speed) < angular_limit))
