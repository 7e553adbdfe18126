"""Target frames on a loop segment (the paper's Sec. III-C, Fig. 4).

For segment i of a closed loop X_0..X_{s-1}: midpoint M_i = (X_i + X_{i+1}) / 2
(the paper's "1/2 (X_{i+1} - X_i)" is a typo), unit tangent T_i, the loop
centre L (length-weighted centroid of the polyline), V_i1 the unit component
of L - M_i orthogonal to T_i, V_i2 = T_i x V_i1, and the plane Pi_i through
M_i with normal T_i. Coordinates in Pi_i are (<y - M, V1>, <y - M, V2>).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..topology.loop_set import LoopSet


@dataclass(frozen=True)
class SegmentFrame:
    """The orthonormal frame (T, V1, V2) at the midpoint of one loop segment.

    Attributes:
        index: segment index i (from vertex i to vertex i + 1, cyclically).
        midpoint: M_i, (3,).
        tangent: T_i, (3,).
        v1: V_i1, towards the loop centre, (3,).
        v2: V_i2 = T x V1, (3,).
        centre: L, the loop centre, (3,).
        loop: (k, 3) the loop the frame belongs to (closed polyline).
        approach: the angle (rad) V1 and V2 were turned about T from the paper's frame.
    """

    index: int
    midpoint: np.ndarray
    tangent: np.ndarray
    v1: np.ndarray
    v2: np.ndarray
    centre: np.ndarray
    loop: np.ndarray
    approach: float = 0.0

    @property
    def plane_basis(self) -> np.ndarray:
        """(2, 3) rows V1, V2: maps a displacement to plane coordinates."""
        return np.stack([self.v1, self.v2])

    def project(self, points: np.ndarray) -> np.ndarray:
        """(..., 2) coordinates in Pi_i of points (..., 3) (orthogonal projection)."""
        return (np.asarray(points) - self.midpoint) @ self.plane_basis.T

    def plane_offset(self, points: np.ndarray) -> np.ndarray:
        """(...,) signed distance <y - M, T> of points from the plane Pi_i."""
        return (np.asarray(points) - self.midpoint) @ self.tangent

    def rotation(self) -> np.ndarray:
        """(3, 3) matrix with columns T, V1, V2 (a right-handed frame)."""
        return np.stack([self.tangent, self.v1, self.v2], axis=1)


def loop_centre(points: np.ndarray) -> np.ndarray:
    """Length-weighted centroid of a closed polyline (k, 3): its centre of mass as a wire."""
    pts = np.asarray(points, dtype=float)
    nxt = np.roll(pts, -1, axis=0)
    w = np.linalg.norm(nxt - pts, axis=1)
    if w.sum() <= 0:
        return pts.mean(axis=0)
    return ((pts + nxt) / 2 * w[:, None]).sum(axis=0) / w.sum()


def segment_frame(points: np.ndarray, index: int, approach: float = 0.0) -> SegmentFrame:
    """The frame of segment ``index`` of a closed loop (k, 3).

    If L - M is parallel to T (a degenerate loop), V1 falls back to the
    direction to the loop vertex farthest from the tangent line. ``approach`` (rad)
    then turns V1 and V2 about T (V2 = T x V1 still).
    """
    pts = np.asarray(points, dtype=float)
    k = len(pts)
    if k < 3:
        raise ValueError(f"a loop needs at least 3 vertices, got {k}")
    if not 0 <= index < k:
        raise IndexError(f"segment index {index} out of range for a loop of {k} segments")
    a, b = pts[index], pts[(index + 1) % k]
    length = np.linalg.norm(b - a)
    if length <= 0:
        raise ValueError(f"segment {index} has zero length")
    t = (b - a) / length
    m = (a + b) / 2
    centre = loop_centre(pts)
    v = centre - m
    v -= (v @ t) * t
    if np.linalg.norm(v) < 1e-9 * max(1.0, np.linalg.norm(centre - m)):
        off = pts - m
        off -= np.outer(off @ t, t)
        v = off[np.argmax(np.linalg.norm(off, axis=1))]
    v1 = v / np.linalg.norm(v)
    v2 = np.cross(t, v1)
    if approach:
        c, s = np.cos(approach), np.sin(approach)
        v1, v2 = c * v1 + s * v2, c * v2 - s * v1
    return SegmentFrame(index, m, t, v1, v2, centre, pts, float(approach))


def segment_frames(points: np.ndarray) -> list[SegmentFrame]:
    """Frames of every segment of a closed loop."""
    return [segment_frame(points, i) for i in range(len(points))]


def loop_segment_frame(loops: LoopSet, loop: int, segment: int, *, refined: bool = False,
                       approach: float = 0.0) -> SegmentFrame:
    """The frame of segment ``segment`` of loop ``loop`` of a LoopSet (its exact loop, or
    its refined copy), approached at ``approach`` (rad; see :func:`segment_frame`)."""
    return segment_frame(loops.loop_points(loop, refined), segment, approach)
