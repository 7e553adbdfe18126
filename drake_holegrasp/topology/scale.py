"""The scale of a cloud's filtered Delaunay complex, and the complex at it.

The paper fixes ``max_edge`` at 4 cm. A triangle with edges up to e spans any hole of inradius
below e / sqrt(3), so at 4 cm every hole narrower than 4.6 cm is filled, and a finger (18 mm)
passes through many of those (nuts, mug handles, rims), while a large object sampled sparsely
tears at 4 cm. The default is therefore the cloud's own scale: ``SPACING_FACTOR`` times the
median distance from a point to its ``SPACING_NEIGHBOUR``-th nearest neighbour, a measure of
the surface's sampling density that sensor noise barely moves (the nearest neighbour's
distance grows with the noise's thickness). It is scale free: an object and its cloud scaled
together give the same complex. ``benchmarks/hole_tests.py`` measures it, and the rules it
was chosen over, against an independent oracle on the benchmark's objects. What a scale
cannot show is said with the loops: holes narrower than 2 e / sqrt(3).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .complex import SimplicialComplex, delaunay_complex, subcomplex_at, validate_points
from .errors import ComplexParameterError
from .persistence import choose_max_edge

#: max_edge = this many times the median distance to the SPACING_NEIGHBOUR-th nearest
#: neighbour (the default scale, "spacing").
SPACING_FACTOR = 2.5
SPACING_NEIGHBOUR = 6
#: The named scales: "spacing" (the default, see the module notes) and "auto" (from the
#: persistence of H1, topology.persistence.choose_max_edge); a number is used as it is.
MAX_EDGE_MODES = ("spacing", "auto")
DEFAULT_MAX_EDGE = "spacing"


def median_spacing(points: np.ndarray) -> float:
    """The median distance from a point of an (N, 3) cloud to its nearest neighbour (m)."""
    return neighbour_distance(points, 1)


def neighbour_distances(points: np.ndarray, ks: tuple[int, ...]) -> tuple[float, ...]:
    """The median distance from a point of an (N, 3) cloud to its k-th nearest neighbour (m),
    for each k of ``ks``, from one neighbour query."""
    pts = np.asarray(points, dtype=float)
    ks = [min(int(k), len(pts) - 1) for k in ks]
    dist = cKDTree(pts).query(pts, k=max(ks) + 1)[0]
    return tuple(float(np.median(dist[:, k])) for k in ks)


def neighbour_distance(points: np.ndarray, k: int = SPACING_NEIGHBOUR) -> float:
    """The median distance from a point of an (N, 3) cloud to its k-th nearest neighbour (m)."""
    return neighbour_distances(points, (k,))[0]


def smallest_hole(max_edge: float) -> float:
    """The narrowest hole (m across) a complex at ``max_edge`` shows: a triangle with edges up
    to max_edge spans a hole of inradius below max_edge / sqrt(3)."""
    return 2.0 * float(max_edge) / np.sqrt(3.0)


def spacing_max_edge(points: np.ndarray, factor: float = SPACING_FACTOR,
                     k: int = SPACING_NEIGHBOUR) -> float:
    """The default scale of a cloud: ``factor`` x the median k-th neighbour distance (m)."""
    return float(factor * neighbour_distance(points, k))


def resolve_max_edge(points: np.ndarray, max_edge: float | str = DEFAULT_MAX_EDGE) -> float:
    """The edge threshold (m) for this cloud: a number as it is, or a named scale.

    Args:
        points: (N, 3) a validated cloud (unused, may be None, when max_edge is a number).
        max_edge: a length in metres, "spacing" (see :func:`spacing_max_edge`) or "auto"
            (see topology.persistence.choose_max_edge).

    Raises:
        ComplexParameterError: if max_edge is neither a positive length nor a named scale.
    """
    if isinstance(max_edge, str) and max_edge in MAX_EDGE_MODES:
        if max_edge == "spacing":
            return spacing_max_edge(points)
        return choose_max_edge(points).max_edge
    try:
        value = float(max_edge)
    except (TypeError, ValueError):
        raise ComplexParameterError(
            f"max_edge must be a length in metres or one of {', '.join(MAX_EDGE_MODES)}, got "
            f"{max_edge!r}") from None
    if not np.isfinite(value) or value <= 0:
        raise ComplexParameterError(f"max_edge must be a positive length in metres, got {value}")
    return value


def filtered_delaunay(points, max_edge: float | str = DEFAULT_MAX_EDGE,
                      fill_voids: bool = True) -> SimplicialComplex:
    """The paper's filtered Delaunay complex of a point cloud, with its voids filled.

    Every face of the Delaunay tetrahedralisation all of whose edges are at most
    ``max_edge`` long is kept (vertices always are). A thick or large object's
    complex comes out a hollow shell at that scale, and a shell has H1 classes
    the solid does not (the meridian round a thick tube, loops across the walls
    of hollow parts), which no finger can go round. So by default every void
    the complex encloses is filled with its tetrahedra and their faces: then
    b2 = 0 and the loops are those of the solid.

    Args:
        points: (N, 3) point cloud in metres.
        max_edge: edge-length threshold in metres (the paper uses 0.04), or a named scale
            (see :func:`resolve_max_edge`); the complex records the length used.
        fill_voids: fill enclosed voids (False: the paper's raw complex).

    Returns:
        The complex with its exact Betti numbers over Z2.

    Raises:
        PointCloudError: for empty, non-finite, tiny, duplicate or coplanar clouds.
        ComplexParameterError: if max_edge is not a positive finite number or a named scale.
    """
    if not (isinstance(max_edge, str) and max_edge in MAX_EDGE_MODES):
        max_edge = resolve_max_edge(None, max_edge)  # a bad value fails before the cloud
    pts = validate_points(points)
    max_edge = resolve_max_edge(pts, max_edge)
    dt = delaunay_complex(pts)
    return subcomplex_at(pts, dt, max_edge, fill_voids)
