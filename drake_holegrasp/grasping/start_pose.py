"""The paper's starting-pose heuristic and obstruction test (Sec. IV).

Start: the palm centre ``standoff`` (0.5 m) from M_i along -V_i1, the palm
facing M_i, the fingers' closing plane in Pi_i (palm x = +-T_i), the sign
chosen so both control curves start with positive winding about M_i.

Obstruction: the approach is rejected when the segment from the palm centre
to M_i meets the filtered Delaunay surface farther than ``clearance`` from
M_i (nearer hits are the loop's own surface). The paper's text gives 30 cm,
which can never reject on a small object; the clearance is a parameter. On
a thick ring (a 7 cm tube) every approach is rejected, since the line from
outside crosses the ring's own tube beyond the clearance. Ignoring more of the
material at M lets those approaches through but they do not link (what was tried:
``docs/design/history.md``); another approach in the same plane
(``planning.FALLBACK_APPROACHES``) does: along the torus's axis, the hand wraps the tube
through the hole.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..topology.winding import winding_number
from .frames import SegmentFrame

DEFAULT_STANDOFF = 0.5


@dataclass(frozen=True)
class StartPose:
    """Where the hand starts for one segment.

    Attributes:
        rotation: (3, 3) R_W_palm (columns: palm x, y, z).
        base_position: (3,) origin of the hand's base frame.
        palm_centre: (3,) the palm centre, ``standoff`` from M along -V1.
        sign: +1 if palm x = T, -1 if palm x = -T.
        windings: (2,) windings of the control curves at the start.
    """

    rotation: np.ndarray
    base_position: np.ndarray
    palm_centre: np.ndarray
    sign: int
    windings: np.ndarray

    def matrix(self) -> np.ndarray:
        """4 x 4 homogeneous X_W_base."""
        X = np.eye(4)
        X[:3, :3] = self.rotation
        X[:3, 3] = self.base_position
        return X


def start_pose(
    frame: SegmentFrame,
    curves_in_palm: np.ndarray,
    palm_height: float,
    standoff: float = DEFAULT_STANDOFF,
    *,
    rolled: bool = False,
) -> StartPose:
    """The starting pose for a segment.

    Args:
        frame: the segment's frame.
        curves_in_palm: (2, 8, 3) control curves of the open hand in the hand's
            base frame (from the hand model).
        palm_height: z of the palm centre in the base frame.
        standoff: distance from the palm centre to M (m).
        rolled: the hand turned half a turn about its approach from the paper's choice
            (palm x = -sign T instead of the sign whose windings are larger): the grasp
            search's roll.
    """
    z = frame.v1
    palm = frame.midpoint - standoff * z
    poses = []
    for sign in (1, -1):
        x = sign * frame.tangent
        y = np.cross(z, x)
        R = np.stack([x, y, z], axis=1)
        base = palm - palm_height * z
        world = curves_in_palm @ R.T + base
        w = np.array([winding_number(frame.project(c)) for c in world])
        poses.append(StartPose(R, base, palm, sign, w))
    # the paper's choice: the larger smallest winding (+T on a tie); the roll: the other
    paper = 0 if poses[0].windings.min() >= poses[1].windings.min() else 1
    return poses[1 - paper] if rolled else poses[paper]


def segment_triangle_hits(origin: np.ndarray, target: np.ndarray, vertices: np.ndarray,
                          triangles: np.ndarray, *, eps: float = 1e-12) -> np.ndarray:
    """Distances from ``origin`` along the segment to ``target`` where it crosses triangles.

    Moller-Trumbore, vectorised over triangles (F, 3) on vertices (N, 3). Sorted; a
    crossing through a shared edge or vertex is reported once.
    """
    direction = target - origin
    length = np.linalg.norm(direction)
    if length == 0 or len(triangles) == 0:
        return np.zeros(0)
    d = direction / length
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    e1, e2 = b - a, c - a
    h = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > eps
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = origin - a
    u = inv * np.einsum("ij,ij->i", s, h)
    q = np.cross(s, e1)
    v = inv * (q @ d)
    t = inv * np.einsum("ij,ij->i", e2, q)
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & (t <= length)
    t = np.sort(t[hit])
    # A crossing through an edge or vertex hits every triangle there: count it once.
    return t[np.r_[True, np.diff(t) > 1e-9]] if len(t) else t


def obstruction(
    frame: SegmentFrame,
    hand_position: np.ndarray,
    vertices: np.ndarray,
    triangles: np.ndarray,
    *,
    clearance: float,
    footprint: tuple[float, float] | None = None,
) -> tuple[bool, float | None]:
    """Is the straight approach from ``hand_position`` to M blocked?

    Args:
        frame, hand_position: the target and the palm centre at the start.
        vertices, triangles: the filtered Delaunay surface.
        clearance: hits nearer than this to M (or to its offset copy) do not count.
        footprint: None for the paper's single line. Otherwise the hand's half-widths
            (along V2, the fingers' spread, and along T). Four more lines, offset by
            them, must also be clear, so that the hand's body can pass and not only
            its centre.

    Returns:
        (obstructed, distance from M of the farthest blocking hit or None).
    """
    hand = np.asarray(hand_position, float)
    offsets = [np.zeros(3)]
    if footprint is not None:
        w2, wt = footprint
        offsets += [w2 * frame.v2, -w2 * frame.v2, wt * frame.tangent, -wt * frame.tangent]
    worst = None
    for off in offsets:
        hits = segment_triangle_hits(frame.midpoint + off, hand + off, vertices, triangles)
        far = hits[hits > clearance]
        if len(far):
            worst = max(worst or 0.0, float(far.max()))
    return worst is not None, worst


def approach_clearance(frame: SegmentFrame, hand_position: np.ndarray, points: np.ndarray,
                       exclude_radius: float = 0.04) -> float:
    """Smallest distance from the straight approach (hand -> M) to the object's points,
    ignoring points within ``exclude_radius`` of M (the grasped part itself).

    A larger value means a freer approach; used to pick a default segment.
    """
    a = np.asarray(hand_position, float)
    b = frame.midpoint
    pts = np.asarray(points, float)
    pts = pts[np.linalg.norm(pts - b, axis=1) > exclude_radius]
    if len(pts) == 0:
        return float("inf")
    ab = b - a
    t = np.clip((pts - a) @ ab / (ab @ ab), 0.0, 1.0)
    return float(np.linalg.norm(pts - (a + t[:, None] * ab), axis=1).min())
