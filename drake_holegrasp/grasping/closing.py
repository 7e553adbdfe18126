"""The auto-grasp's settings: how the hand approaches and closes once the controller has
converged (the system is ``systems.AutoGrasp``). No Drake import."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class AutoGraspParams:
    """Settings of the auto-grasp.

    Attributes:
        approach_speed: palm speed along its normal until contact (m/s).
        max_travel: the approach gives up after this far (m).
        close_speed: motor speed while closing (rad/s); the BH8-280's motor closes a
            finger from flat to 140 deg in about a second.
        stall: motor lag (rad) that means the finger is blocked.
        period: update period (s); None: the plant's step (it acts on contacts and motor
            angles, which change only then).

    The speeds trade simulated time against outcomes; ``benchmarks/tuning.py`` measures
    both against slower settings.
    """

    approach_speed: float = 0.15
    max_travel: float = 0.12
    close_speed: float = 2.4
    stall: float = 0.3
    period: float | None = None
