"""The Gauss linking integral of two polylines, exact per segment pair.

For segments p(s) of curve A and q(t) of curve B, the Gauss integrand over the
pair integrates to minus the signed solid angle, seen from the origin, of the
parallelogram of differences p(s) - q(t). That parallelogram is split into two
triangles whose solid angles come from Van Oosterom and Strackee's atan2
formula, which is finite everywhere (no NaN near crossings, unlike the arcsin
form of Klenin and Langowski).
"""

from __future__ import annotations

import numpy as np

#: A grasp is linked when its max abs GLI reaches this (the paper's Table 1 threshold).
LINKED_GLI = 0.75


def _segments(curve, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(curve, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
        raise ValueError(f"a curve must be an (n >= 2, 3) array, got shape {pts.shape}")
    if closed:
        return pts, np.roll(pts, -1, axis=0)
    return pts[:-1], pts[1:]


def _triangle_solid_angle(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Signed solid angle of triangles (a, b, c) seen from the origin; (..., 3) inputs."""
    la = np.linalg.norm(a, axis=-1)
    lb = np.linalg.norm(b, axis=-1)
    lc = np.linalg.norm(c, axis=-1)
    num = np.einsum("...i,...i->...", a, np.cross(b, c))
    den = (
        la * lb * lc
        + np.einsum("...i,...i->...", a, b) * lc
        + np.einsum("...i,...i->...", a, c) * lb
        + np.einsum("...i,...i->...", b, c) * la
    )
    return 2.0 * np.arctan2(num, den)


def gauss_linking_matrix(curve_a, curve_b, closed_a: bool = False, closed_b: bool = False):
    """(n_a, n_b) contributions of every segment pair to the Gauss linking integral."""
    a0, a1 = _segments(curve_a, closed_a)
    b0, b1 = _segments(curve_b, closed_b)
    r00 = a0[:, None, :] - b0[None, :, :]
    r10 = a1[:, None, :] - b0[None, :, :]
    r11 = a1[:, None, :] - b1[None, :, :]
    r01 = a0[:, None, :] - b1[None, :, :]
    omega = _triangle_solid_angle(r00, r10, r11) + _triangle_solid_angle(r00, r11, r01)
    return -omega / (4.0 * np.pi)


def gauss_linking(curve_a, curve_b, closed_a: bool = False, closed_b: bool = False) -> float:
    """Gauss linking integral of two polylines (open or closed).

    Args:
        curve_a: (n, 3) vertices of the first polyline.
        curve_b: (m, 3) vertices of the second.
        closed_a, closed_b: whether each curve closes back to its first vertex.

    Returns:
        The linking integral: the integer linking number for two closed,
        disjoint curves; a real measure of how much they wind otherwise.

    Example:
        Two unit circles linked once (a Hopf link):

        >>> import numpy as np
        >>> s = np.linspace(0, 2 * np.pi, 100, endpoint=False)
        >>> a = np.c_[np.cos(s), np.sin(s), 0 * s]
        >>> b = np.c_[1 + np.cos(s), 0 * s, np.sin(s)]
        >>> round(abs(gauss_linking(a, b, True, True)), 6)
        1.0
    """
    return float(gauss_linking_matrix(curve_a, curve_b, closed_a, closed_b).sum())


def curves_linking(curves, loop, closed_loop: bool = True) -> np.ndarray:
    """The Gauss linking integral of each of several open polylines with one loop, in one
    vectorised pass (the hand's control curves against a grasped loop).

    Args:
        curves: (c, n, 3) c open polylines of n >= 2 vertices each.
        loop: (m, 3) the loop's vertices.
        closed_loop: whether the loop closes back to its first vertex.

    Returns:
        (c,) ``gauss_linking(curves[i], loop, False, closed_loop)`` for each i.
    """
    curves = np.asarray(curves, dtype=float)
    if curves.ndim != 3 or curves.shape[2] != 3 or curves.shape[1] < 2:
        raise ValueError(f"curves must be a (c, n >= 2, 3) array, got shape {curves.shape}")
    c, n = curves.shape[:2]
    # every curve's segments in one open polyline's worth of pairs; the joins between
    # consecutive curves are dropped before summing
    matrix = gauss_linking_matrix(curves.reshape(c * n, 3), loop, False, closed_loop)
    keep = np.ones(c * n - 1, bool)
    keep[n - 1::n] = False
    return matrix[keep].reshape(c, n - 1, -1).sum(axis=(1, 2))
