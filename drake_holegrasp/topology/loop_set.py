"""The loops of one cloud as one value: what the LoopExtractor puts on its ``loops`` port
and what planning and the grasp diagram read (no Drake import)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

import numpy as np

from .homology import Loop
from .loops import LoopSettings, compute_loops

#: The options of a loop computation (see :func:`compute_loop_set`), by name.
LOOP_OPTIONS = tuple(f.name for f in fields(LoopSettings))


@dataclass
class LoopSet:
    """The light-weight value on the ``loops`` port (ports deep-copy their values).

    Attributes:
        loops: exact loops (shortest first).
        refined: (k_i, 3) each loop resampled to at most ``settings.max_segment``.
        betti: Betti numbers of the complex.
        settings: the settings used, ``max_edge`` the length a named scale resolved to (the
            "local" scale stays named: its complex has no one length).
        num_points: finite points the loops were computed from.
        edge_cut: the complex's edge cut-off (m; under the "local" scale, at the cloud's
            median density).
    """

    loops: list[Loop] = field(default_factory=list)
    refined: list[np.ndarray] = field(default_factory=list)
    betti: tuple[int, int, int] = (0, 0, 0)
    settings: LoopSettings = field(default_factory=LoopSettings)
    num_points: int = 0
    edge_cut: float = float("nan")

    @property
    def max_edge(self) -> float | str:
        """The scale to rebuild these loops' complex with: its cut-off (m), or "local"."""
        return self.settings.max_edge

    def loop_points(self, loop: int, refined: bool = False) -> np.ndarray:
        """(k, 3) loop ``loop``'s vertices in order: the exact loop's, or its refined copy's."""
        if not 0 <= loop < len(self.loops):
            raise IndexError(f"loop {loop} requested but there are {len(self.loops)} loop(s)")
        return self.refined[loop] if refined else self.loops[loop].points


def port_points(points: np.ndarray) -> np.ndarray:
    """(N, 3) the points as a Drake PointCloud port holds them (float32), back in float64."""
    return np.asarray(points, dtype=np.float32).astype(np.float64)


def compute_loop_set(points: np.ndarray, settings: LoopSettings | None = None) -> LoopSet:
    """The loops of (N, 3) points as a LoopSet, computed from the points as a cloud port
    holds them (float32), so the LoopExtractor of a diagram finds the same loops.

    Args:
        points: (N, 3) the cloud.
        settings: how (None: ``LoopSettings()``); ``GraspConfig.loops`` gives a run's.
    """
    settings = settings or LoopSettings()
    pts = port_points(points)
    r = compute_loops(pts, **settings.options())
    # the length the scale resolved to, so every later complex of this cloud matches
    scale = "local" if settings.max_edge == "local" else r.complex.max_edge
    return LoopSet(r.loops, r.refined, r.complex.betti, replace(settings, max_edge=scale),
                   len(pts), r.complex.max_edge)
