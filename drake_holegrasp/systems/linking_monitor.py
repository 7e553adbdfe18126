"""LinkingMonitor: Gauss linking of each control curve with the target loop."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from ..hand.plant import Hand
from ..topology.linking import curves_linking
from .hand_state_reader import HandStateReader
from .segment_selector import PLACEHOLDER_SEGMENT


class LinkingMonitor(LeafSystem):
    """GLI(alpha_j, loop) for j = 1, 2; the control curves are open, the loop closed.

    .. pydrake_system::

        name: LinkingMonitor
        input_ports:
        - plant_state
        - start_pose
        - segment
        output_ports:
        - linking

    Input ports:
        plant_state: the plant's full state.
        start_pose: AbstractValue[RigidTransform], X_WS of this run (optional; see
            HandStateReader).
        segment: AbstractValue[SegmentFrame] (its ``loop`` is used).
    Output ports:
        linking: (2,) signed linking of alpha_1 and alpha_2 with the loop.
    """

    def __init__(self, hand: Hand):
        super().__init__()
        self._hand = hand
        self._reader = HandStateReader(self, hand)
        self._segment = self.DeclareAbstractInputPort(
            "segment", AbstractValue.Make(PLACEHOLDER_SEGMENT))
        self.DeclareVectorOutputPort("linking", 2, self._calc)

    def _calc(self, context, output: BasicVector) -> None:
        curves = self._hand.control_curves(self._reader.hand_context(context))
        loop = self._segment.Eval(context).loop
        output.SetFromVector(curves_linking(curves, loop))
