"""JacobianTransposeController: p <- p + alpha J^T W (g_t - Gamma), as a discrete system."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..grasping.task_map import ControllerParams, jacobian_transpose_step
from ..hand.layout import STATE_SIZE
from ..hand.plant import Hand


class JacobianTransposeController(LeafSystem):
    """The paper's controller (Eq. 4-5) driving the hand's desired state.

    Discrete state: p (10), then the iteration count, then the last
    ``window + 1`` winding sums. Each period: p <- step(p); with
    ``params.tracking_band`` the target p is kept that close to the measured hand
    state so contact does not wind it up. Convergence: the winding sum rose less than
    ``min_increase`` over the last ``window`` iterations, or ``max_iterations``.

    .. pydrake_system::

        name: JacobianTransposeController
        input_ports:
        - gamma
        - jacobian
        - hand_state
        output_ports:
        - converged
        - p_command

    Input ports:
        gamma: (5,); jacobian: AbstractValue[(5, 10)]; hand_state: (10,) measured p.
    Output ports:
        p_command: (10,) the controller's p: the base pose and the four motor
            commands (to AutoGrasp, then the hand's TorqueSwitch).
        converged: (1,) 1.0 once converged.

    Args:
        hand: hand handles.
        p0: initial p (10,): the start pose (zeros) with the finger pre-shape.
        params: ControllerParams.
        period: update period (s) (a run's: ``GraspConfig.periods()``).
    """

    def __init__(self, hand: Hand, *, period: float, p0=None,
                 params: ControllerParams | None = None):
        super().__init__()
        self.params = params or ControllerParams()
        self._lower, self._upper = hand.spec.state_lower, hand.spec.state_upper
        band = self.params.tracking_band
        self._band = (None if band is None
                      else np.r_[np.full(3, band[0]), np.full(STATE_SIZE - 3, band[1])])
        w = self.params.window
        p0 = np.zeros(STATE_SIZE) if p0 is None else np.asarray(p0, float)
        initial = np.r_[p0, 0.0, np.full(w + 1, np.nan)]
        self._state = self.DeclareDiscreteState(initial)
        self._gamma = self.DeclareVectorInputPort("gamma", 5)
        self._jacobian = self.DeclareAbstractInputPort("jacobian", _abstract_matrix())
        self._hand_state = self.DeclareVectorInputPort("hand_state", STATE_SIZE)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("converged", 1, self._out_converged,
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("p_command", STATE_SIZE, self._out_target,
                                     prerequisites_of_calc={self.xd_ticket()})

    def is_converged(self, xd: np.ndarray) -> bool:
        k = int(xd[STATE_SIZE])
        if k >= self.params.max_iterations:
            return True
        hist = xd[STATE_SIZE + 1:]
        if k <= self.params.window:
            return False
        newest, oldest = hist[k % len(hist)], hist[(k - self.params.window) % len(hist)]
        return bool(newest - oldest < self.params.min_increase)

    def _update(self, context, discrete_state) -> None:
        xd = context.get_discrete_state(self._state).get_value().copy()
        if self.is_converged(xd):
            return
        gamma = self._gamma.Eval(context)
        jac = self._jacobian.Eval(context)
        measured = self._hand_state.Eval(context)
        p = xd[:STATE_SIZE]
        p_new = jacobian_transpose_step(p, gamma, jac, self.params, lower=self._lower,
                                        upper=self._upper)
        if self._band is not None:
            p_new = np.clip(p_new, measured - self._band, measured + self._band)
        k = int(xd[STATE_SIZE]) + 1
        hist = xd[STATE_SIZE + 1:]
        hist[k % len(hist)] = gamma[0] + gamma[1]
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([p_new, [float(k)], hist]))

    def _out_converged(self, context, output: BasicVector) -> None:
        xd = context.get_discrete_state(self._state).get_value()
        output.SetFromVector([1.0 if self.is_converged(xd) else 0.0])

    def _out_target(self, context, output: BasicVector) -> None:
        output.SetFromVector(context.get_discrete_state(self._state).get_value()[:STATE_SIZE])

    def iterations(self, context) -> int:
        return int(context.get_discrete_state(self._state).get_value()[STATE_SIZE])


def _abstract_matrix():
    from pydrake.common.value import AbstractValue

    return AbstractValue.Make(np.zeros((5, STATE_SIZE)))
