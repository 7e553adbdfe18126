"""The auto-grasp's settings: how the hand approaches and closes once the controller has
converged (the system is ``systems.AutoGrasp``). No Drake import."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import SettingError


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
        close_together: close every finger at once, each until it stalls or reaches its
            limit (the BH8-280's ``close`` command, GraspIt!'s auto-grasp), instead of one
            after another as the paper's auto-grasp does. A light object on a table is
            pushed away by a finger closing alone; closed together, the fingers meet it
            from both sides.
        level_tips: with ``close_together``, the palm follows the fingertips along its
            normal as they close, so that the hand's reach along it stays where the approach
            left it (``Hand.reach_profile`` at the mean motor angle): past the BH8-280's
            deepest reach closing lifts the tips, and over a table they would ride over a
            flat object's top instead of pinching its sides (tips kept level on the table,
            as a robot picks a washer).

    The speeds trade simulated time against outcomes; ``benchmarks/tuning.py`` measures
    both against slower settings.
    """

    approach_speed: float = 0.15
    max_travel: float = 0.12
    close_speed: float = 2.4
    stall: float = 0.3
    period: float | None = None
    close_together: bool = False
    level_tips: bool = False

    def __post_init__(self):
        if self.level_tips and not self.close_together:
            raise SettingError("auto_grasp.level_tips keeps the fingertips level while every "
                               "finger closes at once: set auto_grasp.close_together too")
