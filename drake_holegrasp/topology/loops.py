"""Point cloud -> filtered Delaunay complex -> exact loops, with timings.

The one call behind ``holegrasp loops`` and the ``LoopExtractor`` system.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .complex import DEFAULT_MAX_EDGE, SimplicialComplex, filtered_delaunay
from .homology import Loop, resample_loop, shortest_homology_basis


@dataclass
class LoopResult:
    """Loops of a point cloud.

    Attributes:
        complex: the filtered Delaunay complex.
        loops: exact shortest basis of H1 (shortest first).
        refined: each loop resampled to at most ``max_segment`` per segment
            (for grasp frames); the exact loop keeps its place in ``loops``.
        max_segment: the resampling length used for ``refined``.
        timings: seconds per stage.
    """

    complex: SimplicialComplex
    loops: list[Loop]
    refined: list[np.ndarray]
    max_segment: float
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def message(self) -> str:
        b = self.complex.betti
        if not self.loops:
            return (
                f"no loop found: the complex has Betti numbers {list(b)} (b1 = 0), so the "
                "object shows no hole at this max_edge; try a smaller --max-edge or more points"
            )
        return f"{len(self.loops)} loop(s); Betti numbers {list(b)}"

    def to_json(self) -> dict:
        return {
            "num_points": int(len(self.complex.points)),
            "max_edge": float(self.complex.max_edge),
            "complex": self.complex.sizes(),
            "betti": [int(x) for x in self.complex.betti],
            "loops": [lp.to_json() for lp in self.loops],
            "refined_loops": {
                "max_segment": float(self.max_segment),
                "points": [r.tolist() for r in self.refined],
            },
            "timings": {k: float(v) for k, v in self.timings.items()},
        }


def compute_loops(
    points,
    max_edge: float = DEFAULT_MAX_EDGE,
    max_segment: float = 0.015,
    compute_persistence: bool = True,
) -> LoopResult:
    """Loops of a point cloud: an exact shortest basis of H1 of its filtered complex.

    Args:
        points: (N, 3) point cloud (m).
        max_edge: the complex's edge threshold (m); the paper's 4 cm by default.
        max_segment: segment length of the refined loops (m).
        compute_persistence: also compute each loop's death in the filtration.

    Raises:
        PointCloudError, ComplexParameterError: for bad input (see filtered_delaunay).
    """
    t0 = time.perf_counter()
    cx = filtered_delaunay(points, max_edge)
    t1 = time.perf_counter()
    basis = shortest_homology_basis(cx, compute_persistence=compute_persistence)
    t2 = time.perf_counter()
    refined = [resample_loop(lp.points, max_segment) for lp in basis.loops]
    timings = {"complex": t1 - t0, "loops": t2 - t1, **{f"loops.{k}": v for k, v in
                                                       basis.timings.items()}}
    return LoopResult(cx, basis.loops, refined, max_segment, timings)
