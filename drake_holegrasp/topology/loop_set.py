"""The loops of one cloud as one value: what the LoopExtractor puts on its ``loops`` port
and what planning and the grasp diagram read (no Drake import)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .holes import DEFAULT_HOLE_RATIO
from .homology import Loop
from .loops import DEFAULT_MAX_SEGMENT, compute_loops
from .scale import DEFAULT_MAX_EDGE

#: The options of a loop computation (see :func:`compute_loop_set`), by name.
LOOP_OPTIONS = ("max_edge", "max_segment", "fill_voids", "min_persistence", "holes",
                "hole_ratio")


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

    def loop_points(self, loop: int, refined: bool = False) -> np.ndarray:
        """(k, 3) loop ``loop``'s vertices in order: the exact loop's, or its refined copy's."""
        if not 0 <= loop < len(self.loops):
            raise IndexError(f"loop {loop} requested but there are {len(self.loops)} loop(s)")
        return self.refined[loop] if refined else self.loops[loop].points

    def options(self) -> dict:
        """The options these loops were computed with, as :func:`compute_loop_set` and the
        LoopExtractor take them (``max_edge`` the length the scale resolved to)."""
        return {name: getattr(self, name) for name in LOOP_OPTIONS}


def port_points(points: np.ndarray) -> np.ndarray:
    """(N, 3) the points as a Drake PointCloud port holds them (float32), back in float64."""
    return np.asarray(points, dtype=np.float32).astype(np.float64)


def compute_loop_set(points: np.ndarray, *, max_edge: float | str = DEFAULT_MAX_EDGE,
                     max_segment: float = DEFAULT_MAX_SEGMENT, fill_voids: bool = True,
                     min_persistence: float | None = None, holes: str = "holes",
                     hole_ratio: float = DEFAULT_HOLE_RATIO) -> LoopSet:
    """The loops of (N, 3) points as a LoopSet, computed from the points as a cloud port
    holds them (float32), so the LoopExtractor of a diagram finds the same loops.

    See :func:`~drake_holegrasp.topology.loops.compute_loops` for the options;
    ``GraspConfig.loop_options()`` gives a run's.
    """
    pts = port_points(points)
    r = compute_loops(pts, max_edge=max_edge, max_segment=max_segment, fill_voids=fill_voids,
                      min_persistence=min_persistence, holes=holes, hole_ratio=hole_ratio)
    # the length the scale resolved to, so every later complex of this cloud matches
    return LoopSet(r.loops, r.refined, r.complex.betti, r.complex.max_edge, max_segment, len(pts),
                   fill_voids, min_persistence, holes, hole_ratio)
