"""SegmentSelector: loops -> the frame of one segment of one loop (the grasp target)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, NumericParameterIndex

from ..grasping.frames import SegmentFrame, loop_segment_frame
from ..topology import LoopSet

PLACEHOLDER_SEGMENT = SegmentFrame(0, np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]),
                            np.array([0, 0, 1.0]), np.zeros(3), np.zeros((3, 3)))


class SegmentSelector(LeafSystem):
    """Picks one segment of one loop and outputs its frame.

    Which one, and from which approach angle (see ``grasping.frames.segment_frame``),
    is a numeric parameter of the context (``set_target``), so one diagram serves
    every hypothesis of an object.

    .. pydrake_system::

        name: SegmentSelector
        input_ports:
        - loops
        output_ports:
        - segment

    Input ports:
        loops: AbstractValue[LoopSet].
    Output ports:
        segment: AbstractValue[SegmentFrame].

    Args:
        loop: the default loop index.
        segment: the default segment index on that loop.
        refined: use the refined (resampled) loop instead of the exact one.
    """

    def __init__(self, loop: int = 0, segment: int = 0, refined: bool = False):
        super().__init__()
        self._refined = bool(refined)
        self._target = self.DeclareNumericParameter(
            BasicVector([float(loop), float(segment), 0.0]))
        self._loops = self.DeclareAbstractInputPort("loops", AbstractValue.Make(LoopSet()))
        self.DeclareAbstractOutputPort(
            "segment", lambda: AbstractValue.Make(PLACEHOLDER_SEGMENT), self._calc,
            prerequisites_of_calc={self.all_input_ports_ticket(),
                                   self.numeric_parameter_ticket(NumericParameterIndex(self._target))})

    def set_target(self, context, loop: int, segment: int, approach: float = 0.0) -> None:
        """Select segment ``segment`` of loop ``loop``, approached at ``approach`` (rad
        about its tangent; 0 is the paper's), in this context."""
        context.get_mutable_numeric_parameter(self._target).SetFromVector(
            [float(loop), float(segment), float(approach)])

    def target(self, context) -> tuple[int, int]:
        """(loop, segment) selected in this context."""
        loop, segment, _ = context.get_numeric_parameter(self._target).value()
        return int(loop), int(segment)

    def approach(self, context) -> float:
        """The approach angle (rad) selected in this context."""
        return float(context.get_numeric_parameter(self._target).value()[2])

    def _calc(self, context, output) -> None:
        loops: LoopSet = self._loops.Eval(context)
        loop, segment = self.target(context)
        output.set_value(loop_segment_frame(loops, loop, segment, refined=self._refined,
                                            approach=self.approach(context)))
