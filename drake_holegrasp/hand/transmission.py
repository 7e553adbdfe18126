"""A finger transmission: one motor, two links, and the TorqueSwitch (the BH8-280's; another
hand's ratios and limits come from its HandSpec, ``TorqueSwitchParams.for_hand``).

Plain numpy; the Drake system that applies it is
``drake_holegrasp.systems.torque_switch.TorqueSwitch``.

Each finger's motor angle m is measured in proximal-joint radians (while the
clutch is engaged, the proximal joint turns with m one to one). The proximal
is geared 125:1 and the distal 93.75:1, so per unit of m the distal link turns
125 / 93.75 = 4/3 in absolute terms, that is 1/3 relative to the proximal link:

* engaged: proximal = m, distal = m / 3;
* once the proximal link is blocked (the torque it needs passes the
  TorqueSwitch's breakaway torque), the clutch slips at that torque: the
  proximal stays where it is, pressed with that torque, and the motor goes on
  turning the distal alone, by 4/3 per unit of m, until it too is blocked or
  at its limit;
* opening the motor back past the angle where it broke away engages the
  clutch again.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .spec import BARRETT, HandSpec

# The BH8-280's PD gains (kp, kd) of every finger joint's drive: the plant's actuators use
# them, and the TorqueSwitch estimates the proximal torque with them.
FINGER_GAINS = BARRETT.finger_gains
# Per unit of motor travel after breakaway, the BH8-280's distal turns 125 / 93.75 = 4/3.
DISTAL_ALONE_RATIO = BARRETT.distal_alone_ratio
# The clutch re-engages when the motor opens this far back past the breakaway angle.
REENGAGE_MARGIN = 0.02  # rad


@dataclass(frozen=True)
class TorqueSwitchParams:
    """Parameters of the TorqueSwitch.

    Attributes:
        breakaway_torque: proximal joint torque (N m) at which the clutch slips.
            The BH8-280's fingers push about 15 N at the tip (1.8 N m); the
            switch is set to slip at a third of that, so the proximal link
            holds the object firmly before the distal wraps on.
        kp, kd: the proximal joint's PD gains, used to estimate its torque (those of
            the plant's finger drives by default).
        max_speed: the motor's top speed (rad/s of proximal travel); the BH8-280
            closes a finger from flat to 140 deg in about a second. A command
            further away is reached at this speed, so a step command does not
            read as a blocked link.
        distal_ratio: distal / proximal while engaged (the BH8-280's 1/3), or one per finger.
        distal_alone_ratio: the distal's turn per unit of motor once broken away (4/3).
        distal_upper: (3,) each distal joint's upper limit (rad; the lower is 0).

    Another hand's values: :meth:`for_hand`.
    """

    breakaway_torque: float = BARRETT.breakaway_torque
    kp: float = FINGER_GAINS[0]
    kd: float = FINGER_GAINS[1]
    max_speed: float = 2.5
    distal_ratio: float | tuple[float, float, float] = BARRETT.distal_ratio[0]
    distal_alone_ratio: float = BARRETT.distal_alone_ratio
    distal_upper: tuple[float, float, float] = field(default=BARRETT.distal_upper)

    @classmethod
    def for_hand(cls, hand: HandSpec, **changes) -> TorqueSwitchParams:
        """The transmission of that hand (``changes`` override any field)."""
        values = dict(breakaway_torque=hand.breakaway_torque, kp=hand.finger_gains[0],
                      kd=hand.finger_gains[1], distal_ratio=tuple(hand.distal_ratio),
                      distal_alone_ratio=hand.distal_alone_ratio,
                      distal_upper=tuple(hand.distal_upper))
        return cls(**{**values, **changes})


def motor_step(motor: np.ndarray, command: np.ndarray, dt: float,
               params: TorqueSwitchParams) -> np.ndarray:
    """(3,) the motor angles after ``dt`` s of moving towards the command at top speed."""
    step = params.max_speed * dt
    return np.asarray(motor, float) + np.clip(np.asarray(command) - motor, -step, step)


def proximal_torque(command: np.ndarray, q: np.ndarray, v: np.ndarray,
                    params: TorqueSwitchParams) -> np.ndarray:
    """(3,) the torque each proximal PD asks for: kp (m - q) - kd v."""
    return params.kp * (np.asarray(command) - q) - params.kd * np.asarray(v)


def joint_targets(motor: np.ndarray, engaged: np.ndarray, breakaway_angle: np.ndarray,
                  params: TorqueSwitchParams) -> tuple[np.ndarray, np.ndarray]:
    """Proximal and distal joint targets for the motor angles.

    Args:
        motor: (3,) motor angles (rad, in proximal-joint units).
        engaged: (3,) bool, the clutch state of each finger.
        breakaway_angle: (3,) motor angle at which each disengaged finger broke away.

    Returns:
        (proximal (3,), distal (3,)) joint targets; the distal within its range.
    """
    motor = np.asarray(motor, float)
    m_b = np.asarray(breakaway_angle, float)
    proximal = np.where(engaged, motor, m_b)
    ratio, alone = np.asarray(params.distal_ratio, float), params.distal_alone_ratio
    distal = np.where(engaged, ratio * motor, ratio * m_b + alone * (motor - m_b))
    return proximal, np.clip(distal, 0.0, np.asarray(params.distal_upper, float))


def motor_angles(q_proximal: np.ndarray, q_distal: np.ndarray, engaged: np.ndarray,
                 breakaway_angle: np.ndarray, *, params: TorqueSwitchParams) -> np.ndarray:
    """(3,) where each motor really is, from the joint angles (the inverse of joint_targets)."""
    m_b = np.asarray(breakaway_angle, float)
    ratio = np.asarray(params.distal_ratio, float)
    alone = m_b + ((np.asarray(q_distal) - ratio * m_b)
                   / params.distal_alone_ratio)
    return np.where(engaged, q_proximal, alone)


def switch_update(motor: np.ndarray, q_proximal: np.ndarray, v_proximal: np.ndarray,
                  engaged: np.ndarray, *, breakaway_angle: np.ndarray,
                  params: TorqueSwitchParams) -> tuple[np.ndarray, np.ndarray]:
    """The clutch states after one step.

    A finger breaks away when its proximal torque passes the breakaway torque
    while closing; it engages again when the motor opens back past the angle
    where it broke away.

    Returns:
        (engaged (3,) bool, breakaway_angle (3,)).
    """
    engaged = np.asarray(engaged, bool).copy()
    m_b = np.asarray(breakaway_angle, float).copy()
    tau = proximal_torque(motor, q_proximal, v_proximal, params)
    breaks = engaged & (tau > params.breakaway_torque)
    m_b[breaks] = np.asarray(motor, float)[breaks]
    engaged[breaks] = False
    rejoin = ~engaged & (np.asarray(motor) < m_b - REENGAGE_MARGIN)
    engaged[rejoin] = True
    return engaged, m_b
