"""The shortest homology basis is exact: checked against a brute-force oracle."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import grid_torus, ring, torus_points
from oracle import brute_force_shortest_basis

from drake_holegrasp.topology import (
    compute_loops,
    filtered_delaunay,
    resample_loop,
    shortest_homology_basis,
)
from drake_holegrasp.topology.gf2 import rank_gf2


def _small_cases():
    rng = np.random.default_rng(11)
    yield "three rings", np.vstack([
        ring(12, 0.04, (0, 0, 0), 2, 0.002, rng),
        ring(10, 0.035, (0.12, 0, 0), 1, 0.002, rng),
        ring(13, 0.045, (0.0, 0.14, 0.02), 0, 0.002, rng),
    ]), 0.03
    yield "linked rings", np.vstack([
        ring(14, 0.05, (0, 0, 0), 2, 0.001, rng),
        ring(14, 0.05, (0.05, 0, 0), 1, 0.001, rng),
    ]), 0.03
    yield "solid torus", torus_points(70, 0.05, 0.008, seed=3), 0.03
    for k in range(3):
        yield f"random {k}", rng.uniform(0, 0.12, (45, 3)), 0.036 + 0.002 * k


SMALL = list(_small_cases())


@pytest.mark.parametrize("name,points,max_edge", SMALL, ids=[c[0] for c in SMALL])
def test_matches_brute_force_oracle(name, points, max_edge):
    _check_against_oracle(filtered_delaunay(points, max_edge))


def test_filled_complexes_with_several_voids_match_the_oracle():
    # Small hollow rings of spheres: each sphere shell a void, filled; the basis of
    # the filled complex is still exactly the shortest.
    import trimesh

    rng = np.random.default_rng(5)
    ball = trimesh.creation.icosphere(subdivisions=0, radius=0.02).vertices  # 2.1 cm edges
    shells = [ball + [x, 0, 0] + rng.normal(0, 3e-4, ball.shape) for x in (0.0, 0.07)]
    pts = np.vstack(shells + [ring(16, 0.045, (0.035, 0.0, 0.0), 0, 0.0005, rng)])
    raw = filtered_delaunay(pts, 0.025, fill_voids=False)
    cx = filtered_delaunay(pts, 0.025)
    assert raw.betti[1:] == (1, 2) and cx.voids_filled == 2 and cx.betti[1:] == (1, 0)
    _check_against_oracle(cx)


@pytest.mark.parametrize("nu,nv,seed", [(9, 6, 0), (8, 5, 1), (12, 4, 2)])
def test_grid_torus_matches_oracle(nu, nv, seed):
    # A hollow torus surface triangulated directly: meridian and longitude.
    cx = grid_torus(nu, nv, 0.08, 0.03, jitter=0.002, seed=seed)
    assert cx.betti == (1, 2, 1)
    _check_against_oracle(cx)


def _check_against_oracle(cx):
    basis = shortest_homology_basis(cx)
    oracle_total, oracle_count = brute_force_shortest_basis(cx)
    assert len(basis.loops) == cx.betti[1] == oracle_count
    assert cx.betti[1] >= 1, "test case should have at least one loop"
    total = sum(lp.length for lp in basis.loops)
    assert total == pytest.approx(oracle_total, rel=1e-9)
    _check_loops_form_a_basis(cx, basis.loops)


def _check_loops_form_a_basis(cx, loops):
    """Loops are simple cycles of complex edges, independent modulo boundaries."""
    keys = {tuple(e): i for i, e in enumerate(cx.edges.tolist())}
    vecs = []
    for lp in loops:
        v = lp.vertices
        assert len(set(v.tolist())) == len(v) >= 3, "loop must be a simple cycle"
        vec = np.zeros(len(cx.edges), dtype=np.uint8)
        for a, b in zip(v, np.roll(v, -1)):
            vec[keys[(min(a, b), max(a, b))]] = 1
        vecs.append(vec)
        np.testing.assert_allclose(lp.points, cx.points[v])
        seg = np.linalg.norm(np.roll(lp.points, -1, 0) - lp.points, axis=1)
        assert lp.length == pytest.approx(seg.sum(), rel=1e-12)
    boundary = np.zeros((len(cx.triangles), len(cx.edges)), dtype=np.uint8)
    for i, te in enumerate(cx.triangle_edges):
        boundary[i, te] = 1
    r0 = rank_gf2(boundary) if len(boundary) else 0
    full = np.vstack([boundary, np.array(vecs)]) if len(boundary) else np.array(vecs)
    assert rank_gf2(full) == r0 + len(loops)


def test_torus_loop_length_close_to_analytic():
    # A thin solid torus: the loop runs around the tube's inner side, so it is
    # a bit shorter than the centre circle 2 pi R and no shorter than the
    # inner equator 2 pi (R - r) shortcut by chords.
    big, small = 0.10, 0.01
    pts = torus_points(1500, big, small, seed=8)
    result = compute_loops(pts, max_edge=0.03)
    assert result.complex.betti == (1, 1, 0)
    (lp,) = result.loops
    assert 2 * np.pi * (big - small) * 0.97 < lp.length < 2 * np.pi * big


def test_hollow_torus_has_meridian_and_longitude():
    # The raw complex is the shell: both classes. Filled, only the longitude is left.
    big, small = 0.08, 0.03
    pts = torus_points(1500, big, small, seed=2)
    result = compute_loops(pts, max_edge=0.03, fill_voids=False)
    assert result.complex.betti == (1, 2, 1)
    meridian, longitude = result.loops
    assert meridian.length == pytest.approx(2 * np.pi * small, rel=0.08)
    assert longitude.length == pytest.approx(2 * np.pi * (big - small), rel=0.08)
    (solid,) = compute_loops(pts, max_edge=0.03).loops
    assert solid.length == pytest.approx(longitude.length, rel=1e-9)


def test_no_loop_is_empty_not_error():
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 0.1, (300, 3))
    result = compute_loops(pts, max_edge=0.04)
    assert result.complex.betti[1] == 0
    assert result.loops == []
    assert "no loop" in result.message


def test_persistence_birth_and_death():
    # A ring of points: the loop is born at its longest edge and dies when the
    # disk fills in, at about sqrt(3) * radius (inscribed equilateral triangle).
    radius = 0.05
    pts = np.vstack([ring(24, radius), [[0, 0, 0.001]]])
    pts = pts + np.random.default_rng(1).normal(0, 1e-4, pts.shape)
    # (The point at the centre stands inside the hole: the empty-disc test would call the
    # ring a tear, so the raw classes are asked for.)
    result = compute_loops(pts, max_edge=0.02, holes="all")
    (lp,) = result.loops
    birth, death = lp.persistence
    assert birth == pytest.approx(2 * radius * np.sin(np.pi / 24), rel=0.05)
    assert result.complex.max_edge < death
    assert death <= np.sqrt(3) * radius * 1.05


def test_loops_are_deterministic():
    pts = torus_points(800, 0.08, 0.012, seed=10)
    a = compute_loops(pts).loops
    b = compute_loops(pts).loops
    assert [x.vertices.tolist() for x in a] == [x.vertices.tolist() for x in b]


def test_resample_loop_keeps_vertices_and_bounds_segments():
    pts = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.05, 0]], dtype=float)
    out = resample_loop(pts, 0.02)
    seg = np.linalg.norm(np.roll(out, -1, 0) - out, axis=1)
    assert seg.max() <= 0.02 + 1e-12
    for p in pts:
        assert np.min(np.linalg.norm(out - p, axis=1)) < 1e-12
    assert seg.sum() == pytest.approx(np.linalg.norm(np.roll(pts, -1, 0) - pts, axis=1).sum())
    with pytest.raises(ValueError):
        resample_loop(pts, 0.0)


def test_json_shape():
    doc = compute_loops(torus_points(600, 0.08, 0.012, seed=1), max_edge=0.03).to_json()
    assert set(doc) >= {"num_points", "max_edge", "complex", "betti", "loops", "timings"}
    assert set(doc["complex"]) == {"vertices", "edges", "triangles", "tetrahedra"}
    (lp,) = doc["loops"]
    assert set(lp) >= {"vertices", "points", "length", "persistence"}
    assert len(lp["points"]) == len(lp["vertices"])
    assert lp["vertices"][0] != lp["vertices"][-1]


def test_fast_path_gives_the_reference_basis_at_6000_points():
    """The collapses and the skipped roots (issue: loops at sensor scale) are exact: at
    6000 points the same loop lengths as reducing every triangle and searching every
    root of the cover, on three objects."""
    from drake_holegrasp.objects import make_object, sample_surface
    from drake_holegrasp.topology.collapse import tetrahedron_collapse

    skipped = 0
    for name in ("double_torus", "chair", "torus"):
        pts = sample_surface(make_object(name), 6000, 0.002, seed=1)
        cx = filtered_delaunay(pts, 0.04)
        assert tetrahedron_collapse(len(pts), cx.triangles, cx.tetrahedra).sum() == len(
            cx.tetrahedra)  # one triangle per tetrahedron goes
        fast = shortest_homology_basis(cx, compute_persistence=False)
        slow = shortest_homology_basis(cx, compute_persistence=False, collapse=False,
                                       skip_roots=False)
        assert fast.betti1 == slow.betti1 == cx.betti[1] >= 1
        assert slow.roots_skipped == 0
        skipped += fast.roots_skipped
        np.testing.assert_allclose([lp.length for lp in fast.loops],
                                   [lp.length for lp in slow.loops], rtol=1e-12)
    assert skipped > 0  # how many depends on the cloud: the exactness does not
