"""An exact shortest basis of H1(K; Z2) of a simplicial complex, and loop helpers.

Method (Dey, Sun and Wang's candidate set with Busaryev et al.'s annotations,
made fast by three exact prunings):

1. Annotations. A shortest-path spanning tree T; the boundary of every
   triangle, restricted to non-tree edges, is reduced over GF(2). The quotient
   gives each edge a g-bit annotation (g = b1) such that the class of any cycle
   is the XOR of its edges' annotations (tree edges annotate to 0).
2. Candidates. For a root p with shortest-path tree T_p and any edge (u, v):
   the cycle T_p(p, u) + uv + T_p(v, p), whose class is the XOR of path
   annotations. By Horton's lemma, with unique shortest paths, every cycle of a
   shortest basis is such a candidate for *every* vertex p on it.
3. Exact prunings.
   * Roots: every non-trivial cycle contains an edge with a non-zero
     annotation, so the endpoints of those edges are enough roots.
   * Radius: the greedy basis is elementwise shortest (Gale), so the longest
     element U of any basis found so far bounds every optimal element; an
     optimal cycle through p stays within U/2 of p, so Dijkstra stops there.
   * Classes: among candidates of one class only the shortest can be chosen.
4. Greedy by length with a GF(2) independence test picks g cycles; each is
   trimmed to a simple cycle (the common tree prefix cancels, same class,
   never longer).

Edge weights get a deterministic relative perturbation of 1e-11 so shortest
paths are unique (Horton's lemma needs it); reported lengths are the true ones.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components, dijkstra

from .complex import SimplicialComplex
from .gf2 import XorBasis, ints_to_words, words_to_int

_PERTURBATION = 1e-11


@dataclass(frozen=True)
class Loop:
    """One element of a homology basis: a closed polyline on the complex.

    Attributes:
        vertices: (k,) indices into the complex's points, cyclic order, the first
            vertex not repeated at the end.
        points: (k, 3) positions of those vertices.
        length: Euclidean length of the closed polyline (m).
        birth: filtration value (longest edge, m) at which this cycle exists.
        death: filtration value at which its class becomes a boundary in the
            Delaunay edge-length filtration (m); inf if it never does.
    """

    vertices: np.ndarray
    points: np.ndarray
    length: float
    birth: float
    death: float = float("inf")

    @property
    def persistence(self) -> tuple[float, float]:
        return (self.birth, self.death)

    def to_json(self) -> dict:
        return {
            "vertices": [int(v) for v in self.vertices],
            "points": self.points.tolist(),
            "length": float(self.length),
            "persistence": [float(self.birth), _json_float(self.death)],
        }


def _json_float(x: float):
    return float(x) if np.isfinite(x) else None


@dataclass
class HomologyBasis:
    """The result of :func:`shortest_homology_basis`.

    Attributes:
        loops: the g loops, shortest first.
        betti1: b1 of the complex (== len(loops)).
        annotations: (E, W) uint64 annotation of every edge of the complex.
        timings: seconds spent in each stage.
        roots_used: how many Dijkstra roots the exact search needed.
    """

    loops: list[Loop]
    betti1: int
    annotations: np.ndarray = field(repr=False)
    timings: dict[str, float] = field(default_factory=dict)
    roots_used: int = 0


def _edge_graph(num_vertices: int, edges: np.ndarray, weights: np.ndarray) -> sp.csr_matrix:
    rows = np.concatenate([edges[:, 0], edges[:, 1]])
    cols = np.concatenate([edges[:, 1], edges[:, 0]])
    data = np.concatenate([weights, weights])
    return sp.csr_matrix((data, (rows, cols)), shape=(num_vertices, num_vertices))


def perturbed_weights(lengths: np.ndarray, seed: int = 0) -> np.ndarray:
    """Edge lengths with a tiny deterministic relative perturbation (unique paths)."""
    rng = np.random.default_rng(seed)
    return lengths * (1.0 + _PERTURBATION * rng.random(len(lengths)))


def spanning_forest(graph: sp.csr_matrix, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A shortest-path forest, one root per component (the vertex nearest its centroid).

    Returns:
        predecessor: (V,) parent of each vertex, -9999 at roots.
        distance: (V,) distance from the vertex's root.
    """
    ncomp, labels = connected_components(graph, directed=False)
    roots = []
    for c in range(ncomp):
        members = np.flatnonzero(labels == c)
        centre = points[members].mean(axis=0)
        roots.append(members[np.argmin(np.linalg.norm(points[members] - centre, axis=1))])
    dist, pred, _ = dijkstra(graph, directed=False, indices=roots, min_only=True,
                             return_predecessors=True)
    return pred, dist


def edge_annotations(
    num_vertices: int,
    edges: np.ndarray,
    triangle_edges: np.ndarray,
    predecessor: np.ndarray,
    distance: np.ndarray,
    collapse: bool = True,
) -> tuple[list[int], int]:
    """Z2 annotation of every edge: the class of its fundamental cycle.

    Args:
        num_vertices: number of vertices V.
        edges: (E, 2) sorted vertex pairs.
        triangle_edges: (F, 3) edge indices of each triangle.
        predecessor: (V,) the spanning forest (-9999 at roots).
        distance: (V,) distance from the root in that forest (orders the reduction).
        collapse: collapse free edges first (exact; see :func:`collapse_free_edges`).

    Returns:
        (annotations, g): a list of E Python ints of g bits each, and g = b1.
    """
    order = _nontree_edges_by_distance(num_vertices, edges, predecessor, distance)
    rank_of_edge = np.full(len(edges), -1, dtype=np.int64)
    rank_of_edge[order] = np.arange(len(order))
    tri_ranks = rank_of_edge[triangle_edges]
    # Elementary collapses first (exact: a homotopy equivalence); only the core that
    # does not collapse goes through the GF(2) reduction.
    collapses, core = (collapse_free_edges(tri_ranks, len(order)) if collapse
                       else ([], np.ones(len(tri_ranks), dtype=bool)))
    collapsed = {e for e, _ in collapses}
    class_of_rank, g = _quotient_classes(_reduced_boundaries(tri_ranks[core]), len(order),
                                         collapsed)
    for e, others in reversed(collapses):  # the triangle's boundary is 0 in homology
        c = 0
        for f in others:
            c ^= class_of_rank[f]
        class_of_rank[e] = c
    annotations = [0] * len(edges)
    for k, e in enumerate(order.tolist()):
        annotations[e] = class_of_rank[k]
    return annotations, g


def collapse_free_edges(tri_ranks: np.ndarray, m: int) -> tuple[list, np.ndarray]:
    """Elementary collapses of free non-tree edges, repeated while any is free.

    An edge (rank) in exactly one remaining triangle goes with that triangle: its class
    is then the XOR of the triangle's other edges' classes.

    Args:
        tri_ranks: (F, 3) each triangle's non-tree edge ranks, -1 for tree edges.
        m: the number of non-tree edges.

    Returns:
        (collapses: [(rank, (other ranks,))] in collapse order, (F,) bool mask of the
        triangles that remain).
    """
    flat = tri_ranks.ravel()
    valid = flat >= 0
    tri_of = np.repeat(np.arange(len(tri_ranks)), 3)[valid]
    ranks = flat[valid]
    count = np.bincount(ranks, minlength=m)
    by_rank = np.argsort(ranks, kind="stable")
    start = np.r_[0, np.cumsum(count)]
    incident = tri_of[by_rank].tolist()
    start, count = start.tolist(), count.tolist()
    rows = tri_ranks.tolist()
    alive = [True] * len(rows)
    queue = [e for e in range(m) if count[e] == 1]
    collapses = []
    while queue:
        e = queue.pop()
        if count[e] != 1:
            continue
        t = next(t for t in incident[start[e]:start[e + 1]] if alive[t])
        alive[t] = False
        others = tuple(f for f in rows[t] if f >= 0 and f != e)
        collapses.append((e, others))
        count[e] = 0
        for f in others:
            count[f] -= 1
            if count[f] == 1:
                queue.append(f)
    return collapses, np.array(alive, dtype=bool)


def redundant_triangles(num_vertices, triangles, tetrahedra):
    """(F,) bool: triangles whose boundaries the other triangles span.

    Elementary collapses of the tetrahedra: a triangle that is a face of exactly one
    remaining tetrahedron goes with it (its boundary is the sum of the tetrahedron's
    other faces), repeated while any is free. Tetrahedra that do not collapse (a
    cavity's walls) each give up one face over a spanning forest of them. H1 and its
    annotations are unchanged, and what is left is a 2-complex that collapses further
    (see :func:`collapse_free_edges`).

    Args:
        num_vertices: V; triangles: (F, 3) and tetrahedra: (T, 4) sorted vertex rows.
    """
    removable = np.zeros(len(triangles), dtype=bool)
    if len(tetrahedra) == 0:
        return removable
    face_tri = _tetrahedron_faces(num_vertices, triangles, tetrahedra)
    count = np.bincount(face_tri.ravel(), minlength=len(triangles)).tolist()
    tets_of = [[] for _ in range(len(triangles))]
    for t, faces in enumerate(face_tri.tolist()):
        for f in faces:
            tets_of[f].append(t)
    faces_of = face_tri.tolist()
    alive = [True] * len(faces_of)
    queue = [f for f in range(len(triangles)) if count[f] == 1]
    while queue:
        f = queue.pop()
        if count[f] != 1:
            continue
        t = next(t for t in tets_of[f] if alive[t])
        alive[t] = False
        removable[f] = True
        for g in faces_of[t]:
            count[g] -= 1
            if count[g] == 1 and not removable[g]:
                queue.append(g)
    rest = np.flatnonzero(alive)
    if len(rest):
        removable |= _forest_redundant(face_tri[rest], len(triangles), removable)
    return removable


def _tetrahedron_faces(num_vertices: int, triangles: np.ndarray,
                       tetrahedra: np.ndarray) -> np.ndarray:
    """(T, 4) the index in ``triangles`` of each tetrahedron's faces."""
    n = np.int64(num_vertices)
    tri_keys = (triangles[:, 0] * n + triangles[:, 1]) * n + triangles[:, 2]
    order = np.argsort(tri_keys)
    faces = np.stack([tetrahedra[:, [1, 2, 3]], tetrahedra[:, [0, 2, 3]],
                      tetrahedra[:, [0, 1, 3]], tetrahedra[:, [0, 1, 2]]], axis=1)
    keys = (faces[..., 0] * n + faces[..., 1]) * n + faces[..., 2]
    return order[np.searchsorted(tri_keys, keys, sorter=order)]


def _forest_redundant(face_tri: np.ndarray, num_triangles: int,
                      removed: np.ndarray) -> np.ndarray:
    """For tetrahedra that did not collapse: over a spanning forest of them (joined by
    shared triangles), each gives up the triangle to its parent and each root one more
    face not yet removed."""
    out = np.zeros(num_triangles, dtype=bool)
    T = len(face_tri)
    tet_of = np.repeat(np.arange(T), 4)
    tri = face_tri.ravel()
    srt = np.argsort(tri, kind="stable")
    tri_s, tet_s = tri[srt], tet_of[srt]
    pair = np.flatnonzero(tri_s[1:] == tri_s[:-1])
    graph = sp.coo_matrix((tri_s[pair] + 1, (tet_s[pair], tet_s[pair + 1])),
                          shape=(T, T)).tocsr()
    graph = graph + graph.T
    ncomp, labels = connected_components(graph, directed=False)
    for c in range(ncomp):
        root = int(np.flatnonzero(labels == c)[0])
        nodes, pred = breadth_first_order(graph, root, directed=False, return_predecessors=True)
        child = nodes[1:]
        out[np.asarray(graph[child, pred[child]]).ravel() - 1] = True
        for f in face_tri[root]:
            if not out[f] and not removed[f]:
                out[f] = True
                break
    return out


def _nontree_edges_by_distance(num_vertices: int, edges: np.ndarray, predecessor: np.ndarray,
                               distance: np.ndarray) -> np.ndarray:
    """Indices of the edges not in the spanning forest, nearest to the root first, so
    that the reduction behaves like persistence of a geodesic filtration (low fill-in)."""
    child = np.flatnonzero(predecessor >= 0)
    tree_keys = np.minimum(child, predecessor[child]) * num_vertices + np.maximum(
        child, predecessor[child]
    )
    edge_keys = edges[:, 0] * num_vertices + edges[:, 1]
    nontree = np.flatnonzero(~np.isin(edge_keys, tree_keys))
    far = np.maximum(distance[edges[nontree, 0]], distance[edges[nontree, 1]])
    return nontree[np.argsort(far, kind="stable")]


def _reduced_boundaries(tri_ranks: np.ndarray) -> XorBasis:
    """The triangles' boundaries on the non-tree edges (ranks; -1 for tree edges),
    reduced in order of their youngest edge (standard persistence order)."""
    tri_ranks = np.sort(tri_ranks, axis=1)
    tri_order = np.argsort(tri_ranks[:, 2], kind="stable")
    basis = XorBasis()
    for ranks in tri_ranks[tri_order].tolist():
        v = 0
        for r in ranks:
            if r >= 0:
                v |= 1 << r
        if v:
            basis.insert(v)
    return basis


def _quotient_classes(basis: XorBasis, m: int,
                      skip: set | frozenset = frozenset()) -> tuple[list[int], int]:
    """Quotient coordinates of the m non-tree edge ranks: free (non-pivot) ranks become
    the g generators; a pivot rank's class is the XOR of the classes of its vector's
    other (lower) bits. Ranks in ``skip`` (collapsed) are left to the caller. Returns
    (class of each rank as a g-bit int, g)."""
    pivots = basis.pivots
    class_of_rank = [0] * m
    g = 0
    for k in range(m):
        if k in skip:
            continue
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


def _path_annotations(pred: np.ndarray, pred_ann: np.ndarray) -> np.ndarray:
    """XOR of edge annotations along each vertex's tree path to its root.

    Args:
        pred: (c, V) parent index per root-row (self at roots/unreached).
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


def shortest_homology_basis(
    complex_: SimplicialComplex,
    chunk_size: int = 64,
    compute_persistence: bool = True,
    seed: int = 0,
    collapse: bool = True,
) -> HomologyBasis:
    """An exact shortest basis of H1(K; Z2), edge weights = Euclidean length.

    Three stages: annotate the edges with their H1 classes; from a vertex cover of
    the annotated edges, grow shortest-path trees and keep, per class, the shortest
    (tree path + edge) cycle, stopping once no root can improve the basis; then pick
    the basis greedily by length and extract its cycles.

    Args:
        complex_: the complex (see :func:`filtered_delaunay`).
        chunk_size: roots per batched Dijkstra call (memory ~ chunk * E).
        compute_persistence: also compute each loop's death in the Delaunay
            edge-length filtration (needs ``complex_.delaunay``).
        seed: seed of the tie-breaking weight perturbation and root order.
        collapse: collapse the complex before the GF(2) reduction (exact; False: the slow path).

    Returns:
        A :class:`HomologyBasis` with b1 loops sorted by length. Their total
        length is minimal among all bases of H1(K; Z2).
    """
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    search, ann_ints, ann = _annotated_search(complex_, seed, collapse)
    g = complex_.betti[1]
    timings["annotations"] = time.perf_counter() - t0
    if g == 0:
        return HomologyBasis(loops=[], betti1=0, annotations=ann, timings=timings)

    t1 = time.perf_counter()
    roots = annotation_vertex_cover(complex_.edges[ann.any(axis=1)])
    roots = roots[np.random.default_rng(seed).permutation(len(roots))]
    best = _shortest_cycle_per_class(search, roots, g, chunk_size)
    timings["candidates"] = time.perf_counter() - t1

    t2 = time.perf_counter()
    chosen = _greedy(best, search.words)
    if len(chosen) != g:
        raise RuntimeError(f"internal error: found {len(chosen)} independent loops, b1 = {g}")
    loops = []
    for key in chosen:
        _, root, edge = best[key]
        cycle = _extract_cycle(search.graph, root, complex_.edges[edge])
        loops.append(_make_loop(complex_.points, cycle))
    loops.sort(key=lambda lp: lp.length)
    timings["extraction"] = time.perf_counter() - t2
    if compute_persistence and complex_.delaunay is not None:
        t3 = time.perf_counter()
        deaths = loop_deaths(complex_, ann_ints, g, [_loop_class(lp, complex_, ann_ints)
                                                        for lp in loops])
        loops = [Loop(lp.vertices, lp.points, lp.length, lp.birth, d)
                 for lp, d in zip(loops, deaths)]
        timings["persistence"] = time.perf_counter() - t3
    return HomologyBasis(loops=loops, betti1=g, annotations=ann, timings=timings,
                         roots_used=len(roots))


@dataclass
class _CycleSearch:
    """What the candidate search reads: the weighted edge graph and the edges' classes.

    Attributes:
        graph: (nv, nv) symmetric CSR of perturbed edge weights.
        weights: (E,) the perturbed weights.
        e0, e1: (E,) edge endpoints (e0 < e1); edge_keys: (E,) sorted e0 * nv + e1.
        ann_words: (W, E) each edge's annotation, one uint64 row per 64 classes.
    """

    graph: object
    weights: np.ndarray
    e0: np.ndarray
    e1: np.ndarray
    edge_keys: np.ndarray
    ann_words: np.ndarray

    @property
    def nv(self) -> int:
        return self.graph.shape[0]

    @property
    def words(self) -> int:
        return self.ann_words.shape[0]


def _annotated_search(complex_: SimplicialComplex, seed: int, collapse: bool = True):
    """(the search data, the annotations as ints, as (E, W) words) of a complex."""
    points, edges = complex_.points, complex_.edges
    nv = len(points)
    weights = perturbed_weights(complex_.edge_lengths, seed)
    graph = _edge_graph(nv, edges, weights)
    pred0, dist0 = spanning_forest(graph, points)
    # Triangles the tetrahedra make redundant do not change H1: leave them out.
    keep = (~redundant_triangles(nv, complex_.triangles, complex_.tetrahedra) if collapse
            else np.ones(len(complex_.triangles), dtype=bool))
    ann_ints, g = edge_annotations(nv, edges, complex_.triangle_edges[keep], pred0, dist0,
                                   collapse)
    if g != complex_.betti[1]:
        raise RuntimeError(
            f"internal error: annotation dimension {g} != b1 = {complex_.betti[1]}"
        )
    ann = ints_to_words(ann_ints, g)
    search = _CycleSearch(graph, weights, edges[:, 0], edges[:, 1],
                          edges[:, 0] * nv + edges[:, 1], np.ascontiguousarray(ann.T))
    return search, ann_ints, ann


def _shortest_cycle_per_class(search: _CycleSearch, roots: np.ndarray, g: int,
                              chunk_size: int) -> dict[bytes, tuple[float, int, int]]:
    """Per H1 class (its annotation bytes): the shortest (length, root, edge) candidate.

    A cycle through root r is at most twice as long as r's distance to its farthest
    vertex, so once a basis of length-at-most ``upper`` cycles is found, searches are
    cut off at upper / 2.
    """
    best: dict[bytes, tuple[float, int, int]] = {}
    upper = np.inf
    start = 0
    size = 4  # small first chunks tighten the radius bound early
    while start < len(roots):
        chunk = roots[start : start + size]
        start += len(chunk)
        size = min(2 * size, chunk_size)
        found = _chunk_candidates(search, chunk, upper)
        if found is None:
            continue
        rr, ee, lens, cls = found
        order = np.argsort(lens, kind="stable")
        cls_sorted = np.ascontiguousarray(cls[order])
        _, first = np.unique(cls_sorted.view(f"V{8 * search.words}").reshape(-1),
                             return_index=True)
        for j in first.tolist():
            k = order[j]
            key = cls_sorted[j].tobytes()
            length = float(lens[k])
            prev = best.get(key)
            if prev is None or length < prev[0]:
                best[key] = (length, int(chunk[rr[k]]), int(ee[k]))
        chosen = _greedy(best, search.words)
        if len(chosen) == g:
            upper = max(best[key][0] for key in chosen)
    return best


def _chunk_candidates(search: _CycleSearch, chunk: np.ndarray, upper: float):
    """The non-trivial (tree path + edge) cycles of a chunk of roots, or None.

    Returns:
        (rr, ee, lens, cls): per candidate its row in ``chunk``, its closing edge, its
        length and its class (n, W) as annotation words.
    """
    nv, ne, words = search.nv, len(search.e0), search.words
    e0, e1, ann_words = search.e0, search.e1, search.ann_words
    limit = upper * 0.5 * (1 + 1e-9) if np.isfinite(upper) else np.inf
    # The graph is stored symmetric, so the directed search is the undirected one.
    dist, pred = dijkstra(search.graph, directed=True, indices=chunk, limit=limit,
                          return_predecessors=True)
    cols = np.broadcast_to(np.arange(nv), (len(chunk), nv))
    has_parent = pred >= 0
    parent = np.where(has_parent, pred, cols)
    lo, hi = np.minimum(parent, cols), np.maximum(parent, cols)
    eidx = np.minimum(np.searchsorted(search.edge_keys, lo * nv + hi), ne - 1)
    pred_ann = np.where(has_parent[None], ann_words[:, eidx], np.uint64(0))
    path_ann = _path_annotations(parent, pred_ann)
    # Candidate (root, edge): length and class, one contiguous gather per word.
    cand_len = np.take(dist, e0, axis=1)
    cand_len += np.take(dist, e1, axis=1)
    cand_len += search.weights
    keep = np.zeros(cand_len.shape, dtype=bool)
    for w in range(words):
        cw = np.take(path_ann[w], e0, axis=1)
        cw ^= np.take(path_ann[w], e1, axis=1)
        cw ^= ann_words[w]
        keep |= cw != 0
    keep &= cand_len <= (upper * (1 + 1e-9) if np.isfinite(upper) else np.inf)
    rr, ee = np.nonzero(keep)
    if len(rr) == 0:
        return None
    cls = np.stack([path_ann[w][rr, e0[ee]] ^ path_ann[w][rr, e1[ee]] ^ ann_words[w][ee]
                    for w in range(words)], axis=1)
    return rr, ee, cand_len[rr, ee], cls


def annotation_vertex_cover(edges: np.ndarray) -> np.ndarray:
    """A small vertex cover of the edges that carry a non-zero annotation.

    Every non-trivial cycle uses such an edge, so a cover meets every cycle of
    a shortest basis: these vertices are the only roots the search needs.
    Greedy by degree (the cut edges form a thin, nearly bipartite band).

    Args:
        edges: (k, 2) vertex pairs.

    Returns:
        (r,) vertex indices.
    """
    if len(edges) == 0:
        return np.zeros(0, dtype=np.int64)
    remaining = np.ones(len(edges), dtype=bool)
    incident: dict[int, list[int]] = {}
    for i, (a, b) in enumerate(edges.tolist()):
        incident.setdefault(a, []).append(i)
        incident.setdefault(b, []).append(i)
    degree = {v: len(es) for v, es in incident.items()}
    cover = []
    # Priority queue by degree; stale entries are skipped.
    heap = [(-d, v) for v, d in degree.items()]
    heapq.heapify(heap)
    while heap:
        d, v = heapq.heappop(heap)
        if -d != degree[v] or degree[v] == 0:
            continue
        cover.append(v)
        for i in incident[v]:
            if remaining[i]:
                remaining[i] = False
                a, b = edges[i]
                other = int(b) if int(a) == v else int(a)
                degree[other] -= 1
                if degree[other] > 0:
                    heapq.heappush(heap, (-degree[other], other))
        degree[v] = 0
    return np.sort(np.asarray(cover, dtype=np.int64))


def _greedy(best: dict[bytes, tuple[float, int, int]], words: int) -> list[bytes]:
    """Keys of the classes the greedy algorithm picks, shortest first."""
    basis = XorBasis()
    chosen = []
    for key in sorted(best, key=lambda k: best[k][0]):
        v = words_to_int(np.frombuffer(key, dtype=np.uint64, count=words))
        if basis.insert(v):
            chosen.append(key)
    return chosen


def _tree_path(pred: np.ndarray, target: int) -> list[int]:
    path = [target]
    while pred[path[-1]] >= 0:
        path.append(int(pred[path[-1]]))
    return path[::-1]


def _extract_cycle(graph: sp.csr_matrix, root: int, edge: np.ndarray) -> list[int]:
    """The simple cycle T_root(root, u) + uv + T_root(v, root) with its common prefix cut."""
    _, pred = dijkstra(graph, directed=True, indices=root, return_predecessors=True)
    pu = _tree_path(pred, int(edge[0]))
    pv = _tree_path(pred, int(edge[1]))
    k = 0
    while k < min(len(pu), len(pv)) and pu[k] == pv[k]:
        k += 1
    return pu[k - 1 :] + pv[k:][::-1]


def canonical_cycle(vertices) -> np.ndarray:
    """Fix the orientation convention: start at the smallest vertex index and go
    towards the smaller of its two neighbours."""
    v = np.asarray(vertices, dtype=np.int64)
    i = int(np.argmin(v))
    v = np.roll(v, -i)
    if len(v) > 2 and v[-1] < v[1]:
        v = np.concatenate([v[:1], v[1:][::-1]])
    return v


def _make_loop(points: np.ndarray, cycle: list[int]) -> Loop:
    verts = canonical_cycle(cycle)
    pts = points[verts]
    seg = np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1)
    return Loop(vertices=verts, points=pts, length=float(seg.sum()), birth=float(seg.max()))


def _loop_class(loop: Loop, complex_: SimplicialComplex, ann_ints: list[int]) -> int:
    nv = len(complex_.points)
    v = loop.vertices
    a, b = np.minimum(v, np.roll(v, -1)), np.maximum(v, np.roll(v, -1))
    keys = complex_.edges[:, 0] * nv + complex_.edges[:, 1]
    idx = np.searchsorted(keys, a * nv + b)
    c = 0
    for e in idx.tolist():
        c ^= ann_ints[e]
    return c


def loop_deaths(
    complex_: SimplicialComplex, ann_ints: list[int], g: int, loop_classes: list[int]
) -> list[float]:
    """Death of each loop's class in the Delaunay edge-length filtration.

    Faces longer than ``max_edge`` are added in filtration order; each new edge
    is a new coordinate above the g old ones. A triangle's boundary is a
    relation; once a relation reduces to old coordinates only, it kills that
    class of H1(K). A loop dies when its class enters the killed span.
    """
    dt = complex_.delaunay
    max_edge = complex_.max_edge
    nv = len(complex_.points)
    old_keys = complex_.edges[:, 0] * nv + complex_.edges[:, 1]
    all_keys = dt.edges[:, 0] * nv + dt.edges[:, 1]
    old_index = np.searchsorted(old_keys, all_keys)
    old_index = np.minimum(old_index, max(len(old_keys) - 1, 0))
    is_old = dt.edge_length <= max_edge
    coord = [0] * len(dt.edges)
    for e in np.flatnonzero(is_old).tolist():
        coord[e] = ann_ints[old_index[e]]
    new_edges = np.flatnonzero(~is_old)
    new_edges = new_edges[np.argsort(dt.edge_length[new_edges], kind="stable")]
    for k, e in enumerate(new_edges.tolist()):
        coord[e] = 1 << (g + k)
    tris = np.flatnonzero(dt.triangle_value > max_edge)
    tris = tris[np.argsort(dt.triangle_value[tris], kind="stable")]
    deaths = [float("inf")] * len(loop_classes)
    alive = set(range(len(loop_classes)))
    relations = XorBasis()
    killed = XorBasis()
    tri_edges = dt.triangle_edges
    values = dt.triangle_value
    for t in tris.tolist():
        e0, e1, e2 = tri_edges[t]
        r = relations.insert(coord[e0] ^ coord[e1] ^ coord[e2])
        if r and r.bit_length() <= g:
            killed.insert(r)
            for i in list(alive):
                if killed.contains(loop_classes[i]):
                    deaths[i] = float(values[t])
                    alive.discard(i)
            if not alive:
                break
    return deaths


def resample_loop(points: np.ndarray, max_segment: float) -> np.ndarray:
    """Subdivide a closed polyline so no segment is longer than ``max_segment``.

    The original vertices are kept; each segment is split into equal parts.

    Args:
        points: (k, 3) closed polyline (first vertex not repeated).
        max_segment: longest allowed segment (m), > 0.

    Returns:
        (k', 3) refined closed polyline, k' >= k.
    """
    if not max_segment > 0:
        raise ValueError(f"max_segment must be positive, got {max_segment}")
    pts = np.asarray(points, dtype=float)
    nxt = np.roll(pts, -1, axis=0)
    seg_len = np.linalg.norm(nxt - pts, axis=1)
    parts = np.maximum(1, np.ceil(seg_len / max_segment - 1e-12).astype(int))
    out = []
    for a, b, n in zip(pts, nxt, parts):
        t = np.arange(n)[:, None] / n
        out.append(a + t * (b - a))
    return np.concatenate(out, axis=0)
