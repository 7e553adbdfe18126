"""The candidate search: per H1 class, the shortest (tree path + edge + tree path) cycle.

For a root p with shortest-path tree T_p and an edge (u, v), the cycle
T_p(p, u) + uv + T_p(v, p) has the class P(u) + ann(uv) + P(v), P the path
annotations. By Horton's lemma (shortest paths unique), every cycle of a shortest
basis is such a candidate for every vertex on it. Four exact prunings:

* Roots: every non-trivial cycle uses an edge with a non-zero annotation, so a vertex
  cover of those edges is enough roots.
* Radius: the greedy basis is elementwise shortest (Gale), so the longest element U of
  any basis found so far bounds every optimal element; an optimal cycle through p
  stays within U/2 of p, so Dijkstra stops there.
* Neighbours: the shortest non-trivial cycle through a root changes by at most twice
  the distance between roots, so a root whose search certifies that its own cycles
  are all much longer than U rules out the roots near it (see
  :func:`shortest_cycle_per_class`).
* Classes: among candidates of one class only the shortest can be chosen.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse.csgraph import dijkstra

from .annotation import path_annotations
from .gf2 import XorBasis, words_to_int

_SLACK = 1 + 1e-9  # bounds are compared with a relative slack for rounding


@dataclass
class CycleSearch:
    """What the candidate search reads: the weighted edge graph and the edges' classes.

    Attributes:
        graph: (V, V) symmetric CSR of perturbed edge weights.
        weights: (E,) the perturbed weights.
        e0, e1: (E,) edge endpoints (e0 < e1); edge_keys: (E,) sorted e0 * V + e1.
        ann_words: (W, E) each edge's annotation, one uint64 row per 64 classes.
        cut_edges: (k,) the edges with a non-zero annotation, ascending.
    """

    graph: object
    weights: np.ndarray
    e0: np.ndarray
    e1: np.ndarray
    edge_keys: np.ndarray
    ann_words: np.ndarray
    cut_edges: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.cut_edges = np.flatnonzero(self.ann_words.any(axis=0))

    @property
    def nv(self) -> int:
        return self.graph.shape[0]

    @property
    def words(self) -> int:
        return self.ann_words.shape[0]


@dataclass
class SearchStats:
    """How much of the search ran: roots searched, and roots a neighbour ruled out."""

    roots_searched: int = 0
    roots_skipped: int = 0


def shortest_cycle_per_class(search: CycleSearch, roots: np.ndarray, g: int,
                             *, max_entries: int = 2_000_000, reach: float = 0.05,
                             skip_roots: bool = True,
                             ) -> tuple[dict[bytes, tuple[float, int, int]], SearchStats]:
    """Per H1 class (its annotation bytes): the shortest (length, root, edge) candidate.

    Roots are searched in chunks. The first chunk runs without a radius and gives a
    basis, whose longest element U bounds the rest: later roots search to
    U / 2 * (1 + reach), so each also certifies the length m_r of its shortest
    non-trivial candidate, or that m_r > U * (1 + reach). A non-trivial cycle through
    another root s gives a closed walk through r of length ``|C| + 2 d(r, s)``, whose
    fundamental cycles from r sum to its class, so one is non-trivial and no longer:
    every non-trivial cycle through s is at least m_r - 2 d(r, s) long, and s is
    skipped once that exceeds U.

    Args:
        search: the graph and annotation.
        roots: (r,) candidate roots (a vertex cover of the annotated edges).
        g: b1.
        max_entries: roots per batched Dijkstra are capped so that a chunk holds about
            this many (root, edge) entries (memory ~ 40 bytes each).
        reach: how far past U / 2 a search goes, as a fraction (more reach skips more
            neighbouring roots, at the price of a larger search).
        skip_roots: use that bound (False: search every root, for tests).
    """
    best: dict[bytes, tuple[float, int, int]] = {}
    stats = SearchStats()
    chunk_cap = int(np.clip(max_entries // max(len(search.e0), 1), 1, 64))
    upper = np.inf
    lower = np.zeros(len(roots))  # a lower bound on any non-trivial cycle through each
    pending = np.arange(len(roots))
    size = min(4, chunk_cap)  # a small first chunk finds a basis (and U) early
    while len(pending):
        if np.isfinite(upper):
            keep = lower[pending] <= upper * _SLACK
            stats.roots_skipped += int((~keep).sum())
            pending = pending[keep]
        chunk, pending = pending[:size], pending[size:]
        if not len(chunk):
            break
        size = chunk_cap
        stats.roots_searched += len(chunk)
        horizon = upper * (1 + reach) if np.isfinite(upper) else np.inf
        found, shortest, dist = _chunk_candidates(search, roots[chunk], horizon,
                                                  roots[pending])
        if found is not None:
            _keep_shortest(best, found, roots[chunk], search.words)
        if skip_roots and len(pending):
            bound = (shortest[:, None] - 2 * dist).max(axis=0)
            lower[pending] = np.maximum(lower[pending], bound)
        chosen = greedy_basis(best, search.words)
        if len(chosen) == g:
            upper = min(upper, max(best[key][0] for key in chosen))
    return best, stats


def _keep_shortest(best: dict, found, chunk: np.ndarray, words: int) -> None:
    """Merge a chunk's candidates into ``best``: the shortest per class."""
    rr, ee, lens, cls = found
    order = np.argsort(lens, kind="stable")
    cls_sorted = np.ascontiguousarray(cls[order])
    _, first = np.unique(cls_sorted.view(f"V{8 * words}").reshape(-1), return_index=True)
    for j in first.tolist():
        k = order[j]
        key = cls_sorted[j].tobytes()
        length = float(lens[k])
        prev = best.get(key)
        if prev is None or length < prev[0]:
            best[key] = (length, int(chunk[rr[k]]), int(ee[k]))


def _chunk_candidates(search: CycleSearch, chunk: np.ndarray, horizon: float,
                      others: np.ndarray):
    """The non-trivial (tree path + edge) cycles no longer than ``horizon`` of a chunk
    of roots (Dijkstra to horizon / 2 finds them all).

    Returns:
        (found, shortest, dist): found is (rr, ee, lens, cls) or None, per candidate its
        row in ``chunk``, its closing edge, its length and its class (n, W) as
        annotation words; shortest (c,) each root's shortest non-trivial candidate
        (``horizon`` if none is shorter); dist (c, len(others)) the distances from the
        roots to ``others`` (inf past horizon / 2).
    """
    words = search.words
    e0, e1, ann_words = search.e0, search.e1, search.ann_words
    # The graph is stored symmetric, so the directed search is the undirected one.
    dist, pred = dijkstra(search.graph, directed=True, indices=chunk,
                          limit=horizon * 0.5 * _SLACK, return_predecessors=True)
    path_ann = path_annotations(*_parent_annotations(search, pred))
    del pred
    nontrivial = np.zeros((len(chunk), len(e0)), dtype=bool)
    for w in range(words):
        cw = np.take(path_ann[w], e0, axis=1)
        cw ^= np.take(path_ann[w], e1, axis=1)
        cw ^= ann_words[w]
        nontrivial |= cw != 0
    del cw
    cand_len = np.take(dist, e0, axis=1)
    cand_len += np.take(dist, e1, axis=1)
    cand_len += search.weights
    nontrivial &= cand_len <= horizon * _SLACK
    rr, ee = np.nonzero(nontrivial)
    shortest = np.full(len(chunk), horizon)
    if len(rr) == 0:
        return None, shortest, dist[:, others]
    lens = cand_len[rr, ee]
    np.minimum.at(shortest, rr, lens)
    cls = np.stack([path_ann[w][rr, e0[ee]] ^ path_ann[w][rr, e1[ee]] ^ ann_words[w][ee]
                    for w in range(words)], axis=1)
    return (rr, ee, lens, cls), shortest, dist[:, others]


def _parent_annotations(search: CycleSearch, pred: np.ndarray):
    """(parent (c, V), self at roots; (W, c, V) the annotation of each vertex's edge to
    its parent). The annotation lives on a thin cut, so only pairs of cut vertices
    are looked up."""
    nv = search.nv
    cols = np.broadcast_to(np.arange(nv), pred.shape)
    parent = np.where(pred >= 0, pred, cols)
    pred_ann = np.zeros((search.words,) + pred.shape, dtype=np.uint64)
    cut = search.cut_edges
    if len(cut):
        on_cut = np.zeros(nv, dtype=bool)
        on_cut[search.e0[cut]] = on_cut[search.e1[cut]] = True
        rr, vv = np.nonzero(on_cut[parent] & on_cut[None, :] & (pred >= 0))
        pp = parent[rr, vv]
        keys = search.edge_keys[cut]
        key = np.minimum(pp, vv) * nv + np.maximum(pp, vv)
        at = np.minimum(np.searchsorted(keys, key), len(keys) - 1)
        hit = keys[at] == key
        pred_ann[:, rr[hit], vv[hit]] = search.ann_words[:, cut[at[hit]]]
    return parent, pred_ann


def greedy_basis(best: dict[bytes, tuple[float, int, int]], words: int) -> list[bytes]:
    """Keys of the classes the greedy algorithm picks, shortest first."""
    basis = XorBasis()
    chosen = []
    for key in sorted(best, key=lambda k: best[k][0]):
        v = words_to_int(np.frombuffer(key, dtype=np.uint64, count=words))
        if basis.insert(v):
            chosen.append(key)
    return chosen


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
