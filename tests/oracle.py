"""Independent oracles for the tests: gudhi Betti numbers (simplicial and cubical) and a
brute-force shortest homology basis (networkx minimum cycle basis + H1 greedy)."""

from __future__ import annotations

import gudhi
import networkx as nx
import numpy as np

from drake_holegrasp.topology.gf2 import rank_gf2


def gudhi_betti(cx) -> list[int]:
    """Betti numbers (b0, b1, b2) of a complex computed by gudhi."""
    return gudhi_betti_of(len(cx.points), cx.edges, cx.triangles, cx.tetrahedra)


def gudhi_betti_of(num_vertices, edges, triangles, tetrahedra) -> list[int]:
    st = gudhi.SimplexTree()
    for v in range(num_vertices):
        st.insert([v])
    for simplices in (edges, triangles, tetrahedra):
        for s in simplices.tolist():
            st.insert(s)
    st.compute_persistence(persistence_dim_max=True)
    b = st.betti_numbers()
    return [int(x) for x in (b + [0, 0, 0])[:3]]


def gudhi_cubical_betti(solid: np.ndarray) -> tuple[int, int, int]:
    """Betti numbers (b0, b1, b2) of a voxel solid's closed voxels by gudhi's cubical homology."""
    cx = gudhi.CubicalComplex(top_dimensional_cells=1.0 - np.pad(solid, 1).astype(float))
    pairs = cx.persistence()
    return tuple(sum(1 for d, (b, e) in pairs if d == k and b <= 0.0 < e) for k in range(3))


def brute_force_shortest_basis(cx) -> tuple[float, int]:
    """(total length, count) of a shortest basis of H1(K; Z2).

    Takes networkx's minimum cycle basis of the 1-skeleton, sorted by length,
    and keeps every cycle whose class is independent of the kept ones modulo
    triangle boundaries (dense GF(2) rank).
    """
    edges = [tuple(e) for e in cx.edges.tolist()]
    index = {e: i for i, e in enumerate(edges)}
    lengths = cx.edge_lengths
    g = nx.Graph()
    for (a, b), w in zip(edges, lengths):
        g.add_edge(a, b, weight=float(w))
    cycles = nx.minimum_cycle_basis(g, weight="weight")
    vecs = []
    for cyc in cycles:
        # networkx lists each cycle's nodes along the cycle (checked here: every
        # consecutive pair must be an edge); XOR keeps this right for closed walks.
        vec = np.zeros(len(edges), dtype=np.uint8)
        for a, b in zip(cyc, cyc[1:] + cyc[:1]):
            key = (min(a, b), max(a, b))
            assert key in index, "networkx returned a cycle whose nodes are out of order"
            vec[index[key]] ^= 1
        vecs.append((float(lengths[vec.astype(bool)].sum()), vec))
    vecs.sort(key=lambda x: x[0])
    boundary = np.zeros((len(cx.triangles), len(edges)), dtype=np.uint8)
    for i, te in enumerate(cx.triangle_edges):
        boundary[i, te] = 1
    rows = boundary
    base_rank = rank_gf2(rows) if len(rows) else 0
    total, count = 0.0, 0
    for w, vec in vecs:
        trial = np.vstack([rows, vec[None]]) if len(rows) else vec[None]
        r = rank_gf2(trial)
        if r > base_rank:
            rows, base_rank = trial, r
            total += w
            count += 1
    return total, count
