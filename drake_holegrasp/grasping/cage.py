"""The physics cage test's perturbations and escape rule (maths only; the
simulation is drake_holegrasp.sim.cage_diagram).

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

from dataclasses import dataclass, field, replace

import numpy as np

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
    """

    name: str
    force: tuple = (0.0, 0.0, 0.0)
    impulse: tuple = (0.0,) * 6
    impulse_time: float = 0.02
    shake_amplitude: tuple = (0.0, 0.0, 0.0)
    shake_frequency: float = 3.0
    ramp: float = 0.0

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
        """(3,) base offset in the start frame at time t."""
        phase = np.sin(2 * np.pi * self.shake_frequency * t)
        return np.asarray(self.shake_amplitude, float) * phase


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


@dataclass
class CageOutcome:
    """Result of one perturbation."""

    name: str
    friction: bool
    caged: bool
    escape_time: float | None
    displacement: float  # of the centre of mass (m), for information
    loop_to_palm: float  # nearest loop point to the palm centre at the end (m)
    min_linking: float
    end_time: float | None = None  # when the run stopped (s): escaped, settled or the horizon
    settled: bool = False  # stopped early because the object had come to rest, held
    peak_loop_to_palm: float | None = None  # the farthest the loop got from the palm (m)


@dataclass
class CageResult:
    """All perturbations of one grasp."""

    outcomes: list[CageOutcome] = field(default_factory=list)
    wall_time: float = 0.0

    @property
    def caged_without_friction(self) -> bool:
        return all(o.caged for o in self.outcomes if not o.friction)

    @property
    def caged_with_friction(self) -> bool:
        return all(o.caged for o in self.outcomes if o.friction)

    def to_json(self) -> dict:
        return {"caged_without_friction": self.caged_without_friction,
                "caged_with_friction": self.caged_with_friction,
                "outcomes": [o.__dict__ for o in self.outcomes], "wall_time": self.wall_time}


# -- validation protocols ----------------------------------------------------------
DEXGRASPBENCH_ACCELERATION = 10.0  # m/s^2: the force is this times the object's mass
DEXGRASPBENCH_DURATION = 2.0  # s per direction
DEXGRASPBENCH_FAIL_DISTANCE = 0.10  # m of centre-of-mass travel
# DexGraspBench gives every object the same mass: 100 g on its main branch (30 g in the
# BODex paper's version), whatever its size.
DEXGRASPBENCH_MASS = 0.1  # kg


@dataclass(frozen=True)
class Protocol:
    """A way to validate a final grasp: its perturbations, contact and failure rule.

    Attributes:
        name: "cage" or "dexgraspbench" (the JSON key of its result).
        mu: Coulomb friction between hand and object.
        fingers: "locked" (the worm drives hold the posture) or "motors" (the finger
            drives keep pushing towards closing, ``squeeze`` rad past the grasp).
        perturbations: applied one at a time, each from the grasp's final state.
        duration: simulated seconds per perturbation at most.
        rule: "cage" (fails when the loop leaves the ball of ``escape_radius`` around the
            palm or unlinks from the fingers) or "displacement" (fails when the centre of
            mass travels ``fail_distance`` or more).
        squeeze: finger drive offset past the final proximal angles (motors only): with
            the finger drives' 8 N m/rad that is 1.2 N m, under their 1.8 N m limit.
        mass: the object's mass for this protocol (kg), its inertia scaled to match;
            None: the object's own (its density times its solid's volume).
        time_step: the plant's step (s), the same for both protocols;
            ``benchmarks/validation_speed.py`` compares the verdicts at this step and at a
            coarser one with full-horizon runs.
    """

    name: str
    mu: float
    fingers: str
    perturbations: tuple
    duration: float
    rule: str
    fail_distance: float = DEXGRASPBENCH_FAIL_DISTANCE
    escape_radius: float = 0.15
    min_linking: float = 0.5
    squeeze: float = 0.15
    mass: float | None = None
    time_step: float = 0.004


def cage_protocol(mass: float, seed: int = 0, duration: float = 0.4) -> Protocol:
    """Ours: fingers locked, no friction, :func:`standard_perturbations` (a cage in the
    paper's sense must hold without friction)."""
    return Protocol("cage", 0.0, "locked", tuple(standard_perturbations(mass, seed)),
                    duration, "cage")


def dexgraspbench_protocol(duration: float = DEXGRASPBENCH_DURATION,
                           mass: float | None = DEXGRASPBENCH_MASS) -> Protocol:
    """DexGraspBench's (BODex, Dexonomy) test, in Drake: friction 0.6, the hand holding with
    its motors, the free object (100 g, as DexGraspBench sets every object) pulled along
    +-x, +-y, +-z by 10 m/s^2 times its mass for 2 s each; a grasp fails if the object moves
    10 cm or more. ``mass=None`` uses the object's own mass instead."""
    perturbations = tuple(
        Perturbation(f"pull {n}", force=tuple(DEXGRASPBENCH_ACCELERATION * np.asarray(d, float)))
        for n, d in SIX_DIRECTIONS)
    return Protocol("dexgraspbench", 0.6, "motors", perturbations, duration, "displacement",
                    mass=mass)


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
    return Protocol("escape_load", 0.0, "locked", perturbations, duration, "cage")


@dataclass(frozen=True)
class ValidationParams:
    """The physics tests' settings that a run's records depend on (recorded with the run,
    so a resumed run with other ones is refused rather than mixed).

    Attributes:
        escape_max_load: the escape-load ramps' full load (g).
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

    def escape_load(self) -> Protocol:
        """The escape-load protocol with these settings."""
        return self.rule(escape_load_protocol(self.escape_max_load, self.escape_duration))

    def rule(self, protocol: Protocol) -> Protocol:
        """``protocol`` with these settings' cage rule and time step."""
        return replace(protocol, escape_radius=self.escape_radius,
                       min_linking=self.min_linking, time_step=self.time_step)


def escape_load_of(result: ProtocolResult, protocol: Protocol) -> float:
    """The load (in g) at which the object first escaped under ``protocol``'s ramps; the
    ramps' full load if it never did (a grasp that holds every direction to the end)."""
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


@dataclass
class ProtocolResult:
    """One protocol's outcomes on one grasp.

    Attributes:
        outcomes: those run, in order (a run stops at the first failure: the verdict is
            decided then).
        skipped: perturbations not run because an earlier one failed.
        simulated_time: seconds simulated over all outcomes.
    """

    protocol: str
    outcomes: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    simulated_time: float = 0.0
    wall_time: float = 0.0

    @property
    def held(self) -> bool:
        return bool(self.outcomes) and all(o.caged for o in self.outcomes)

    @property
    def first_failure(self) -> str | None:
        return next((o.name for o in self.outcomes if not o.caged), None)

    def to_json(self) -> dict:
        return {"held": self.held, "first_failure": self.first_failure,
                "outcomes": [o.__dict__ for o in self.outcomes], "skipped": self.skipped,
                "simulated_time": self.simulated_time, "wall_time": self.wall_time}
