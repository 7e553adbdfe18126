"""Filtered Delaunay complexes: Betti numbers against gudhi, and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ring, torus_points
from oracle import gudhi_betti

from drake_holegrasp.topology import (
    ComplexParameterError,
    PointCloudError,
    filtered_delaunay,
)
from drake_holegrasp.topology.complex import DELAUNAY_OPTIONS


def _cases():
    rng = np.random.default_rng(7)
    yield "solid torus", torus_points(600, 0.08, 0.012, seed=1), 0.03
    yield "hollow torus", torus_points(1500, 0.08, 0.03, seed=2), 0.03
    yield "two rings", np.vstack([ring(14, 0.05, jitter=0.002, rng=rng),
                                  ring(14, 0.05, (0.2, 0, 0), 1, 0.002, rng)]), 0.03
    yield "random cube", rng.uniform(0, 0.2, (150, 3)), 0.045
    yield "sphere shell", _sphere(500, 0.1, rng), 0.04


def _sphere(n, r, rng):
    v = rng.normal(size=(n, 3))
    return r * v / np.linalg.norm(v, axis=1, keepdims=True)


@pytest.mark.parametrize("name,points,max_edge", list(_cases()), ids=lambda x: x if
                         isinstance(x, str) else "")
@pytest.mark.parametrize("fill_voids", [False, True], ids=["raw", "filled"])
def test_betti_numbers_match_gudhi(name, points, max_edge, fill_voids):
    cx = filtered_delaunay(points, max_edge, fill_voids=fill_voids)
    assert list(cx.betti) == gudhi_betti(cx)
    assert list(cx.betti_unfilled) == gudhi_betti(filtered_delaunay(points, max_edge, False))


def test_known_betti_numbers():
    raw = dict(fill_voids=False)
    assert filtered_delaunay(torus_points(600, 0.08, 0.012, seed=1), 0.03).betti == (1, 1, 0)
    # A thick torus sampled on its surface is a hollow shell at 3 cm: the meridian of
    # its tube is a class of the shell, not of the solid; filling the void kills it.
    thick = torus_points(1500, 0.08, 0.03, seed=2)
    assert filtered_delaunay(thick, 0.03, **raw).betti == (1, 2, 1)
    cx = filtered_delaunay(thick, 0.03)
    assert cx.betti == (1, 1, 0) and cx.voids_filled == 1 and cx.betti_unfilled == (1, 2, 1)
    rng = np.random.default_rng(3)
    sphere = _sphere(1500, 0.1, rng)
    assert filtered_delaunay(sphere, 0.04, **raw).betti == (1, 0, 1)
    assert filtered_delaunay(sphere, 0.04).betti == (1, 0, 0)


def test_voids_are_filled_with_their_faces_and_only_enclosed_ones():
    # Two hollow spheres side by side: two voids. The outside is not a void. (A sensor's
    # 1 mm of noise: points exactly on one sphere are cospherical, the tetrahedralisation's
    # degenerate case, whose slivers may seal a pocket of their own.)
    rng = np.random.default_rng(8)
    shells = [_sphere(900, 0.06, rng) for _ in range(2)]
    pts = np.vstack([shells[0], shells[1] + [0.2, 0, 0]]) + rng.normal(0, 0.001, (1800, 3))
    cx = filtered_delaunay(pts, 0.03)
    assert cx.voids_filled == 2 and cx.betti_unfilled == (2, 0, 2) and cx.betti == (2, 0, 0)
    # Filled means solid: the sphere centres are inside kept tetrahedra.
    from scipy.spatial import Delaunay

    inside = Delaunay(pts).find_simplex([[0, 0, 0], [0.2, 0, 0]])
    kept = {tuple(t) for t in cx.tetrahedra.tolist()}
    tets = np.sort(Delaunay(pts, qhull_options=DELAUNAY_OPTIONS).simplices, axis=1)
    assert all(tuple(tets[i]) in kept for i in inside)
    # Every face of a kept tetrahedron is in the complex (it is a simplicial complex).
    tris = {tuple(t) for t in cx.triangles.tolist()}
    for t in cx.tetrahedra[:500]:
        for face in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
            assert tuple(t[list(face)]) in tris


def test_faces_respect_max_edge():
    pts = torus_points(500, 0.08, 0.02, seed=4)
    cx = filtered_delaunay(pts, 0.03)
    assert cx.edge_lengths.max() <= 0.03
    # Every triangle's edges are edges of the complex, and match its vertices.
    for tri, te in zip(cx.triangles[:200], cx.triangle_edges[:200]):
        verts = set(cx.edges[te].reshape(-1).tolist())
        assert verts == set(tri.tolist())
    assert cx.euler_characteristic == cx.betti[0] - cx.betti[1] + cx.betti[2]


def test_default_max_edge_is_two_and_a_half_sixth_neighbour_distances_and_scale_free():
    """The default scale: 2.5 x the median distance to the 6th nearest neighbour, so a cloud
    scaled by k gets k x the edge and the same complex; a length is used as given."""
    from scipy.spatial import cKDTree

    for n in (300, 3000, 20000):
        pts = torus_points(n, 0.08, 0.015, seed=5)
        sixth = np.median(cKDTree(pts).query(pts, k=7)[0][:, 6])
        cx = filtered_delaunay(pts)
        assert cx.max_edge == pytest.approx(2.5 * sixth, rel=1e-12)
        assert filtered_delaunay(pts, 0.04).max_edge == 0.04
        big = filtered_delaunay(pts * 7.0)
        assert big.max_edge == pytest.approx(7.0 * cx.max_edge, rel=1e-9)
        assert big.betti == cx.betti and big.sizes() == cx.sizes()


@pytest.mark.parametrize("value", ["fine", "-1", -0.01, float("nan"), None])
def test_max_edge_that_is_neither_a_length_nor_a_scale_is_refused(value):
    with pytest.raises(ComplexParameterError, match="max_edge"):
        filtered_delaunay(torus_points(300, 0.08, 0.015, seed=5), value)


@pytest.mark.parametrize(
    "points,match",
    [
        (np.zeros((0, 3)), "empty"),
        (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [np.nan, 0, 1]]), "NaN"),
        (np.array([[0, 0, 0], [1, 0, 0], [0, np.inf, 0], [0, 0, 1]]), "NaN or infinite"),
        (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), "at least 4"),
        (np.c_[np.random.default_rng(0).uniform(size=(50, 2)), np.zeros(50)], "coplanar"),
        (np.vstack([np.eye(3), np.zeros((1, 3)), np.eye(3)[:1]]), "duplicates"),
        (np.zeros((10, 2)), "N x 3"),
        ([["a", "b", "c"]] * 4, "numbers"),
    ],
)
def test_bad_point_clouds_raise_clear_errors(points, match):
    with pytest.raises(PointCloudError, match=match):
        filtered_delaunay(points)


@pytest.mark.parametrize("max_edge", [0.0, -0.01, float("nan"), float("inf"), "abc"])
def test_bad_max_edge(max_edge):
    with pytest.raises(ComplexParameterError, match="max_edge"):
        filtered_delaunay(torus_points(100, 0.08, 0.015), max_edge)
