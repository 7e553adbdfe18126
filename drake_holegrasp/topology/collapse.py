"""Elementary collapses of a simplicial complex, vectorised.

A collapse removes a face that lies in exactly one remaining coface, together with
that coface. It is a homotopy equivalence, so H1 and its annotations survive it,
and what is left (the core) is what a GF(2) reduction still has to see. At sensor
scale the core of a point cloud's complex is a graph plus a handful of triangles,
so the exact loops cost little more than the complex.

* :func:`tetrahedron_collapse` pairs every tetrahedron with one of its triangles
  through a breadth-first tree of the tetrahedra (in R^3 a triangle is a face of at
  most two of them), in one pass.
* :func:`edge_collapse` peels triangles off through their free edges, in rounds of
  independent collapses; each round is a handful of numpy calls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components


def tetrahedron_faces(num_vertices: int, triangles: np.ndarray,
                      tetrahedra: np.ndarray) -> np.ndarray:
    """(T, 4) the index in ``triangles`` of each tetrahedron's faces.

    Args:
        num_vertices: V; triangles: (F, 3) and tetrahedra: (T, 4) sorted vertex rows,
            every face of a tetrahedron among the triangles.
    """
    n = np.int64(num_vertices)
    tri_keys = (triangles[:, 0] * n + triangles[:, 1]) * n + triangles[:, 2]
    order = np.argsort(tri_keys)
    faces = np.stack([tetrahedra[:, [1, 2, 3]], tetrahedra[:, [0, 2, 3]],
                      tetrahedra[:, [0, 1, 3]], tetrahedra[:, [0, 1, 2]]], axis=1)
    keys = (faces[..., 0] * n + faces[..., 1]) * n + faces[..., 2]
    return order[np.searchsorted(tri_keys, keys, sorter=order)]


def tetrahedron_collapse(num_vertices: int, triangles: np.ndarray,
                         tetrahedra: np.ndarray) -> np.ndarray:
    """(F,) bool: the triangles that collapse away with the tetrahedra.

    The dual graph has a node per tetrahedron and one for the outside; a triangle in
    two tetrahedra joins them, a triangle in one (a free face) joins it to the outside.
    In a breadth-first tree from the outside each tetrahedron collapses through the
    triangle to its parent, which is free by then. Every set of tetrahedra in R^3 has
    free faces, so the tree reaches them all; for an abstract complex where it does
    not, each unreached component still gives up one face per tetrahedron over a
    spanning tree of it (the sum of its boundaries spans the rest), so H1 is unchanged.

    Args:
        num_vertices: V; triangles: (F, 3) and tetrahedra: (T, 4) sorted vertex rows.
    """
    removable = np.zeros(len(triangles), dtype=bool)
    num_tets = len(tetrahedra)
    if num_tets == 0:
        return removable
    face_tri = tetrahedron_faces(num_vertices, triangles, tetrahedra)
    tri = face_tri.ravel()
    tet = np.repeat(np.arange(num_tets), 4)
    order = np.argsort(tri, kind="stable")
    tri, tet = tri[order], tet[order]
    first = np.r_[True, tri[1:] != tri[:-1]]
    count = np.diff(np.r_[np.flatnonzero(first), len(tri)])
    starts = np.flatnonzero(first)
    shared = starts[count == 2]
    free = starts[count == 1]
    outside = num_tets
    # One free face per tetrahedron is enough to join it to the outside.
    free_tet, pick = np.unique(tet[free], return_index=True)
    a = np.concatenate([tet[shared], free_tet])
    b = np.concatenate([tet[shared + 1], np.full(len(free_tet), outside)])
    via = np.concatenate([tri[shared], tri[free][pick]])
    graph = sp.coo_matrix((np.ones(len(a)), (a, b)), shape=(num_tets + 1,) * 2).tocsr()
    nodes, pred = breadth_first_order(graph, outside, directed=False,
                                      return_predecessors=True)
    child = nodes[1:]
    removable[_pair_lookup(a, b, via, child, pred[child], num_tets + 1)] = True
    unreached = np.ones(num_tets, dtype=bool)
    unreached[child] = False
    if unreached.any():
        removable |= _forest_faces(face_tri[unreached], len(triangles), removable)
    return removable


def _pair_lookup(a, b, values, x, y, n):
    """values[k] of the pair (a[k], b[k]) equal to each unordered (x, y)."""
    a, b, x, y = (np.asarray(z, dtype=np.int64) for z in (a, b, x, y))
    keys = np.minimum(a, b) * n + np.maximum(a, b)
    order = np.argsort(keys)
    found = np.searchsorted(keys, np.minimum(x, y) * n + np.maximum(x, y), sorter=order)
    return values[order[found]]


def _forest_faces(face_tri: np.ndarray, num_triangles: int,
                  removed: np.ndarray) -> np.ndarray:
    """For tetrahedra no collapse reaches: over a spanning forest of them (joined by
    shared triangles) each gives up the triangle to its parent, and each root one more
    face not yet removed."""
    out = np.zeros(num_triangles, dtype=bool)
    num_tets = len(face_tri)
    tri = face_tri.ravel()
    tet = np.repeat(np.arange(num_tets), 4)
    order = np.argsort(tri, kind="stable")
    tri, tet = tri[order], tet[order]
    pair = np.flatnonzero(tri[1:] == tri[:-1])
    a, b, via = tet[pair], tet[pair + 1], tri[pair]
    graph = sp.coo_matrix((np.ones(len(a)), (a, b)), shape=(num_tets,) * 2).tocsr()
    ncomp, labels = connected_components(graph, directed=False)
    roots = np.unique(labels, return_index=True)[1]
    for root in roots.tolist():
        nodes, pred = breadth_first_order(graph, root, directed=False,
                                          return_predecessors=True)
        child = nodes[1:]
        if len(child):
            out[_pair_lookup(a, b, via, child, pred[child], num_tets)] = True
        spare = [f for f in face_tri[root].tolist() if not out[f] and not removed[f]]
        if spare:
            out[spare[0]] = True
    return out


@dataclass
class EdgeCollapse:
    """The free-edge collapses of a 2-complex, in rounds.

    Attributes:
        rounds: per round, (edges (k,), other_edges (k, 2)): each edge collapsed with a
            triangle whose two other edges are given. No edge of a round is another
            edge's ``other_edges`` in the same round.
        core_triangles: (F,) bool, the triangles left.
        collapsed: (E,) bool, the edges that went.
    """

    rounds: list[tuple[np.ndarray, np.ndarray]]
    core_triangles: np.ndarray
    collapsed: np.ndarray

    def back_substitute(self, values: np.ndarray) -> None:
        """Give each collapsed edge the XOR of its triangle's other edges' values.

        Args:
            values: (E, W) uint64, filled on the core edges; changed in place.
        """
        for edges, others in reversed(self.rounds):
            values[edges] = values[others[:, 0]] ^ values[others[:, 1]]


def edge_collapse(num_edges: int, triangle_edges: np.ndarray) -> EdgeCollapse:
    """Collapse free edges (in exactly one remaining triangle) while any is left.

    Each round takes every free edge, keeps one per triangle, and removes those
    triangles; the next round's free edges are among their edges.

    Args:
        num_edges: E.
        triangle_edges: (F, 3) edge indices of each triangle.
    """
    num_tris = len(triangle_edges)
    flat = triangle_edges.ravel()
    by_edge = np.argsort(flat, kind="stable")
    tri_of_slot = by_edge // 3
    degree = np.bincount(flat, minlength=num_edges)
    start = np.r_[0, np.cumsum(degree)]
    count = degree.copy()  # live triangles per edge
    alive = np.ones(num_tris, dtype=bool)
    collapsed = np.zeros(num_edges, dtype=bool)
    rounds = []
    frontier = np.flatnonzero(count == 1)
    while len(frontier):
        free = frontier[(count[frontier] == 1) & ~collapsed[frontier]]
        if len(free) == 0:
            break
        # Each free edge's one live triangle: scan its (short) incidence list.
        lens = degree[free]
        slots = np.repeat(start[free] - np.r_[0, np.cumsum(lens)[:-1]], lens) + np.arange(
            lens.sum())
        owner = np.repeat(free, lens)
        tris = tri_of_slot[slots]
        live = alive[tris]
        tris, owner = tris[live], owner[live]
        tris, pick = np.unique(tris, return_index=True)
        edges = owner[pick]
        alive[tris] = False
        collapsed[edges] = True
        rows = triangle_edges[tris]
        others = rows[rows != edges[:, None]].reshape(-1, 2)
        rounds.append((edges, others))
        np.subtract.at(count, rows.ravel(), 1)
        frontier = np.unique(others)
    return EdgeCollapse(rounds=rounds, core_triangles=alive, collapsed=collapsed)
