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

One length for a whole cloud assumes one sampling density. A depth camera's cloud is denser
where the surface is near and faces the camera, sparser where it is far or seen at a slant, so
the one length tears the sparse parts and fills the dense parts' holes. The "local" scale
follows the density: an edge is kept when its length is at most ``SPACING_FACTOR`` times the
larger of its two ends' distances to their ``SPACING_NEIGHBOUR``-th neighbours
(:func:`local_filtration`), so a complex at one density is the "spacing" complex, and the
partial-view sweep (``experiments.partial_view``) measures it against that.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.spatial import cKDTree

from .complex import (
    DelaunayData,
    SimplicialComplex,
    delaunay_complex,
    subcomplex_at,
    validate_points,
)
from .errors import ComplexParameterError
from .persistence import choose_max_edge

#: max_edge = this many times the median distance to the SPACING_NEIGHBOUR-th nearest
#: neighbour (the default scale, "spacing").
SPACING_FACTOR = 2.5
SPACING_NEIGHBOUR = 6
#: The named scales: "spacing" (the default, see the module notes), "local" (the spacing
#: rule at each edge's own density, see :func:`local_filtration`) and "auto" (from the
#: persistence of H1, topology.persistence.choose_max_edge); a number is used as it is.
MAX_EDGE_MODES = ("spacing", "local", "auto")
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


def local_spacings(points: np.ndarray, k: int = SPACING_NEIGHBOUR) -> np.ndarray:
    """(N,) the distance from each point of an (N, 3) cloud to its k-th nearest neighbour (m)."""
    pts = np.asarray(points, dtype=float)
    k = min(int(k), len(pts) - 1)
    return cKDTree(pts).query(pts, k=k + 1)[0][:, k]


def local_filtration(dt: DelaunayData, points: np.ndarray,
                     k: int = SPACING_NEIGHBOUR) -> DelaunayData:
    """The Delaunay complex ``dt`` of (N, 3) ``points`` (its length filtration, as
    :func:`~.complex.delaunay_complex` gives it) filtered by density-relative length.

    An edge's value is its length times the cloud's median k-th neighbour distance over the
    larger of its two ends' k-th neighbour distances: its length where the cloud is as dense
    as its median, shorter where it is sparser. A cut at ``factor`` x the median distance keeps
    an edge no longer than ``factor`` x its sparser end's own distance. Triangles and
    tetrahedra take their largest edge's value, as in the length filtration.
    """
    spacings = local_spacings(points, k)
    ends = np.maximum(spacings[dt.edges[:, 0]], spacings[dt.edges[:, 1]])
    edge_value = dt.edge_value * (float(np.median(spacings)) / ends)  # the lengths, rescaled
    triangle_value = edge_value[dt.triangle_edges].max(axis=1)
    # every edge of a tetrahedron is an edge of one of its triangles
    tet_value = triangle_value[dt.tet_triangles].max(axis=1)
    return replace(dt, edge_value=edge_value, triangle_value=triangle_value,
                   tet_value=tet_value)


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
        max_edge: a length in metres, "spacing" (see :func:`spacing_max_edge`), "local" (the
            same length, the cut of :func:`local_filtration`'s values) or "auto" (see
            topology.persistence.choose_max_edge).

    Raises:
        ComplexParameterError: if max_edge is neither a positive length nor a named scale.
    """
    if isinstance(max_edge, str) and max_edge in MAX_EDGE_MODES:
        if max_edge in ("spacing", "local"):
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
            (see :func:`resolve_max_edge`; "local" filters by :func:`local_filtration`); the
            complex records the length used.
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
    dt = delaunay_complex(pts)
    if max_edge == "local":
        dt = local_filtration(dt, pts)
    max_edge = resolve_max_edge(pts, max_edge)
    return subcomplex_at(pts, dt, max_edge, fill_voids)
