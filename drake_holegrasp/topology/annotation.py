"""Annotations: each edge's H1 class, so that a cycle's class is the XOR of its edges'.

An annotation (Busaryev et al.) is a basis of the cocycles of H^1(K; Z2) written on
the edges: g bits per edge, g = b1, with every triangle's three edges XOR-ing to 0.
Two ways to get one here:

* :func:`collapsed_annotations` (the default): collapse the tetrahedra and then the
  free edges (:mod:`.collapse`), reduce only the core that is left over GF(2), and
  carry the classes back along the collapses. Near-linear at sensor scale.
* :func:`reference_annotations`: reduce every triangle's boundary over the edges off
  a spanning tree. Quadratic-ish; kept as the independent slow path for the tests.

:func:`rebase` then moves either one onto a given spanning tree (its edges annotate
to 0), which keeps the support of the annotation a thin cut where the tree's
branches meet: the candidate search's roots are a vertex cover of that cut.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components, dijkstra

from .collapse import edge_collapse, tetrahedron_collapse
from .gf2 import XorBasis, ints_to_words

_PERTURBATION = 1e-11


def perturbed_weights(lengths: np.ndarray, seed: int = 0) -> np.ndarray:
    """Edge lengths with a tiny deterministic relative perturbation (unique paths)."""
    rng = np.random.default_rng(seed)
    return lengths * (1.0 + _PERTURBATION * rng.random(len(lengths)))


def edge_graph(num_vertices: int, edges: np.ndarray, weights: np.ndarray) -> sp.csr_matrix:
    """(V, V) symmetric CSR adjacency with the given edge weights."""
    rows = np.concatenate([edges[:, 0], edges[:, 1]])
    cols = np.concatenate([edges[:, 1], edges[:, 0]])
    data = np.concatenate([weights, weights])
    return sp.csr_matrix((data, (rows, cols)), shape=(num_vertices, num_vertices))


def spanning_forest(graph: sp.csr_matrix, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A shortest-path forest, one root per component (the vertex nearest its centroid).

    Returns:
        predecessor: (V,) parent of each vertex, -9999 at roots.
        distance: (V,) distance from the vertex's root.
    """
    ncomp, labels = connected_components(graph, directed=False)
    counts = np.bincount(labels, minlength=ncomp)
    centre = np.stack([np.bincount(labels, points[:, k], ncomp) for k in range(3)], 1)
    centre /= counts[:, None]
    offset = np.linalg.norm(points - centre[labels], axis=1)
    by_comp = np.lexsort((offset, labels))
    roots = by_comp[np.r_[0, np.cumsum(counts)[:-1]]]
    dist, pred, _ = dijkstra(graph, directed=False, indices=roots, min_only=True,
                             return_predecessors=True)
    return pred, dist


def edge_index(edge_keys: np.ndarray, a: np.ndarray, b: np.ndarray, nv: int) -> np.ndarray:
    """Index of the edge {a, b} (element-wise) among edges with sorted keys e0 * nv + e1."""
    idx = np.searchsorted(edge_keys, np.minimum(a, b) * nv + np.maximum(a, b))
    return np.minimum(idx, len(edge_keys) - 1)


def in_forest(edges: np.ndarray, predecessor: np.ndarray) -> np.ndarray:
    """(E,) bool: which edges (sorted rows) join a vertex to its parent in the forest.

    Args:
        edges: (E, 2) sorted vertex pairs; predecessor: (V,) parents, negative at roots.
    """
    nv = len(predecessor)
    child = np.flatnonzero(predecessor >= 0)
    parent = predecessor[child]
    tree_keys = np.minimum(child, parent) * nv + np.maximum(child, parent)
    return np.isin(edges[:, 0] * nv + edges[:, 1], tree_keys)


def path_annotations(pred: np.ndarray, pred_ann: np.ndarray) -> np.ndarray:
    """XOR of edge annotations along each vertex's tree path to its root.

    Args:
        pred: (c, V) parent index per tree (self at roots and unreached vertices).
        pred_ann: (W, c, V) annotation words of the edge to the parent (0 at roots).

    Returns:
        (W, c, V) path annotations, by pointer jumping (log depth steps).
    """
    acc = pred_ann.copy()
    jump = pred.copy()
    while True:
        nxt = np.take_along_axis(jump, jump, axis=1)
        for w in range(acc.shape[0]):
            acc[w] ^= np.take_along_axis(acc[w], jump, axis=1)
        if np.array_equal(nxt, jump):
            return acc
        jump = nxt


def rebase(ann: np.ndarray, edges: np.ndarray, predecessor: np.ndarray) -> np.ndarray:
    """The cohomologous annotation that is 0 on a spanning forest's edges.

    ann'(uv) = ann(uv) + P(u) + P(v), with P(v) the XOR of ``ann`` along v's tree path:
    the coboundary of P is added, so every cycle keeps its class, and ann'(e) is the
    class of e's fundamental cycle.

    Args:
        ann: (E, W) uint64; edges: (E, 2) sorted rows, sorted; predecessor: (V,) the
            forest (negative at roots).
    """
    nv = len(predecessor)
    cols = np.arange(nv)
    has_parent = predecessor >= 0
    parent = np.where(has_parent, predecessor, cols)
    keys = edges[:, 0] * nv + edges[:, 1]
    to_parent = edge_index(keys, cols, parent, nv)
    pred_ann = np.where(has_parent[None, :], ann[to_parent].T, np.uint64(0))
    path = path_annotations(parent[None, :], pred_ann[:, None, :])[:, 0, :].T  # (V, W)
    return ann ^ path[edges[:, 0]] ^ path[edges[:, 1]]


def collapsed_annotations(num_vertices: int, edges: np.ndarray, triangles: np.ndarray,
                          triangle_edges: np.ndarray,
                          *,
                          tetrahedra: np.ndarray) -> tuple[np.ndarray, int]:
    """An annotation from the core of the collapsed complex (exact).

    Args:
        num_vertices: V; edges: (E, 2); triangles: (F, 3) and tetrahedra: (T, 4) sorted
            vertex rows; triangle_edges: (F, 3) edge indices of each triangle.

    Returns:
        ((E, W) uint64 annotation, g = b1).
    """
    keep = ~tetrahedron_collapse(num_vertices, triangles, tetrahedra)
    kept_edges = triangle_edges[keep]
    collapses = edge_collapse(len(edges), kept_edges)
    core = np.flatnonzero(~collapses.collapsed)
    pred, order = _bfs_forest(num_vertices, edges[core])
    # Core edges off the BFS forest, nearest the roots first (low fill-in).
    nontree = core[~in_forest(edges[core], pred)]
    rank = np.empty(num_vertices, dtype=np.int64)
    rank[order] = np.arange(num_vertices)
    far = np.maximum(rank[edges[nontree, 0]], rank[edges[nontree, 1]])
    ann, g = _reduce_off_tree(len(edges), nontree[np.argsort(far, kind="stable")],
                              kept_edges[collapses.core_triangles])
    collapses.back_substitute(ann)
    return ann, g


def _bfs_forest(num_vertices: int, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A breadth-first spanning forest of a graph, one pass for all components.

    Returns:
        (predecessor (V,), -9999 at the roots; the vertices in BFS order).
    """
    nv = num_vertices
    graph = sp.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(nv, nv))
    _, labels = connected_components(graph, directed=False)
    roots = np.unique(labels, return_index=True)[1]
    # A virtual vertex joined to one root per component: one BFS reaches all.
    rows = np.concatenate([edges[:, 0], np.full(len(roots), nv)])
    cols = np.concatenate([edges[:, 1], roots])
    joined = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(nv + 1, nv + 1)).tocsr()
    nodes, pred = breadth_first_order(joined, nv, directed=False, return_predecessors=True)
    pred = pred[:nv].astype(np.int64)
    pred[pred == nv] = -9999
    return pred, nodes[1:]


def reference_annotations(edges: np.ndarray, triangle_edges: np.ndarray,
                          predecessor: np.ndarray,
                          distance: np.ndarray) -> tuple[np.ndarray, int]:
    """An annotation by reducing every triangle's boundary (the slow, direct path).

    Args:
        edges: (E, 2) sorted rows; triangle_edges: (F, 3);
        predecessor: (V,) a spanning forest (-9999 at roots); distance: (V,) from the
            roots (orders the reduction like persistence of a geodesic filtration).

    Returns:
        ((E, W) uint64 annotation, 0 on the forest's edges; g = b1).
    """
    nontree = np.flatnonzero(~in_forest(edges, predecessor))
    far = np.maximum(distance[edges[nontree, 0]], distance[edges[nontree, 1]])
    return _reduce_off_tree(len(edges), nontree[np.argsort(far, kind="stable")],
                            triangle_edges)


def _reduce_off_tree(num_edges: int, ordered: np.ndarray,
                     triangle_edges: np.ndarray) -> tuple[np.ndarray, int]:
    """An annotation that is 0 off ``ordered`` (the edges off a spanning tree, in the
    order the reduction takes them): the triangles' boundaries reduced over those edges,
    and each edge's class in the quotient.

    Returns:
        ((E, W) uint64 annotation, g).
    """
    rank_of_edge = np.full(num_edges, -1, dtype=np.int64)
    rank_of_edge[ordered] = np.arange(len(ordered))
    classes, g = quotient_classes(reduced_boundaries(rank_of_edge[triangle_edges]),
                                  len(ordered))
    ann = np.zeros((num_edges, max(1, (g + 63) // 64)), dtype=np.uint64)
    ann[ordered] = ints_to_words(classes, g)
    return ann, g


def reduced_boundaries(tri_ranks: np.ndarray) -> XorBasis:
    """The triangles' boundaries on the ranked edges (-1: an edge left out), reduced
    in order of their youngest edge (standard persistence order).

    Args:
        tri_ranks: (F, 3) each triangle's edge ranks.
    """
    tri_ranks = np.sort(tri_ranks, axis=1)
    tri_order = np.argsort(tri_ranks[:, 2], kind="stable")
    basis = XorBasis()
    for ranks in tri_ranks[tri_order].tolist():
        v = 0
        for r in ranks:
            if r >= 0:
                v ^= 1 << r
        if v:
            basis.insert(v)
    return basis


def quotient_classes(basis: XorBasis, m: int) -> tuple[list[int], int]:
    """Quotient coordinates of m ranked edges modulo the reduced boundaries.

    Free (non-pivot) ranks become the g generators; a pivot rank's class is the XOR
    of the classes of its vector's other (lower) bits.

    Returns:
        (the class of each rank as a g-bit int, g).
    """
    pivots = basis.pivots
    class_of_rank = [0] * m
    g = 0
    for k in range(m):
        vec = pivots.get(k)
        if vec is None:
            class_of_rank[k] = 1 << g
            g += 1
            continue
        rest = vec ^ (1 << k)
        c = 0
        while rest:
            low = rest & -rest
            c ^= class_of_rank[low.bit_length() - 1]
            rest ^= low
        class_of_rank[k] = c
    return class_of_rank, g
