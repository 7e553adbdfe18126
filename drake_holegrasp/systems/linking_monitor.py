"""LinkingMonitor: Gauss linking of each control curve with the target loop."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from ..hand.plant import BarrettHand
from ..topology.linking import gauss_linking
from .segment_target import _PLACEHOLDER


class LinkingMonitor(LeafSystem):
    """GLI(alpha_j, loop) for j = 1, 2; the control curves are open, the loop closed.

    Input ports:
        plant_state: the plant's full state.
        segment: AbstractValue[SegmentFrame] (its ``loop`` is used).
    Output ports:
        linking: (2,) signed linking of alpha_1 and alpha_2 with the loop.
    """

    def __init__(self, hand: BarrettHand):
        super().__init__()
        self._hand = hand
        plant = hand.plant
        self._scratch = plant.CreateDefaultContext()
        self._nq = plant.num_positions()
        self.DeclareVectorInputPort("plant_state", plant.num_positions() + plant.num_velocities())
        self.DeclareAbstractInputPort("segment", AbstractValue.Make(_PLACEHOLDER))
        self.DeclareVectorOutputPort("linking", 2, self._calc)

    def _calc(self, context, output: BasicVector) -> None:
        x = self.get_input_port(0).Eval(context)
        self._hand.plant.SetPositions(self._scratch, x[: self._nq])
        curves = self._hand.control_curves(self._scratch)
        loop = self.get_input_port(1).Eval(context).loop
        output.SetFromVector([gauss_linking(c, loop, False, True) for c in curves])
