"""Delaunay complexes of point clouds and their Betti numbers.

The complex of the paper (Sec. III-A): the Delaunay tetrahedralisation of the
points, keeping every face all of whose edges are at most ``max_edge`` long
(``topology.scale`` chooses that length and builds the complex at it).
Because the complex is a subcomplex of a triangulation of R^3, its Betti
numbers over Z2 are computed exactly without any matrix reduction:

* b0 = connected components of the 1-skeleton;
* b2 = components of the complement minus one (Alexander duality): removed
  tetrahedra are joined through removed triangles, and hull triangles join a
  tetrahedron to the unbounded outside;
* b1 = b0 + b2 - chi, from the Euler characteristic (b3 = 0 in R^3).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.spatial import Delaunay, QhullError

from .errors import PointCloudError

PAPER_MAX_EDGE = 0.04  # metres; the paper's 4 cm rule

# The six edges and four triangles of a tetrahedron (v0, v1, v2, v3).
_TET_EDGES = np.array([[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]])
_TET_TRIANGLES = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
# For each triangle of a tetrahedron, the indices (into _TET_EDGES) of its edges.
_TRIANGLE_EDGES_IN_TET = np.array([[0, 1, 3], [0, 2, 4], [1, 2, 5], [3, 4, 5]])


def validate_points(points) -> np.ndarray:
    """Check a point cloud and return it as a float64 (N, 3) array.

    Raises:
        PointCloudError: if the cloud is not N x 3, is empty, has NaN/inf
            entries, has fewer than 4 distinct points, or is (nearly) coplanar.
    """
    try:
        pts = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise PointCloudError(f"points could not be read as numbers: {exc}") from None
    if pts.ndim != 2 or pts.shape[-1] != 3:
        raise PointCloudError(
            f"points must be an N x 3 array, got shape {pts.shape}; pass one xyz row per point"
        )
    if pts.shape[0] == 0:
        raise PointCloudError("the point cloud is empty; give at least 4 points")
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        raise PointCloudError(
            f"{int(bad.sum())} of {len(pts)} points are NaN or infinite "
            f"(first at row {int(np.flatnonzero(bad)[0])}); remove them first"
        )
    distinct = np.unique(pts, axis=0)
    if len(distinct) < 4:
        raise PointCloudError(
            f"need at least 4 distinct points for a 3-D complex, got {len(distinct)}"
        )
    if len(distinct) < len(pts):
        raise PointCloudError(
            f"{len(pts) - len(distinct)} points are exact duplicates; "
            "remove duplicates (e.g. numpy.unique(points, axis=0)) so each point is one vertex"
        )
    centred = pts - pts.mean(axis=0)
    singular = np.linalg.svd(centred, compute_uv=False)
    if singular[2] <= 1e-9 * max(singular[0], 1e-300):
        raise PointCloudError(
            "the points are coplanar (or collinear): a 3-D Delaunay complex needs points "
            "that span a volume; sample the object's whole surface"
        )
    return pts


@dataclass(frozen=True)
class SimplicialComplex:
    """A simplicial complex embedded in R^3 on a set of points.

    Attributes:
        points: (N, 3) vertex positions; every point is a vertex.
        edges: (E, 2) vertex indices, each row sorted ascending, rows sorted.
        triangles: (F, 3) vertex indices, sorted rows.
        tetrahedra: (T, 4) vertex indices, sorted rows.
        triangle_edges: (F, 3) indices into ``edges`` of each triangle's edges.
        max_edge: the edge-length threshold the complex was filtered at.
        betti: (b0, b1, b2) over Z2.
        voids_filled: how many enclosed voids were filled (0 for the raw complex).
        betti_unfilled: the Betti numbers before the voids were filled.
    """

    points: np.ndarray
    edges: np.ndarray
    triangles: np.ndarray
    tetrahedra: np.ndarray
    triangle_edges: np.ndarray
    max_edge: float
    betti: tuple[int, int, int]
    delaunay: DelaunayData = field(repr=False, compare=False, default=None)
    voids_filled: int = 0
    betti_unfilled: tuple[int, int, int] | None = None

    @property
    def edge_lengths(self) -> np.ndarray:
        """(E,) Euclidean length of every edge."""
        d = self.points[self.edges[:, 1]] - self.points[self.edges[:, 0]]
        return np.linalg.norm(d, axis=1)

    @property
    def euler_characteristic(self) -> int:
        return len(self.points) - len(self.edges) + len(self.triangles) - len(self.tetrahedra)

    def sizes(self) -> dict[str, int]:
        """Number of simplices of each dimension, as in the JSON output."""
        return {
            "vertices": int(len(self.points)),
            "edges": int(len(self.edges)),
            "triangles": int(len(self.triangles)),
            "tetrahedra": int(len(self.tetrahedra)),
        }

    def boundary_triangles(self) -> np.ndarray:
        """(B, 3) triangles that are a face of at most one tetrahedron of the complex.

        This is the surface to draw and to test for obstruction: interior
        triangles (shared by two kept tetrahedra) are hidden inside the solid.
        """
        if len(self.tetrahedra) == 0:
            return self.triangles
        faces = np.sort(self.tetrahedra[:, _TET_TRIANGLES].reshape(-1, 3), axis=1)
        tri_index = _row_lookup(self.triangles, faces, len(self.points))
        counts = np.bincount(tri_index, minlength=len(self.triangles))
        return self.triangles[counts <= 1]


@dataclass(frozen=True)
class DelaunayData:
    """The full (unfiltered) Delaunay complex and its filtration, kept for persistence queries.

    Attributes:
        edges: (E, 2) all Delaunay edges; edge_value: (E,) their filtration values (m): their
            lengths, or under a local scale their lengths relative to the local sampling
            density (``topology.scale.local_filtration``).
        triangles: (F, 3); triangle_edges: (F, 3) edge indices;
        triangle_value: (F,) filtration value (largest edge value) of each triangle;
        tet_value: (T,) the same of each tetrahedron.
    """

    edges: np.ndarray
    edge_value: np.ndarray
    triangles: np.ndarray
    triangle_edges: np.ndarray
    triangle_value: np.ndarray
    tetrahedra: np.ndarray
    tet_triangles: np.ndarray
    tet_value: np.ndarray


def _row_keys(rows: np.ndarray, n: int) -> np.ndarray:
    """Encode sorted integer rows (k <= 4 columns, entries < n) as one int64 key each."""
    key = np.zeros(len(rows), dtype=np.int64)
    for j in range(rows.shape[1]):
        key = key * n + rows[:, j]
    return key


def _row_lookup(table: np.ndarray, queries: np.ndarray, n: int) -> np.ndarray:
    """Index of each query row in ``table`` (rows sorted lexicographically, unique)."""
    table_keys = _row_keys(table, n)
    query_keys = _row_keys(queries, n)
    idx = np.searchsorted(table_keys, query_keys)
    idx = np.minimum(idx, len(table_keys) - 1)
    if len(table_keys) and not np.array_equal(table_keys[idx], query_keys):
        raise RuntimeError("internal error: a face of the complex is missing from its table")
    return idx


def _unique_rows(rows: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Unique sorted rows and, for every input row, its index among them."""
    keys = _row_keys(rows, n)
    uniq_keys, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    return rows[first], inverse.reshape(-1)


#: qhull's options for the tetrahedralisation: joggled input ("QJ": every simplex a true
#: tetrahedron; a noise-free sample of flat faces is otherwise degenerate, and qhull took
#: minutes on a 40,000-point table top and gave a complex whose classes disagreed with its
#: Betti numbers), coordinates scaled to the unit box ("Qbb"). On clouds with noise the
#: tetrahedralisation is unique and the joggle, a few 1e-11 of the box, changes nothing.
DELAUNAY_OPTIONS = "QJ Qbb"


def delaunay_complex(points: np.ndarray) -> DelaunayData:
    """The full Delaunay tetrahedralisation with edge/triangle/tet incidence.

    Args:
        points: (N, 3) validated points (see :func:`validate_points`).
    """
    n = len(points)
    try:
        tri = Delaunay(points, qhull_options=DELAUNAY_OPTIONS)
    except QhullError as exc:
        raise PointCloudError(
            "the Delaunay tetrahedralisation failed (the cloud is probably degenerate: "
            f"coplanar or nearly so): {str(exc).splitlines()[0]}"
        ) from None
    if len(tri.coplanar):
        raise PointCloudError(
            f"{len(tri.coplanar)} points could not be placed in the tetrahedralisation "
            "(near-duplicates); merge points closer than 1e-9 m"
        )
    tets = np.sort(tri.simplices.astype(np.int64), axis=1)
    all_edges = tets[:, _TET_EDGES].reshape(-1, 2)
    edges, tet_edge_idx = _unique_rows(all_edges, n)
    tet_edge_idx = tet_edge_idx.reshape(-1, 6)
    all_tris = tets[:, _TET_TRIANGLES].reshape(-1, 3)
    triangles, tet_tri_idx = _unique_rows(all_tris, n)
    tet_tri_idx = tet_tri_idx.reshape(-1, 4)
    # Edges of each unique triangle, read off the first tet that contains it.
    tri_edges = np.empty((len(triangles), 3), dtype=np.int64)
    flat_tet = np.repeat(np.arange(len(tets)), 4)
    flat_local = np.tile(np.arange(4), len(tets))
    tri_edges[tet_tri_idx.reshape(-1)] = tet_edge_idx[
        flat_tet[:, None], _TRIANGLE_EDGES_IN_TET[flat_local]
    ]
    d = points[edges[:, 1]] - points[edges[:, 0]]
    edge_length = np.sqrt(np.einsum("ij,ij->i", d, d))
    tri_value = edge_length[tri_edges].max(axis=1)
    tet_value = edge_length[tet_edge_idx].max(axis=1)
    return DelaunayData(
        edges=edges,
        edge_value=edge_length,
        triangles=triangles,
        triangle_edges=tri_edges,
        triangle_value=tri_value,
        tetrahedra=tets,
        tet_triangles=tet_tri_idx,
        tet_value=tet_value,
    )


def complement_labels(delaunay: DelaunayData, kept_triangles: np.ndarray) -> np.ndarray:
    """Connected components of the complement of a subcomplex, over the Delaunay tets.

    Removed tetrahedra are joined through the removed triangles they share; a
    removed hull triangle joins its tetrahedron to the unbounded outside.

    Returns:
        (T_all + 1,) component label of every Delaunay tetrahedron, then of the
        outside (the last entry). Kept tetrahedra get labels of their own too;
        only removed ones (and the outside) are meaningful.
    """
    num_tets_all = len(delaunay.tetrahedra)
    outside = num_tets_all
    tri_owner_tet = np.repeat(np.arange(num_tets_all), 4)
    tri_ids = delaunay.tet_triangles.reshape(-1)
    removed_tri = ~kept_triangles[tri_ids]
    tri_owner_tet = tri_owner_tet[removed_tri]
    tri_ids = tri_ids[removed_tri]
    # Each removed triangle joins the (removed) tets on both its sides; a hull
    # triangle has one tet and joins it to the outside.
    order = np.argsort(tri_ids, kind="stable")
    tri_ids, tri_owner_tet = tri_ids[order], tri_owner_tet[order]
    uniq, start, counts = np.unique(tri_ids, return_index=True, return_counts=True)
    a = tri_owner_tet[start]
    b = np.where(counts == 2, tri_owner_tet[np.minimum(start + 1, len(tri_ids) - 1)], outside)
    cell_graph = sp.coo_matrix(
        (np.ones(len(a)), (a, b)), shape=(num_tets_all + 1, num_tets_all + 1)
    )
    return connected_components(cell_graph, directed=False)[1]


def enclosed_voids(delaunay: DelaunayData, kept_triangles: np.ndarray,
                   kept_tets: np.ndarray) -> tuple[np.ndarray, int]:
    """The tetrahedra of the voids a subcomplex encloses.

    A void is a connected set of removed Delaunay tetrahedra that does not reach
    the outside of the convex hull (a bubble in a hollow shell).

    Returns:
        ((T_all,) bool mask of the void tetrahedra, number of voids).
    """
    labels = complement_labels(delaunay, kept_triangles)
    removed = ~kept_tets
    in_void = removed & (labels[:-1] != labels[-1])
    return in_void, int(len(np.unique(labels[:-1][in_void])))


def betti_numbers_in_r3(
    num_vertices: int,
    edges: np.ndarray,
    num_triangles: int,
    num_tetrahedra: int,
    *,
    delaunay: DelaunayData,
    kept_triangles: np.ndarray,
    kept_tets: np.ndarray,
) -> tuple[int, int, int]:
    """Betti numbers (b0, b1, b2) over Z2 of a subcomplex of a Delaunay complex.

    Args:
        num_vertices, edges, num_triangles, num_tetrahedra: the subcomplex.
        delaunay: the ambient Delaunay complex.
        kept_triangles: (F_all,) bool mask of Delaunay triangles in the subcomplex.
        kept_tets: (T_all,) bool mask of Delaunay tetrahedra in the subcomplex.
    """
    graph = sp.coo_matrix(
        (np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(num_vertices, num_vertices)
    )
    b0 = connected_components(graph, directed=False)[0]
    # b2: components of the complement (removed tets and the outside) minus one.
    labels = complement_labels(delaunay, kept_triangles)
    complement_cells = np.concatenate([np.flatnonzero(~kept_tets), [len(kept_tets)]])
    b2 = len(np.unique(labels[complement_cells])) - 1
    chi = num_vertices - len(edges) + num_triangles - num_tetrahedra
    b1 = b0 + b2 - chi
    return int(b0), int(b1), int(b2)


def subcomplex_at(points: np.ndarray, dt: DelaunayData, max_edge: float,
                  fill_voids: bool = False) -> SimplicialComplex:
    """The sublevel set of the Delaunay edge-length filtration at ``max_edge``,
    optionally with its enclosed voids filled (see ``topology.scale.filtered_delaunay``)."""
    kept_edge = dt.edge_value <= max_edge
    kept_tri = dt.triangle_value <= max_edge
    kept_tet = dt.tet_value <= max_edge
    betti_raw, voids = None, 0
    if fill_voids:
        in_void, voids = enclosed_voids(dt, kept_tri, kept_tet)
        if voids:
            betti_raw = betti_numbers_in_r3(
                len(points), dt.edges[kept_edge], int(kept_tri.sum()), int(kept_tet.sum()),
                delaunay=dt, kept_triangles=kept_tri, kept_tets=kept_tet)
            kept_tet = kept_tet | in_void
            kept_tri[dt.tet_triangles[in_void].reshape(-1)] = True
            kept_edge[dt.triangle_edges[kept_tri].reshape(-1)] = True
    edge_new_index = np.cumsum(kept_edge) - 1
    edges = dt.edges[kept_edge]
    triangles = dt.triangles[kept_tri]
    tri_edges = edge_new_index[dt.triangle_edges[kept_tri]]
    tets = dt.tetrahedra[kept_tet]
    betti = betti_numbers_in_r3(
        len(points), edges, len(triangles), len(tets), delaunay=dt, kept_triangles=kept_tri,
        kept_tets=kept_tet)
    return SimplicialComplex(
        points=points,
        edges=edges,
        triangles=triangles,
        tetrahedra=tets,
        triangle_edges=tri_edges,
        max_edge=float(max_edge),
        betti=betti,
        delaunay=dt,
        voids_filled=voids,
        betti_unfilled=betti_raw or betti,
    )
