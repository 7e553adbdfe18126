"""The "local" scale: each edge cut at its own sampling density (topology.scale)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import torus_points

from drake_holegrasp.grasping.distance import delaunay_surface
from drake_holegrasp.topology import LoopSettings, compute_loops, filtered_delaunay
from drake_holegrasp.topology.complex import delaunay_complex
from drake_holegrasp.topology.loop_set import compute_loop_set
from drake_holegrasp.topology.scale import (
    SPACING_FACTOR,
    local_filtration,
    spacing_max_edge,
)

BIG, SMALL = 0.16, 0.025  # a torus's radii (m): its hole's loop is 2 pi (BIG - SMALL) round
SEEDS = range(5)


def _two_densities(seed: int) -> np.ndarray:
    """Two equal tori 0.6 m apart in one cloud, one sampled four times as densely."""
    dense = torus_points(4000, BIG, SMALL, seed=seed, noise=0.001)
    sparse = torus_points(1000, BIG, SMALL, seed=100 + seed, noise=0.001) + [0.6, 0.0, 0.0]
    return np.vstack([dense, sparse])


def test_the_local_scale_shows_both_tori_of_a_cloud_with_two_densities():
    """One length for the cloud (the "spacing" rule, set by the dense torus) tears the sparse
    one into many classes; cut at each edge's own density, both tori are solid rings with
    one loop each, as long as their holes."""
    hole = 2 * np.pi * (BIG - SMALL)
    for seed in SEEDS:
        pts = _two_densities(seed)
        local = compute_loops(pts, max_edge="local")
        assert local.complex.betti == (2, 2, 0), seed
        lengths = sorted(lp.length for lp in local.loops)
        np.testing.assert_allclose(lengths, [hole, hole], rtol=0.03)
        assert filtered_delaunay(pts, "spacing").betti[1] > 10, seed


def test_at_one_density_the_local_scale_finds_the_spacing_scales_hole():
    """A cloud sampled evenly: the same cut at the median density, and the hole's loop at
    both scales (the sampling's own fluctuations tear a few classes at one length)."""
    hole = 2 * np.pi * (BIG - SMALL)
    for seed in SEEDS:
        pts = torus_points(3000, BIG, SMALL, seed=seed, noise=0.001)
        local, spacing = (compute_loops(pts, max_edge=m) for m in ("local", "spacing"))
        assert local.complex.max_edge == spacing.complex.max_edge == spacing_max_edge(pts)
        assert local.complex.betti[1] <= spacing.complex.betti[1], seed
        for result in (local, spacing):
            longest = max(lp.length for lp in result.loops)
            assert longest == pytest.approx(hole, rel=0.03), seed


def test_an_edge_is_kept_when_no_longer_than_the_factor_times_its_sparser_ends_spacing():
    """Against a brute-force oracle: every pairwise distance sorted, each point's 6th."""
    rng = np.random.default_rng(4)
    pts = np.vstack([torus_points(500, BIG, SMALL, seed=4),
                     rng.uniform(-0.05, 0.05, (60, 3)) + [0.4, 0.0, 0.0]])
    dist = np.linalg.norm(pts[:, None] - pts[None], axis=2)
    sixth = np.sort(dist, axis=1)[:, 6]  # column 0 is the point itself
    cx = filtered_delaunay(pts, "local", fill_voids=False)
    dt = cx.delaunay
    lengths = np.linalg.norm(pts[dt.edges[:, 1]] - pts[dt.edges[:, 0]], axis=1)
    cut = SPACING_FACTOR * np.maximum(sixth[dt.edges[:, 0]], sixth[dt.edges[:, 1]])
    clear = np.abs(lengths - cut) > 1e-9  # ties are rounding's to decide
    kept = {tuple(e) for e in cx.edges.tolist()}
    expected = lengths <= cut
    got = np.array([tuple(e) in kept for e in dt.edges.tolist()])
    np.testing.assert_array_equal(got[clear], expected[clear])
    assert cx.max_edge == pytest.approx(SPACING_FACTOR * np.median(sixth), rel=1e-12)


def test_the_local_filtration_is_scale_free():
    pts = _two_densities(0)
    dt = local_filtration(delaunay_complex(pts), pts)
    big = local_filtration(delaunay_complex(7.0 * pts), 7.0 * pts)
    np.testing.assert_allclose(big.edge_value, 7.0 * dt.edge_value, rtol=1e-9)
    np.testing.assert_allclose(big.tet_value, 7.0 * dt.tet_value, rtol=1e-9)
    a, b = filtered_delaunay(pts, "local"), filtered_delaunay(7.0 * pts, "local")
    assert a.betti == b.betti and a.sizes() == b.sizes()


def test_loops_at_the_local_scale_keep_it_named_so_their_surface_matches():
    """A LoopSet from the local scale says "local" (its complex has no one length) and gives
    its cut at the median density; the surface rebuilt from it is its complex's."""
    pts = _two_densities(1)
    loops = compute_loop_set(pts, LoopSettings(max_edge="local"))
    assert loops.max_edge == "local"
    assert loops.edge_cut == pytest.approx(spacing_max_edge(np.float32(pts).astype(float)))
    cx = filtered_delaunay(np.float32(pts).astype(float), "local")
    vertices, triangles = delaunay_surface(pts, loops.max_edge)
    assert len(triangles) == len(cx.boundary_triangles())
    fixed = compute_loop_set(pts, LoopSettings())
    assert fixed.max_edge == pytest.approx(fixed.edge_cut)  # the spacing rule resolves
