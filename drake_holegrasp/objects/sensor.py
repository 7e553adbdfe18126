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
    points = np.asarray(cloud.numpy(("x", "y", "z")), dtype=float)
    _check_pcd_counts(Path(path), len(points))
    return points


def _check_pcd_counts(path: Path, parsed: int) -> None:
    """A .pcd whose header and data disagree is a damaged file, not a smaller cloud."""
    raw = path.read_bytes()
    end = raw.find(b"\nDATA")
    header, body = raw[:end], raw[raw.find(b"\n", end + 1) + 1:]
    fields = {}
    for line in header.decode("ascii", "replace").splitlines():
        parts = line.split()
        if parts and not parts[0].startswith("#"):
            fields[parts[0].upper()] = parts[1:]
    data = raw[end + 1:].split(b"\n", 1)[0].split()[-1].decode("ascii", "replace")
    try:
        declared = int(fields["POINTS"][0])
        width, height = int(fields["WIDTH"][0]), int(fields["HEIGHT"][0])
    except (KeyError, IndexError, ValueError):
        raise InputFileError(f"{path}: the .pcd header lacks a valid POINTS, WIDTH or HEIGHT")\
            from None
    problems = []
    if width * height != declared:
        problems.append(f"WIDTH x HEIGHT = {width * height} but POINTS = {declared}")
    if data == "ascii":
        rows = sum(1 for line in body.splitlines() if line.strip())
        if rows != declared:
            problems.append(f"the header declares {declared} points, the data has {rows} rows")
    elif data == "binary":
        row = sum(int(s) * int(c) for s, c in zip(fields.get("SIZE", []),
                                                  fields.get("COUNT", [])))
        if row and len(body) not in (declared * row, declared * row + 1):
            problems.append(f"the header declares {declared} points of {row} bytes, the data "
                            f"holds {len(body)} bytes")
    if parsed != declared:
        problems.append(f"{parsed} points were read of the {declared} declared")
    if problems:
        raise InputFileError(f"{path}: the .pcd header and data disagree ({problems[0]}); "
                             "the file is damaged or was cut short")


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
