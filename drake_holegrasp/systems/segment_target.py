"""SegmentSelector: loops -> the frame of one segment of one loop (the grasp target)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ..grasping.frames import SegmentFrame, segment_frame
from .loop_extractor import LoopSet

_PLACEHOLDER = SegmentFrame(0, np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]),
                            np.array([0, 0, 1.0]), np.zeros(3), np.zeros((3, 3)))


class SegmentSelector(LeafSystem):
    """Picks segment ``segment`` of loop ``loop`` and outputs its frame.

    Input ports:
        loops: AbstractValue[LoopSet].
    Output ports:
        segment: AbstractValue[SegmentFrame].

    Args:
        loop: loop index.
        segment: segment index on that loop.
        refined: use the refined (resampled) loop instead of the exact one.
    """

    def __init__(self, loop: int, segment: int, refined: bool = False):
        super().__init__()
        self._loop, self._segment, self._refined = int(loop), int(segment), bool(refined)
        self.DeclareAbstractInputPort("loops", AbstractValue.Make(LoopSet()))
        self.DeclareAbstractOutputPort(
            "segment", lambda: AbstractValue.Make(_PLACEHOLDER), self._calc,
            prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc(self, context, output) -> None:
        loops: LoopSet = self.get_input_port(0).Eval(context)
        if not 0 <= self._loop < len(loops.loops):
            raise IndexError(f"loop {self._loop} requested but the cloud has "
                             f"{len(loops.loops)} loop(s)")
        pts = loops.refined[self._loop] if self._refined else loops.loops[self._loop].points
        output.set_value(segment_frame(pts, self._segment))
