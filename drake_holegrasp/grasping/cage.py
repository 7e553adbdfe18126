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

from dataclasses import dataclass, field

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
    """

    name: str
    force: tuple = (0.0, 0.0, 0.0)
    impulse: tuple = (0.0,) * 6
    impulse_time: float = 0.02
    shake_amplitude: tuple = (0.0, 0.0, 0.0)
    shake_frequency: float = 3.0

    def wrench(self, t: float, mass: float) -> np.ndarray:
        """(6,) torque and force on the object at time t."""
        w = np.zeros(6)
        w[3:] = mass * np.asarray(self.force, float)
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
