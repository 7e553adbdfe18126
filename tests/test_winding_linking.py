"""Winding numbers and Gauss linking: analytic cases, quadrature, gradients."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial.legendre import leggauss

from drake_holegrasp.topology import (
    gauss_linking,
    winding_number,
    winding_number_gradient,
)

SQUARE = np.array([[1, -1], [1, 1], [-1, 1], [-1, -1]], dtype=float)


def test_closed_square_winds_once():
    assert winding_number(SQUARE, closed=True) == pytest.approx(1.0, abs=1e-12)
    assert winding_number(SQUARE[::-1], closed=True) == pytest.approx(-1.0, abs=1e-12)
    assert winding_number(SQUARE, center=(3, 0), closed=True) == pytest.approx(0.0, abs=1e-12)


def test_open_half_square_is_one_half():
    assert winding_number(SQUARE[:3]) == pytest.approx(0.5, abs=1e-12)


def test_wide_segments_use_atan2():
    # Three segments each sweeping 120 degrees: atan(cross/dot) would be wrong.
    t = 2 * np.pi * np.arange(4) / 3
    tri = np.c_[np.cos(t), np.sin(t)]
    assert winding_number(tri) == pytest.approx(1.0, abs=1e-12)
    assert winding_number(np.vstack([tri, tri[1:]])) == pytest.approx(2.0, abs=1e-12)


def test_winding_gradient_matches_finite_differences():
    rng = np.random.default_rng(0)
    for _ in range(5):
        pts = rng.normal(size=(7, 2)) + [2.5, 0]
        centre = rng.normal(size=2) * 0.3
        w, gp, gc = winding_number_gradient(pts, centre)
        h = 1e-6
        num = np.zeros_like(pts)
        for i in range(len(pts)):
            for j in range(2):
                d = np.zeros_like(pts)
                d[i, j] = h
                diff = winding_number(pts + d, centre) - winding_number(pts - d, centre)
                num[i, j] = diff / (2 * h)
        np.testing.assert_allclose(gp, num, atol=1e-8)
        numc = np.array([(winding_number(pts, centre + h * e) - winding_number(pts, centre - h * e))
                         / (2 * h) for e in np.eye(2)])
        np.testing.assert_allclose(gc, numc, atol=1e-8)
        assert np.allclose(gp[1:-1], 0.0)


def test_closed_winding_gradient_is_zero():
    _, gp, gc = winding_number_gradient(SQUARE, closed=True)
    assert np.all(gp == 0) and np.all(gc == 0)


def _circle(n, radius=1.0, centre=(0, 0, 0), plane="xy"):
    t = 2 * np.pi * np.arange(n) / n
    c, s = radius * np.cos(t), radius * np.sin(t)
    z = np.zeros(n)
    pts = {"xy": np.c_[c, s, z], "xz": np.c_[c, z, s], "yz": np.c_[z, c, s]}[plane]
    return pts + np.asarray(centre)


def test_hopf_link_is_plus_minus_one():
    a = _circle(64)
    b = _circle(64, centre=(1, 0, 0), plane="xz")
    lk = gauss_linking(a, b, True, True)
    assert abs(lk) == pytest.approx(1.0, abs=1e-9)
    assert gauss_linking(a[::-1], b, True, True) == pytest.approx(-lk, abs=1e-9)
    assert gauss_linking(b, a, True, True) == pytest.approx(lk, abs=1e-9)


@pytest.mark.parametrize("q", [1, 2, 3, 5])
def test_torus_link_is_q(q):
    big, small = 1.0, 0.3
    core = _circle(200, big)
    t = 2 * np.pi * np.arange(400) / 400
    knot = np.c_[(big + small * np.cos(q * t)) * np.cos(t),
                 (big + small * np.cos(q * t)) * np.sin(t), small * np.sin(q * t)]
    assert abs(gauss_linking(core, knot, True, True)) == pytest.approx(q, abs=1e-8)


def test_unlinked_is_zero():
    assert gauss_linking(_circle(50), _circle(50, centre=(3, 0, 0), plane="xz"), True, True) == \
        pytest.approx(0.0, abs=1e-10)


def test_open_arc_fraction_of_a_turn():
    line = np.array([[0, 0, -1e4], [0, 0, 1e4]])
    for f in (0.25, 0.5, 0.8):
        t = 2 * np.pi * f * np.linspace(0, 1, 200)
        arc = np.c_[np.cos(t), np.sin(t), 0 * t]
        assert abs(gauss_linking(arc, line)) == pytest.approx(f, abs=1e-3)


def _quadrature_linking(a, b, nodes=40):
    x, w = leggauss(nodes)
    s = (x + 1) / 2
    total = 0.0
    for p0, p1 in zip(a[:-1], a[1:]):
        for q0, q1 in zip(b[:-1], b[1:]):
            ps = p0 + s[:, None] * (p1 - p0)
            qs = q0 + s[:, None] * (q1 - q0)
            r = ps[:, None, :] - qs[None, :, :]
            integrand = np.einsum("ijk,k->ij", r, np.cross(p1 - p0, q1 - q0)) / \
                np.linalg.norm(r, axis=-1) ** 3
            total += (w[:, None] * w[None, :] * integrand).sum() / 4
    return total / (4 * np.pi)


def test_agrees_with_quadrature_on_random_open_curves():
    rng = np.random.default_rng(3)
    for _ in range(4):
        a = np.cumsum(rng.normal(0, 0.3, (6, 3)), axis=0)
        b = np.cumsum(rng.normal(0, 0.3, (5, 3)), axis=0) + [0, 0, 2.0]
        assert gauss_linking(a, b) == pytest.approx(_quadrature_linking(a, b), abs=1e-8)


def test_no_nan_at_or_near_crossings():
    a = np.array([[-1, 0, 0], [1, 0, 0]], dtype=float)
    for eps in (0.0, 1e-15, 1e-9, -1e-9):
        b = np.array([[0, -1, eps], [0, 1, eps]], dtype=float)
        assert np.isfinite(gauss_linking(a, b))
    # Shared vertex.
    assert np.isfinite(gauss_linking(a, np.array([[1, 0, 0], [1, 1, 0]])))


def test_bad_curve_shapes_raise():
    with pytest.raises(ValueError):
        gauss_linking(np.zeros((1, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError):
        winding_number(np.zeros((3, 3)))


def test_curves_linking_is_each_curves_own_linking_and_the_hopf_value():
    from drake_holegrasp.topology.linking import curves_linking

    rng = np.random.default_rng(5)
    for n in (2, 8):
        curves = np.cumsum(rng.normal(0, 0.3, (3, n, 3)), axis=1)
        loop = np.cumsum(rng.normal(0, 0.3, (9, 3)), axis=0)
        expected = [gauss_linking(c, loop, False, True) for c in curves]
        np.testing.assert_allclose(curves_linking(curves, loop), expected, atol=1e-12)
    # a closed circle threaded by a long straight open curve: linking +-1 (Hopf-like)
    s = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    circle = np.c_[np.cos(s), np.sin(s), np.zeros_like(s)]
    axis = np.c_[np.zeros(2), np.zeros(2), [-1e4, 1e4]][None]
    assert abs(curves_linking(axis, circle)[0]) == pytest.approx(1.0, abs=1e-3)
    with pytest.raises(ValueError):
        curves_linking(np.zeros((2, 1, 3)), circle)
