"""Collapses and annotations: homotopy-invariant, and a cocycle basis of H^1."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import complex_from_triangles, grid_torus, torus_points
from oracle import gudhi_betti, gudhi_betti_of

from drake_holegrasp.objects import make_object, sample_surface
from drake_holegrasp.topology import filtered_delaunay
from drake_holegrasp.topology.annotation import (
    collapsed_annotations,
    edge_graph,
    rebase,
    reference_annotations,
    spanning_forest,
)
from drake_holegrasp.topology.collapse import edge_collapse, tetrahedron_collapse
from drake_holegrasp.topology.gf2 import rank_gf2


def _complexes():
    yield "solid torus", filtered_delaunay(torus_points(900, 0.06, 0.015, seed=4), 0.03)
    yield "double torus", filtered_delaunay(
        sample_surface(make_object("double_torus"), 2500, 0.002, seed=2), 0.04)
    yield "hollow torus", filtered_delaunay(torus_points(1200, 0.08, 0.03, seed=2), 0.03,
                                            fill_voids=False)
    yield "grid torus", grid_torus(9, 6, 0.08, 0.03, jitter=0.002, seed=0)


CASES = list(_complexes())


@pytest.mark.parametrize("name,cx", CASES, ids=[c[0] for c in CASES])
def test_tetrahedron_collapse_keeps_the_homology(name, cx):
    removed = tetrahedron_collapse(len(cx.points), cx.triangles, cx.tetrahedra)
    assert removed.sum() == len(cx.tetrahedra)  # one triangle with each tetrahedron
    no_tets = np.zeros((0, 4), dtype=np.int64)
    assert gudhi_betti_of(len(cx.points), cx.edges, cx.triangles[~removed],
                          no_tets) == gudhi_betti(cx)


def test_edge_collapse_takes_a_disk_to_a_tree_and_leaves_a_closed_surface():
    # A triangulated square: every triangle goes, and the edges left form a tree.
    n = 6
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                           np.stack([a, c, d], -1).reshape(-1, 3)])
    grid = np.stack(np.meshgrid(np.arange(n), np.arange(n), indexing="ij"), -1)
    pts = np.column_stack([grid.reshape(-1, 2) * 0.01, np.zeros(n * n)])
    disk = complex_from_triangles(pts, tris)
    out = edge_collapse(len(disk.edges), disk.triangle_edges)
    assert not out.core_triangles.any()
    assert out.collapsed.sum() == len(disk.triangles)
    assert len(disk.edges) - out.collapsed.sum() == n * n - 1  # a spanning tree
    torus = grid_torus(8, 5, 0.08, 0.03)
    closed = edge_collapse(len(torus.edges), torus.triangle_edges)
    assert closed.core_triangles.all() and not closed.collapsed.any()


def _annotation_matrix(ann: np.ndarray, g: int) -> np.ndarray:
    """(E, g) 0/1 matrix of an (E, W) uint64 annotation."""
    bits = np.unpackbits(ann.view(np.uint8), axis=1, bitorder="little")
    return bits[:, :g]


@pytest.mark.parametrize("name,cx", CASES, ids=[c[0] for c in CASES])
def test_annotations_are_a_cocycle_basis(name, cx):
    nv = len(cx.points)
    graph = edge_graph(nv, cx.edges, cx.edge_lengths)
    pred, dist = spanning_forest(graph, cx.points)
    collapsed, g = collapsed_annotations(nv, cx.edges, cx.triangles, cx.triangle_edges,
                                         tetrahedra=cx.tetrahedra)
    reference, g_ref = reference_annotations(cx.edges, cx.triangle_edges, pred, dist)
    assert g == g_ref == cx.betti[1] == gudhi_betti(cx)[1]
    rebased = rebase(collapsed, cx.edges, pred)
    child = np.flatnonzero(pred >= 0)
    keys = cx.edges[:, 0] * nv + cx.edges[:, 1]
    tree = np.searchsorted(keys, np.minimum(child, pred[child]) * nv
                           + np.maximum(child, pred[child]))
    assert not rebased[tree].any() and not reference[tree].any()  # 0 on the tree
    nontree = np.setdiff1d(np.arange(len(cx.edges)), tree)
    for ann in (collapsed, reference, rebased):
        m = _annotation_matrix(ann, g)
        # A cocycle: every triangle's boundary annotates to 0.
        assert not (m[cx.triangle_edges].sum(axis=1) % 2).any()
    # Zero on the tree, the values off it are the fundamental cycles' classes, and
    # those span H1: the g functionals are a basis.
    for ann in (reference, rebased):
        assert rank_gf2(_annotation_matrix(ann[nontree], g).T) == g
    # Rebasing adds a coboundary: fundamental cycles keep their classes.
    sample = np.random.default_rng(0).choice(nontree, min(300, len(nontree)), replace=False)
    np.testing.assert_array_equal(_cycle_classes(collapsed, cx.edges, pred, sample),
                                  rebased[sample])


def _cycle_classes(ann, edges, pred, nontree):
    """Class of each non-tree edge's fundamental cycle, by walking the tree."""
    nv = len(pred)
    keys = edges[:, 0] * nv + edges[:, 1]

    def path(v):
        acc = np.zeros(ann.shape[1], dtype=np.uint64)
        while pred[v] >= 0:
            p = pred[v]
            acc ^= ann[np.searchsorted(keys, min(p, v) * nv + max(p, v))]
            v = p
        return acc

    return np.array([path(a) ^ path(b) ^ ann[e] for e, (a, b) in
                     zip(nontree.tolist(), edges[nontree].tolist())])
