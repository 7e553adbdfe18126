"""TopologyCoordinates: hand state + target segment -> Gamma = (w1, w2, d, c, r) and J."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from ..grasping.distance import MeshDistanceField
from ..grasping.task_map import COLLISION_INFLUENCE, task_map
from ..hand.layout import STATE_SIZE
from ..hand.plant import Hand
from .hand_state_reader import HandStateReader
from .segment_selector import PLACEHOLDER_SEGMENT


class TopologyCoordinates(LeafSystem):
    """The paper's task map evaluated on the plant's current hand configuration.

    .. pydrake_system::

        name: TopologyCoordinates
        input_ports:
        - plant_state
        - start_pose
        - segment
        output_ports:
        - gamma
        - jacobian
        - hand_state

    Input ports:
        plant_state: the plant's full state [q, v].
        start_pose: AbstractValue[RigidTransform], X_WS of this run (optional; see
            HandStateReader).
        segment: AbstractValue[SegmentFrame] (the target).
    Output ports:
        gamma: (5,) w1, w2, d, c, r.
        jacobian: AbstractValue[(5, 10) array], d gamma / d p.
        hand_state: (10,) the measured p.

    Args:
        hand: the hand handles (its plant is used for kinematics).
        distance: the distance field of the object (or of what the robot sees of it) in
            world coordinates, for the collision potential; None: no collision term.
        influence: collision potential range (m).
    """

    def __init__(self, hand: Hand, distance: MeshDistanceField | None,
                 influence: float = COLLISION_INFLUENCE):
        super().__init__()
        self._hand, self._distance, self._influence = hand, distance, influence
        self._reader = HandStateReader(self, hand)
        self._segment = self.DeclareAbstractInputPort(
            "segment", AbstractValue.Make(PLACEHOLDER_SEGMENT))
        self._cache = self.DeclareCacheEntry(
            "gamma_and_jacobian",
            ValueProducer(
                allocate=lambda: AbstractValue.Make((np.zeros(5), np.zeros((5, STATE_SIZE)))),
                calc=self._calc_task),
            prerequisites_of_calc={self.all_input_ports_ticket()})
        self.DeclareVectorOutputPort("gamma", 5, self._out_gamma,
                                     prerequisites_of_calc={self._cache.ticket()})
        self.DeclareAbstractOutputPort(
            "jacobian", lambda: AbstractValue.Make(np.zeros((5, STATE_SIZE))), self._out_jac,
            prerequisites_of_calc={self._cache.ticket()})
        self.DeclareVectorOutputPort(
            "hand_state", STATE_SIZE, self._out_state,
            prerequisites_of_calc={self._reader.plant_state.ticket()})

    def release(self) -> None:
        """Drop the distance field (see GraspDiagram.release); the system cannot run after."""
        self._distance = None

    def _calc_task(self, context, output) -> None:
        kin = self._hand.kinematics(self._reader.hand_context(context))
        frame = self._segment.Eval(context)
        output.set_value(task_map(frame, kin, self._distance, self._influence))

    def _out_gamma(self, context, output: BasicVector) -> None:
        output.SetFromVector(self._cache.Eval(context)[0])

    def _out_jac(self, context, output) -> None:
        output.set_value(self._cache.Eval(context)[1].copy())

    def _out_state(self, context, output: BasicVector) -> None:
        x = self._reader.plant_state.Eval(context)
        output.SetFromVector(self._hand.state_from_positions(x[: self._hand.plant.num_positions()]))
