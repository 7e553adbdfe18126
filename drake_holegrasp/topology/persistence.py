"""H1 persistence of the Delaunay edge-length filtration, and an automatic max_edge.

The filtration: every Delaunay face enters at its longest edge (the paper's
complex at max_edge is its sublevel set). Its H1 barcode comes from the
standard column reduction over GF(2): triangles in filtration order, each
column the set of its edges, the pivot its youngest edge; a nonzero reduced
column pairs (pivot edge, triangle) into the bar [len(edge), value(triangle)).

Automatic scale: a bar is a real hole when it lives at least ``min_ratio``
(3) times longer than it took to form (death / birth, scale free); a threshold on
the ratio, not the largest gap between bars, decides (``benchmarks/hole_tests.py``
compares them against the voxel oracle). max_edge is then chosen inside the range
where every real hole is alive, where the fewest noise bars are (the quietest
scale, centred).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .complex import PAPER_MAX_EDGE, DelaunayData, delaunay_complex, validate_points
from .gf2 import XorBasis


def persistence_ratio(birth, death) -> np.ndarray:
    """death / birth of H1 bars (scale free): how much longer a class lives than it took
    to form. The one rule behind the automatic scale and the ``min_persistence`` filter."""
    return np.asarray(death, float) / np.asarray(birth, float)


def h1_barcode(dt: DelaunayData) -> np.ndarray:
    """(k, 2) finite H1 bars [birth, death) of the Delaunay edge-length filtration.

    The full Delaunay complex is contractible, so every bar dies.
    """
    order = np.lexsort((np.arange(len(dt.edges)), dt.edge_value))
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order))
    tri_ranks = rank[dt.triangle_edges]
    tri_order = np.lexsort((tri_ranks.max(axis=1), dt.triangle_value))
    basis = XorBasis()
    sorted_len = dt.edge_value[order]
    bars = []
    for t in tri_order.tolist():
        r0, r1, r2 = tri_ranks[t].tolist()
        low = basis.insert((1 << r0) | (1 << r1) | (1 << r2))
        if low:
            birth = float(sorted_len[low.bit_length() - 1])
            death = float(dt.triangle_value[t])
            if death > birth:
                bars.append((birth, death))
    return np.array(bars, dtype=float).reshape(-1, 2)


@dataclass(frozen=True)
class ScaleChoice:
    """The automatically chosen complex scale.

    Attributes:
        max_edge: the chosen threshold (m).
        significant: (s, 2) the bars judged to be real holes.
        noise_alive: noise bars still alive at max_edge.
        bars: all (k, 2) H1 bars.
        fallback: True if no bar lived ``min_ratio`` times as long as it took to form,
            so the paper's 4 cm was kept.
    """

    max_edge: float
    significant: np.ndarray
    noise_alive: int
    bars: np.ndarray
    fallback: bool


def choose_max_edge(points, min_ratio: float = 3.0,
                    default: float = PAPER_MAX_EDGE) -> ScaleChoice:
    """Choose max_edge from the persistence of H1 (see the module notes).

    Args:
        points: (N, 3) cloud.
        min_ratio: death / birth above which a bar is a real hole.
        default: returned (with ``fallback=True``) when no bar qualifies, i.e.
            the cloud shows no hole at any scale: the paper's 4 cm.
    """
    dt = delaunay_complex(validate_points(points))
    bars = h1_barcode(dt)
    ratio = persistence_ratio(bars[:, 0], bars[:, 1]) if len(bars) else np.zeros(0)
    significant = ratio >= min_ratio
    if not significant.any():
        return ScaleChoice(default, bars[:0], 0, bars, True)
    sig, noise = bars[significant], bars[~significant]
    lo, hi = sig[:, 0].max(), sig[:, 1].min()
    if lo >= hi:  # the holes are never all alive at once: keep the most persistent
        sig = sig[np.argmax(ratio[significant])][None]
        lo, hi = sig[0]
    grid = np.geomspace(lo * 1.0001, hi * 0.9999, 64)
    alive = ((noise[:, 0][None] <= grid[:, None]) & (noise[:, 1][None] > grid[:, None])).sum(1)
    quiet = np.flatnonzero(alive == alive.min())
    pick = quiet[len(quiet) // 2]
    return ScaleChoice(float(grid[pick]), sig, int(alive[pick]), bars, False)
