"""LoopExtractor: point cloud -> loops (exact shortest H1 basis and refined copies)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.perception import BaseField, Fields, PointCloud
from pydrake.systems.framework import LeafSystem

from ..objects.cache import BoundedCache, array_digest
from ..topology import MAX_EDGE_MODES, LoopSet, LoopSettings, compute_loop_set, resolve_max_edge

#: The loops of the last few clouds, by the cloud's bytes and the options: a pure
#: function's results, shared by every context (a reused diagram's runs each get a fresh
#: context, and each would otherwise recompute the same loops).
_LOOP_CACHE = BoundedCache(size=4)


def cloud_points(cloud: PointCloud) -> np.ndarray:
    """(N, 3) finite xyz of a Drake PointCloud (depth images give many inf points)."""
    xyz = np.asarray(cloud.xyzs(), dtype=np.float64).T
    return xyz[np.isfinite(xyz).all(axis=1)]


def remember_loops(points: np.ndarray, loops: LoopSet) -> None:
    """Give every LoopExtractor of this process ``loops``, computed (compute_loop_set) from
    the (N, 3) ``points``, for the cloud and settings they were computed with: a worker
    handed an object's loops does not compute them again (a dense cloud's take seconds)."""
    pts = cloud_points(to_point_cloud(points))
    _LOOP_CACHE.get((array_digest(pts, length=40), loops.settings), lambda: loops)


def to_point_cloud(points: np.ndarray) -> PointCloud:
    """A Drake PointCloud (xyz only, float32 as Drake stores it) of (N, 3) points."""
    pts = np.asarray(points)
    cloud = PointCloud(len(pts), Fields(BaseField.kXYZs))
    cloud.mutable_xyzs()[:] = pts.T.astype(np.float32)
    return cloud


class LoopExtractor(LeafSystem):
    """Computes the loops of the point cloud on its input.

    .. pydrake_system::

        name: LoopExtractor
        input_ports:
        - point_cloud
        output_ports:
        - loops

    Input ports:
        point_cloud: AbstractValue[PointCloud] (e.g. from DepthImageToPointCloud).
    Output ports:
        loops: AbstractValue[LoopSet].

    Args:
        settings: how the loops are computed (None: ``LoopSettings()``); a named scale
            (``max_edge="spacing"``, the default) is resolved against each cloud.
    """

    def __init__(self, settings: LoopSettings | None = None):
        super().__init__()
        settings = settings or LoopSettings()
        # a named scale is resolved against each cloud; a length is checked now
        if not (isinstance(settings.max_edge, str) and settings.max_edge in MAX_EDGE_MODES):
            settings = replace(settings, max_edge=resolve_max_edge(None, settings.max_edge))
        self._settings = settings
        self._cloud = self.DeclareAbstractInputPort("point_cloud",
                                                    AbstractValue.Make(PointCloud(0)))
        self.DeclareAbstractOutputPort(
            "loops", lambda: AbstractValue.Make(LoopSet()), self._calc_loops,
            prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc_loops(self, context, output) -> None:
        pts = cloud_points(self._cloud.Eval(context))
        key = (array_digest(pts, length=40), self._settings)
        output.set_value(_LOOP_CACHE.get(key, lambda: compute_loop_set(pts, self._settings)))
