"""AutoGrasp: after the controller converges, approach along the palm normal until
contact, then close the fingers one by one until they stall on the object, on the
hand itself, or at their limit (GraspIt's auto-grasp, as the paper uses)."""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem

from ..grasping.closing import AutoGraspParams
from ..hand.layout import MOTOR_INDEX, SPREAD_INDEX, STATE_SIZE
from ..hand.plant import Hand
from .hand_state_reader import HandStateReader

__all__ = ["AutoGrasp", "AutoGraspParams", "Phase"]


class Phase(IntEnum):
    """Where a grasp run is: :class:`AutoGrasp`'s ``phase`` output, and the ``phase`` of a
    ``GraspResult`` and its record (by name, e.g. ``"DONE"``).

    Example:
        >>> Phase(5).name, Phase["CLOSE_F2"].value
        ('DONE', 3)
    """

    #: the controller drives the hand: its desired state is passed through
    TRACKING = 0
    #: the controller has converged: the palm advances along its normal until a contact
    #: or ``max_travel``
    APPROACH = 1
    #: finger F1 closes until its motor stalls or reaches its limit
    CLOSE_F1 = 2
    #: then F2
    CLOSE_F2 = 3
    #: then F3
    CLOSE_F3 = 4
    #: every finger closed and the hand settled: the grasp is final
    DONE = 5
    #: every finger closes at once, each until its motor stalls or reaches its limit
    #: (``AutoGraspParams.close_together``)
    CLOSE_ALL = 6


class AutoGrasp(LeafSystem):
    """Approach, then close F1, F2, F3 in turn (or all at once: ``close_together``, the
    palm following the fingertips with ``level_tips``).

    A finger closes like the BH8-280's ``close`` command: its motor runs until
    it stalls (the commanded angle leads the motor's real angle by ``stall``)
    or reaches its limit. Through the TorqueSwitch, a proximal link that meets
    the object stops there and the distal link wraps on. The stalled motor
    keeps its lead, so the finger keeps squeezing.

    .. pydrake_system::

        name: AutoGrasp
        input_ports:
        - p_command
        - converged
        - plant_state
        - start_pose
        - contact_results
        - motor_position
        output_ports:
        - motor_command
        - done
        - phase

    Input ports:
        p_command: (10,) the controller's p (passed through while tracking).
        converged: (1,) the controller's convergence flag.
        plant_state: the plant's full state.
        start_pose: AbstractValue[RigidTransform], X_WS of this run (optional; see
            HandStateReader).
        contact_results: AbstractValue[ContactResults] from the plant.
        motor_position: (3,) the finger motors' real angles (TorqueSwitch).
    Output ports:
        motor_command: (10,) to the hand's TorqueSwitch.
        done: (1,) 1.0 when every finger has closed.
        phase: (1,) the current Phase.

    Args:
        hand: hand handles.
        object_geometries: collision GeometryIds of the object.
        period: update period (s).
        params: AutoGraspParams.
    """

    def __init__(self, hand: Hand, object_geometries, *, period: float,
                 params: AutoGraspParams | None = None, obstacle_geometries=()):
        super().__init__()
        self._hand = hand
        plant = hand.plant
        self._nq = plant.num_positions()
        self._object = set(object_geometries)
        self._obstacles = set(obstacle_geometries)
        self._hand_geoms = set()
        self._finger_geoms = []
        for f in ("f1", "f2", "f3"):
            ids = set()
            for link in ("proximal", "distal", "tip"):  # a tip link where the hand has one
                if plant.HasBodyNamed(f"{f}_{link}_link", hand.instance):
                    ids |= set(plant.GetCollisionGeometriesForBody(
                        plant.GetBodyByName(f"{f}_{link}_link", hand.instance)))
            self._finger_geoms.append(ids)
            self._hand_geoms |= ids
        self._hand_geoms |= set(plant.GetCollisionGeometriesForBody(
            plant.GetBodyByName(hand.spec.palm_body, hand.instance)))
        self._lower, self._upper = hand.spec.state_lower, hand.spec.state_upper
        self.params = params = params or AutoGraspParams()
        self._approach_step = params.approach_speed * period
        self._close_step = params.close_speed * period
        self._reach = {}  # level_tips: (angles, reach) by pre-shape spread
        # State: [phase, p_cmd (10), travel].
        self._state = self.DeclareDiscreteState(np.r_[0.0, np.zeros(STATE_SIZE), 0.0])
        self._p_in = self.DeclareVectorInputPort("p_command", STATE_SIZE)
        self._converged = self.DeclareVectorInputPort("converged", 1)
        self._reader = HandStateReader(self, hand)
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._motor = self.DeclareVectorInputPort("motor_position", 3)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "motor_command", STATE_SIZE, self._out_command,
            prerequisites_of_calc={self.xd_ticket(), self._p_in.ticket()})
        self.DeclareVectorOutputPort("done", 1, self._out_done,
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("phase", 1, self._out_phase,
                                     prerequisites_of_calc={self.xd_ticket()})

    # -- contact bookkeeping ---------------------------------------------------
    @staticmethod
    def _contacts_with(results: ContactResults, geometries: set):
        """Each hydroelastic contact surface with one of ``geometries``: (surface, its
        geometry pair)."""
        for i in range(results.num_hydroelastic_contacts()):
            s = results.hydroelastic_contact_info(i).contact_surface()
            pair = {s.id_M(), s.id_N()}
            if pair & geometries:
                yield s, pair

    def _object_contacts(self, results: ContactResults):
        """Each hydroelastic contact surface with the object: (surface, its geometry pair)."""
        return self._contacts_with(results, self._object)

    def touching(self, results: ContactResults) -> tuple[bool, list[bool]]:
        """(any hand part touches the object, per-finger contact with the object)."""
        fingers = [False, False, False]
        any_contact = False
        for _, pair in self._object_contacts(results):
            any_contact |= bool(pair & self._hand_geoms)
            for k in range(3):
                fingers[k] |= bool(pair & self._finger_geoms[k])
        return any_contact, fingers

    def touching_obstacle(self, results: ContactResults) -> bool:
        """Whether any hand part touches an obstacle (the table)."""
        return any(pair & self._hand_geoms
                   for _, pair in self._contacts_with(results, self._obstacles))

    def object_contact_points(self, results: ContactResults) -> np.ndarray:
        """(k, 3) world centroids of the hand's contact patches with the object."""
        return np.reshape([s.centroid() for s, pair in self._object_contacts(results)
                           if pair & self._hand_geoms], (-1, 3))

    def _update(self, context, discrete_state) -> None:
        xd = context.get_discrete_state(self._state).get_value().copy()
        phase = Phase(int(xd[0]))
        p_cmd, travel = xd[1:1 + STATE_SIZE], xd[-1]
        if phase == Phase.DONE:
            return
        x = self._reader.plant_state.Eval(context)
        if phase == Phase.TRACKING:
            if self._converged.Eval(context)[0] < 0.5:
                return
            measured = self._hand.state_from_positions(x[: self._nq])
            measured[MOTOR_INDEX] = self._motor.Eval(context)
            phase, p_cmd, travel = Phase.APPROACH, measured, 0.0
        results = self._contacts.Eval(context)
        any_contact, _ = self.touching(results)
        if phase == Phase.APPROACH:
            # a guarded move: it ends at the first contact, with the object or the table
            if any_contact or travel >= self.params.max_travel or (
                    self._obstacles and self.touching_obstacle(results)):
                phase = Phase.CLOSE_ALL if self.params.close_together else Phase.CLOSE_F1
            else:
                p_cmd[:3] += self._approach_step * self._approach_direction(context)
                travel += self._approach_step
        if Phase.CLOSE_F1 <= phase <= Phase.CLOSE_F3:
            k = int(phase) - int(Phase.CLOSE_F1)
            i = MOTOR_INDEX[k]
            stalled = p_cmd[i] - self._motor.Eval(context)[k] > self.params.stall
            if stalled or p_cmd[i] >= self._upper[i] - 1e-9:
                phase = Phase(int(phase) + 1)
            else:
                p_cmd[i] = min(p_cmd[i] + self._close_step, self._upper[i])
        if phase == Phase.CLOSE_ALL:
            before = self._reach_at(p_cmd)
            phase = self._close_all(p_cmd, self._motor.Eval(context))
            if self.params.level_tips:
                p_cmd[:3] += (before - self._reach_at(p_cmd)) * self._approach_direction(context)
        p_cmd = np.clip(p_cmd, self._lower, self._upper)
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([[float(phase)], p_cmd, [travel]]))

    def _approach_direction(self, context) -> np.ndarray:
        """(3,) the palm normal in the start frame (the approach's direction in p)."""
        _, normal = self._hand.palm_centre_and_normal(self._reader.hand_context(context))
        return self._reader.start(context).rotation().inverse().multiply(normal)

    def _close_all(self, p_cmd: np.ndarray, motor: np.ndarray) -> Phase:
        """Advance (in place) every finger whose motor neither stalls nor is at its limit;
        DONE when none is left to advance."""
        moving = False
        for k, i in enumerate(MOTOR_INDEX):
            if p_cmd[i] - motor[k] > self.params.stall or p_cmd[i] >= self._upper[i] - 1e-9:
                continue
            p_cmd[i] = min(p_cmd[i] + self._close_step, self._upper[i])
            moving = True
        return Phase.CLOSE_ALL if moving else Phase.DONE

    def _reach_at(self, p_cmd: np.ndarray) -> float:
        """The hand's reach along its palm normal at the commanded pre-shape spread and mean
        motor angle (level_tips; the profile is computed once per spread, 1 deg apart)."""
        if not self.params.level_tips:
            return 0.0
        spread = round(float(p_cmd[SPREAD_INDEX]), 6)
        if spread not in self._reach:
            upper = float(self._upper[MOTOR_INDEX].max())
            angles = np.linspace(0.0, upper, int(np.ceil(np.rad2deg(upper))) + 1)
            scratch = self._hand.plant.CreateDefaultContext()
            self._reach[spread] = (angles, self._hand.reach_profile(scratch, angles, spread))
        angles, reach = self._reach[spread]
        return float(np.interp(p_cmd[MOTOR_INDEX].mean(), angles, reach))

    def _out_command(self, context, output: BasicVector) -> None:
        xd = context.get_discrete_state(self._state).get_value()
        if int(xd[0]) == Phase.TRACKING:
            output.SetFromVector(self._p_in.Eval(context))
        else:
            output.SetFromVector(xd[1:1 + STATE_SIZE])

    def _out_done(self, context, output: BasicVector) -> None:
        xd = context.get_discrete_state(self._state).get_value()
        output.SetFromVector([1.0 if int(xd[0]) == Phase.DONE else 0.0])

    def _out_phase(self, context, output: BasicVector) -> None:
        output.SetFromVector([context.get_discrete_state(self._state).get_value()[0]])
