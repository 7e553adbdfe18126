"""Winding numbers of planar polylines about a point, with analytic gradients.

For a polyline X_0..X_n and centre c, with a_i = X_i - c, the winding number is
(1 / 2 pi) * sum_i atan2(a_i x a_{i+1}, a_i . a_{i+1}): the signed angle swept
by each segment. atan2 (not atan(cross / dot), as in the paper's Eq. 2) stays
right past 90 degrees. Closed curves give integers, open ones reals.
"""

from __future__ import annotations

import numpy as np


def _as_polyline(points_2d, center) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(points_2d, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points_2d must be an (n, 2) array, got shape {pts.shape}")
    if len(pts) < 2:
        raise ValueError("a polyline needs at least 2 points")
    c = np.asarray(center, dtype=float).reshape(2)
    return pts, c


def winding_number(points_2d, center=(0.0, 0.0), closed: bool = False) -> float:
    """Winding number of a planar polyline about ``center``.

    Args:
        points_2d: (n, 2) polyline vertices.
        center: (2,) reference point (must not lie on the curve).
        closed: if True, the segment X_{n-1} -> X_0 is added.

    Returns:
        The (real-valued, for open curves) number of turns, counter-clockwise positive.

    Example:
        >>> import numpy as np
        >>> square = np.array([[1, -1], [1, 1], [-1, 1], [-1, -1]], float)
        >>> winding_number(square, closed=True)
        1.0
    """
    pts, c = _as_polyline(points_2d, center)
    a = pts - c
    if closed:
        b = np.roll(a, -1, axis=0)
    else:
        a, b = a[:-1], a[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = np.einsum("ij,ij->i", a, b)
    return float(np.arctan2(cross, dot).sum() / (2.0 * np.pi))


def winding_number_gradient(
    points_2d, center=(0.0, 0.0), closed: bool = False
) -> tuple[float, np.ndarray, np.ndarray]:
    """Winding number and its gradient with respect to the vertices and the centre.

    Each segment's angle is phi(a_{i+1}) - phi(a_i) with phi the polar angle,
    whose gradient is (-a_y, a_x) / ``|a|^2``; interior vertices cancel, so only the
    two end vertices of an open curve have non-zero gradient (none for closed).

    Returns:
        (w, dw_dpoints (n, 2), dw_dcenter (2,)).
    """
    w = winding_number(points_2d, center, closed)
    pts, c = _as_polyline(points_2d, center)
    grad = np.zeros_like(pts)
    if not closed:
        for idx, sign in ((len(pts) - 1, 1.0), (0, -1.0)):
            a = pts[idx] - c
            grad[idx] += sign * np.array([-a[1], a[0]]) / (a @ a) / (2.0 * np.pi)
    return w, grad, -grad.sum(axis=0)
