"""Point clouds as sensors give them: PCL ``.pcd`` files, non-finite points from organised
clouds, voxel-grid downsampling and seeded subsampling. Plain numpy (and pypcd4 for the
file format)."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from ..errors import InputFileError, PointCloudError

log = logging.getLogger(__name__)


def load_pcd(path: str | Path) -> np.ndarray:
    """(N, 3) the x, y, z fields of a PCL ``.pcd`` file (ASCII, binary or compressed),
    non-finite points included (see :func:`finite_points`)."""
    from pypcd4 import PointCloud

    try:
        cloud = PointCloud.from_path(str(path))
    except Exception as exc:  # noqa: BLE001  (any parse failure is a bad file)
        raise InputFileError(f"{path}: not a readable .pcd file ({type(exc).__name__}: {exc})"
                             ) from None
    missing = [f for f in ("x", "y", "z") if f not in cloud.fields]
    if missing:
        raise InputFileError(f"{path}: the .pcd file has no {', '.join(missing)} field "
                             f"(it has {', '.join(cloud.fields)})")
    return np.asarray(cloud.numpy(("x", "y", "z")), dtype=float)


def finite_points(points: np.ndarray, source: str = "the cloud") -> np.ndarray:
    """The finite rows of an (N, 3) cloud. An organised cloud marks pixels without depth
    with NaN; they are dropped with a message saying how many."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    keep = np.isfinite(pts).all(axis=1)
    dropped = int((~keep).sum())
    if dropped:
        log.warning("%s: dropped %d of %d points that are not finite (NaN or inf: pixels "
                    "without depth)", source, dropped, len(pts))
    return pts[keep]


def voxel_downsample(points: np.ndarray, size: float) -> np.ndarray:
    """One point per occupied voxel of a ``size`` grid: the centroid of its points.

    Args:
        points: (N, 3); size: the voxel edge (m), > 0.

    Returns:
        (M, 3), M <= N, in the order of the voxels' first points.
    """
    if not size > 0:
        raise PointCloudError(f"voxel size must be positive, got {size}")
    pts = np.asarray(points, dtype=float)
    keys = np.floor((pts - pts.min(axis=0)) / size).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    sums = np.zeros((len(first), 3))
    np.add.at(sums, inverse, pts)
    centroids = sums / np.bincount(inverse)[:, None]
    return centroids[np.argsort(first)]


def subsample(points: np.ndarray, max_points: int, seed: int = 0) -> np.ndarray:
    """At most ``max_points`` of the points, drawn without replacement (seeded), in
    their original order."""
    if max_points < 1:
        raise PointCloudError(f"max points must be >= 1, got {max_points}")
    pts = np.asarray(points)
    if len(pts) <= max_points:
        return pts
    pick = np.random.default_rng(seed).choice(len(pts), max_points, replace=False)
    return pts[np.sort(pick)]
