"""TorqueSwitch: a hand's four motor commands -> the plant's joint targets."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..hand.layout import MOTOR_INDEX, STATE_SIZE
from ..hand.plant import Hand
from ..hand.transmission import (
    TorqueSwitchParams,
    joint_targets,
    motor_angles,
    motor_step,
    switch_update,
)


class TorqueSwitch(LeafSystem):
    """The hand's transmission: one motor per finger drives both of its links.

    While a finger's clutch is engaged its distal target is a third of its
    proximal; once the proximal link is blocked (the torque its PD asks for
    passes the breakaway torque) the proximal is held and the same motor turns
    the distal alone (``drake_holegrasp.hand.transmission``).

    .. pydrake_system::

        name: TorqueSwitch
        input_ports:
        - motor_command
        - plant_state
        output_ports:
        - desired_state
        - motor_position
        - engaged

    The finger motors move towards their commands at the motor's top speed;
    the base pose and the spread pass straight through.

    Input ports:
        motor_command: (10,) the commanded p (base pose, spread, three motors).
        plant_state: the plant's full state [q, v].
    Output ports:
        desired_state: for the plant's desired-state port of the hand.
        motor_position: (3,) where each finger's motor really is, from its joints
            (it lags the command when the finger is blocked).
        engaged: (3,) 1.0 while a finger's clutch is engaged.

    Args:
        hand: hand handles.
        params: TorqueSwitchParams.
        period: update period of the motors and clutches (s).
        motor_initial: (3,) the motor angles at the start (the hand's initial fingers).
    """

    def __init__(self, hand: Hand, *, period: float,
                 params: TorqueSwitchParams | None = None, motor_initial=(0.0, 0.0, 0.0)):
        super().__init__()
        self._hand = hand
        self.params = params or TorqueSwitchParams.for_hand(hand.spec)
        self._period = period
        plant = hand.plant
        self._nq = plant.num_positions()
        # Discrete state: engaged (3), breakaway angle (3), motor angle (3).
        self._state = self.DeclareDiscreteState(
            np.r_[np.ones(3), np.zeros(3), np.asarray(motor_initial, float)])
        self._command = self.DeclareVectorInputPort("motor_command", STATE_SIZE)
        self._plant_state = self.DeclareVectorInputPort(
            "plant_state", plant.num_positions() + plant.num_velocities())
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        n_act = len(hand.actuator_order)
        self.DeclareVectorOutputPort(
            "desired_state", 2 * n_act, self._out_desired,
            prerequisites_of_calc={self.xd_ticket(), self._command.ticket()})
        self.DeclareVectorOutputPort(
            "motor_position", 3, self._out_motor,
            prerequisites_of_calc={self.xd_ticket(), self._plant_state.ticket()})
        self.DeclareVectorOutputPort("engaged", 3, self._out_engaged,
                                     prerequisites_of_calc={self.xd_ticket()})

    def _clutch(self, context) -> tuple[np.ndarray, np.ndarray]:
        xd = context.get_discrete_state(self._state).get_value()
        return xd[:3] > 0.5, xd[3:6].copy()

    def _joints(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = self._plant_state.Eval(context)
        q, v = x[: self._nq], x[self._nq:]
        hand = self._hand
        return q[hand.q_index[MOTOR_INDEX]], v[hand.proximal_v_index], hand.distal_angles(q)

    def _update(self, context, discrete_state) -> None:
        engaged, m_b = self._clutch(context)
        motor = context.get_discrete_state(self._state).get_value()[6:]
        motor = motor_step(motor, self._command.Eval(context)[MOTOR_INDEX], self._period,
                           self.params)
        q_prox, v_prox, _ = self._joints(context)
        engaged, m_b = switch_update(motor, q_prox, v_prox, engaged, breakaway_angle=m_b,
                                     params=self.params)
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([engaged.astype(float), m_b, motor]))

    def _out_desired(self, context, output: BasicVector) -> None:
        engaged, m_b = self._clutch(context)
        p = self._command.Eval(context).copy()
        motor = context.get_discrete_state(self._state).get_value()[6:]
        proximal, distal = joint_targets(motor, engaged, m_b, self.params)
        p[MOTOR_INDEX] = proximal
        output.SetFromVector(self._hand.desired_state(p, distal=distal))

    def _out_motor(self, context, output: BasicVector) -> None:
        engaged, m_b = self._clutch(context)
        q_prox, _, q_dist = self._joints(context)
        output.SetFromVector(motor_angles(q_prox, q_dist, engaged, m_b, params=self.params))

    def _out_engaged(self, context, output: BasicVector) -> None:
        output.SetFromVector(self._clutch(context)[0].astype(float))
