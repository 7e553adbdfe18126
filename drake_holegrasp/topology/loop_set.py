"""The loops of one cloud as one value: what the LoopExtractor puts on its ``loops`` port
and what planning and the grasp diagram read (no Drake import)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .complex import DEFAULT_MAX_EDGE
from .holes import DEFAULT_HOLE_RATIO
from .homology import Loop
from .loops import DEFAULT_MAX_SEGMENT


@dataclass
class LoopSet:
    """The light-weight value on the ``loops`` port (ports deep-copy their values).

    Attributes:
        loops: exact loops (shortest first).
        refined: (k_i, 3) each loop resampled to at most ``max_segment``.
        betti: Betti numbers of the complex.
        max_edge, max_segment, fill_voids, min_persistence, holes, hole_ratio: the
            parameters used (see topology.compute_loops).
        num_points: finite points the loops were computed from.
    """

    loops: list[Loop] = field(default_factory=list)
    refined: list[np.ndarray] = field(default_factory=list)
    betti: tuple[int, int, int] = (0, 0, 0)
    max_edge: float | str = DEFAULT_MAX_EDGE
    max_segment: float = DEFAULT_MAX_SEGMENT
    num_points: int = 0
    fill_voids: bool = True
    min_persistence: float | None = None
    holes: str = "holes"
    hole_ratio: float = DEFAULT_HOLE_RATIO
