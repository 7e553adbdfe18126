"""An exact shortest basis of H1(K; Z2) of a simplicial complex, and loop helpers.

Method (Dey, Sun and Wang's candidate set with Busaryev et al.'s annotations,
made fast by collapses and exact prunings):

1. Annotations (:mod:`.annotation`): the complex is collapsed to its core, the core
   reduced over GF(2), and each edge given a g-bit class (g = b1) such that the class
   of any cycle is the XOR of its edges'; then the annotation is moved onto a
   shortest-path tree T, so it is non-zero only on a thin cut.
2. Candidates (:mod:`.cycle_search`): from a vertex cover of that cut, shortest-path
   trees give (tree path + edge) cycles; Horton's lemma makes every cycle of a
   shortest basis one of them. Radius, neighbour and class bounds prune the search.
3. Greedy by length with a GF(2) independence test picks g cycles; each is
   trimmed to a simple cycle (the common tree prefix cancels, same class,
   never longer).

Edge weights get a deterministic relative perturbation of 1e-11 so shortest
paths are unique (Horton's lemma needs it); reported lengths are the true ones.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from .annotation import (
    collapsed_annotations,
    edge_graph,
    perturbed_weights,
    rebase,
    reference_annotations,
    spanning_forest,
)
from .complex import SimplicialComplex
from .cycle_search import (
    CycleSearch,
    annotation_vertex_cover,
    greedy_basis,
    shortest_cycle_per_class,
)
from .gf2 import XorBasis, words_to_int, words_to_ints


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
        hole: the empty-disc test's evidence (topology.holes), when it was run.
    """

    vertices: np.ndarray
    points: np.ndarray
    length: float
    birth: float
    death: float = float("inf")
    hole: object = None

    @property
    def persistence(self) -> tuple[float, float]:
        return (self.birth, self.death)

    def to_json(self) -> dict:
        return {
            "vertices": [int(v) for v in self.vertices],
            "points": self.points.tolist(),
            "length": float(self.length),
            "persistence": [float(self.birth), _json_float(self.death)],
            **({"hole": self.hole.to_json()} if self.hole is not None else {}),
        }


def _json_float(x: float):
    return float(x) if np.isfinite(x) else None


@dataclass
class HomologyBasis:
    """The result of :func:`shortest_homology_basis`.

    Attributes:
        loops: the g loops, shortest first.
        betti1: b1 of the complex (== len(loops)).
        annotations: (E, W) uint64 annotation of every edge of the complex (0 on the
            shortest-path tree the search grew from).
        timings: seconds spent in each stage.
        roots_used: how many roots the exact search grew trees from.
        roots_skipped: roots of the vertex cover that a searched neighbour's bound
            showed no shortest basis cycle can pass through.
    """

    loops: list[Loop]
    betti1: int
    annotations: np.ndarray = field(repr=False)
    timings: dict[str, float] = field(default_factory=dict)
    roots_used: int = 0
    roots_skipped: int = 0


def shortest_homology_basis(
    complex_: SimplicialComplex,
    *,
    compute_persistence: bool = True,
    seed: int = 0,
    collapse: bool = True,
    max_entries: int = 2_000_000,
    skip_roots: bool = True,
) -> HomologyBasis:
    """An exact shortest basis of H1(K; Z2), edge weights = Euclidean length.

    Three stages: annotate the edges with their H1 classes; from a vertex cover of
    the annotated edges, grow shortest-path trees and keep, per class, the shortest
    (tree path + edge) cycle, stopping once no root can improve the basis; then pick
    the basis greedily by length and extract its cycles.

    Args:
        complex_: the complex (see :func:`~drake_holegrasp.topology.scale.filtered_delaunay`).
        compute_persistence: also compute each loop's death in the Delaunay
            edge-length filtration (needs ``complex_.delaunay``).
        seed: seed of the tie-breaking weight perturbation and root order.
        collapse: collapse the complex before the GF(2) reduction (exact; False: the
            slow path that reduces every triangle, for tests).
        max_entries: (root, edge) pairs per batched Dijkstra (memory ~ 40 B each).
        skip_roots: skip the roots a searched neighbour rules out (exact; False searches
            every root of the cover, for tests).

    Returns:
        A :class:`HomologyBasis` with b1 loops sorted by length. Their total
        length is minimal among all bases of H1(K; Z2).
    """
    timings: dict[str, float] = {}
    g = complex_.betti[1]
    if g == 0:  # no class to find (an edge-less complex among them)
        return HomologyBasis(loops=[], betti1=0, timings=timings,
                             annotations=np.zeros((len(complex_.edges), 0), dtype=np.uint64))
    t0 = time.perf_counter()
    search = annotated_search(complex_, seed, collapse)
    ann = np.ascontiguousarray(search.ann_words.T)
    timings["annotations"] = time.perf_counter() - t0

    t1 = time.perf_counter()
    roots = annotation_vertex_cover(complex_.edges[search.cut_edges])
    roots = roots[np.random.default_rng(seed).permutation(len(roots))]
    best, stats = shortest_cycle_per_class(search, roots, g, max_entries=max_entries,
                                           skip_roots=skip_roots)
    timings["candidates"] = time.perf_counter() - t1

    t2 = time.perf_counter()
    loops = _basis_loops(best, search, complex_, g)
    timings["extraction"] = time.perf_counter() - t2
    if compute_persistence and complex_.delaunay is not None:
        t3 = time.perf_counter()
        deaths = loop_deaths(complex_, ann, g, [_loop_class(lp, complex_, ann)
                                                for lp in loops])
        loops = [Loop(lp.vertices, lp.points, lp.length, lp.birth, d)
                 for lp, d in zip(loops, deaths)]
        timings["persistence"] = time.perf_counter() - t3
    return HomologyBasis(loops=loops, betti1=g, annotations=ann, timings=timings,
                         roots_used=stats.roots_searched, roots_skipped=stats.roots_skipped)


def annotated_search(complex_: SimplicialComplex, seed: int = 0,
                     collapse: bool = True) -> CycleSearch:
    """The search data of a complex: its weighted graph and an annotation that is 0
    on a shortest-path forest (rooted at each component's most central vertex)."""
    points, edges = complex_.points, complex_.edges
    nv = len(points)
    weights = perturbed_weights(complex_.edge_lengths, seed)
    graph = edge_graph(nv, edges, weights)
    pred0, dist0 = spanning_forest(graph, points)
    if collapse:
        ann, g = collapsed_annotations(nv, edges, complex_.triangles, complex_.triangle_edges,
                                       tetrahedra=complex_.tetrahedra)
        ann = rebase(ann, edges, pred0)
    else:
        ann, g = reference_annotations(edges, complex_.triangle_edges, pred0, dist0)
    if g != complex_.betti[1]:
        raise RuntimeError(
            f"internal error: annotation dimension {g} != b1 = {complex_.betti[1]}"
        )
    return CycleSearch(graph, weights, edges[:, 0], edges[:, 1],
                       edges[:, 0] * nv + edges[:, 1], np.ascontiguousarray(ann.T))


def _basis_loops(best: dict, search: CycleSearch, complex_: SimplicialComplex,
                 g: int) -> list[Loop]:
    """The greedy basis of the candidates, as simple loops sorted by length."""
    chosen = greedy_basis(best, search.words)
    if len(chosen) != g:
        raise RuntimeError(f"internal error: found {len(chosen)} independent loops, b1 = {g}")
    loops = []
    for key in chosen:
        _, root, edge = best[key]
        cycle = _extract_cycle(search.graph, root, complex_.edges[edge])
        loops.append(_make_loop(complex_.points, cycle))
    return sorted(loops, key=lambda lp: lp.length)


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


def _loop_class(loop: Loop, complex_: SimplicialComplex, ann: np.ndarray) -> int:
    """The class of a loop: the XOR of its edges' annotations (ann: (E, W))."""
    nv = len(complex_.points)
    v = loop.vertices
    a, b = np.minimum(v, np.roll(v, -1)), np.maximum(v, np.roll(v, -1))
    keys = complex_.edges[:, 0] * nv + complex_.edges[:, 1]
    idx = np.searchsorted(keys, a * nv + b)
    return words_to_int(np.bitwise_xor.reduce(ann[idx], axis=0))


def loop_deaths(
    complex_: SimplicialComplex, ann: np.ndarray, g: int, loop_classes: list[int]
) -> list[float]:
    """Death of each loop's class in the Delaunay edge-length filtration.

    Faces longer than ``max_edge`` are added in filtration order; each new edge
    is a new coordinate above the g old ones. A triangle's boundary is a
    relation; once a relation reduces to old coordinates only, it kills that
    class of H1(K). A loop dies when its class enters the killed span.

    Args:
        complex_: the complex, with its Delaunay data.
        ann: (E, W) the annotation of the complex's edges.
        g: b1; loop_classes: each loop's class as a g-bit int.
    """
    dt = complex_.delaunay
    max_edge = complex_.max_edge
    nv = len(complex_.points)
    old_keys = complex_.edges[:, 0] * nv + complex_.edges[:, 1]
    all_keys = dt.edges[:, 0] * nv + dt.edges[:, 1]
    old_index = np.searchsorted(old_keys, all_keys)
    old_index = np.minimum(old_index, max(len(old_keys) - 1, 0))
    is_old = dt.edge_value <= max_edge
    coord = [0] * len(dt.edges)
    tris = np.flatnonzero(dt.triangle_value > max_edge)
    # Only the old edges of the triangles still to come need their class as an int.
    touched = np.unique(dt.triangle_edges[tris].ravel())
    touched = touched[is_old[touched]]
    for e, c in zip(touched.tolist(), words_to_ints(ann[old_index[touched]])):
        coord[e] = c
    new_edges = np.flatnonzero(~is_old)
    new_edges = new_edges[np.argsort(dt.edge_value[new_edges], kind="stable")]
    for k, e in enumerate(new_edges.tolist()):
        coord[e] = 1 << (g + k)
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
