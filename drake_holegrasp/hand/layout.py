"""The hand's layout as plain data (no Drake): the names and limits of its state p, the
control curves' points, and the points on its collision geometry that the collision potential
samples. The plant (``hand.plant``) and the systems read them; so can anything Drake-free.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .barrett_sdf import (
    BASE_BOX,
    DISTAL_LENGTH,
    FINGER_RADIUS,
    PALM_PAD,
    PALM_SURFACE_Z,
    PROXIMAL_LENGTH,
    PROXIMAL_RANGE,
    SPREAD_RANGE,
)

BASE_JOINTS = ("base_x", "base_y", "base_z", "base_yaw", "base_pitch", "base_roll")


HAND_JOINTS = ("f1_spread", "f1_proximal", "f2_proximal", "f3_proximal")


DISTAL_JOINTS = ("f1_distal", "f2_distal", "f3_distal")


STATE_NAMES = ("x", "y", "z", "yaw", "pitch", "roll", "spread", "f1", "f2", "f3")


STATE_SIZE = 10


MOTOR_INDEX = np.array([STATE_NAMES.index(f) for f in ("f1", "f2", "f3")])
SPREAD_INDEX = STATE_NAMES.index("spread")


@dataclass(frozen=True)
class ControlCurveSpec:
    """Control points of one curve: (frame name, point in that frame) in order."""

    name: str
    points: tuple[tuple[str, tuple[float, float, float]], ...]


def _curve(finger: str) -> ControlCurveSpec:
    origin = (0.0, 0.0, 0.0)
    pts = [(f"{finger}_tip", origin), (f"{finger}_distal_link", origin),
           (f"{finger}_proximal_link", origin)]
    pts.append((f"{finger}_knuckle_link", origin))
    pts.append(("palm_centre", origin))
    pts += [("f3_proximal_link", origin), ("f3_distal_link", origin), ("f3_tip", origin)]
    return ControlCurveSpec(f"alpha_{finger[1]}", tuple(pts))


# alpha_j: Fj tip -> distal joint -> proximal joint -> knuckle -> palm -> F3 proximal
# -> F3 distal -> F3 tip (the paper's Fig. 3); each point is a joint-frame origin.
CONTROL_CURVES = (_curve("f1"), _curve("f2"))


CURVE_POINTS = len(CONTROL_CURVES[0].points)


#: The largest gap (m) allowed between the hand's collision surface and the nearest
#: potential sample: the collision potential's range (grasping.task_map).
SAMPLE_SPACING = 0.01


def axis_samples(z0: float, z1: float, spacing: float) -> np.ndarray:
    """(k, 3) points on the z axis from z0 to z1, at most ``spacing`` apart."""
    z = np.linspace(z0, z1, int(np.ceil((z1 - z0) / spacing)) + 1)
    return np.c_[0 * z, 0 * z, z]


def box_surface_samples(extents, centre, spacing: float) -> np.ndarray:
    """(k, 3) points on the six faces of an axis-aligned box, at most ``spacing`` apart
    along each face's edges (so no face point is farther than spacing / sqrt 2).

    Args:
        extents: (3,) the box's sizes; centre: (3,) its centre; spacing: (m).
    """
    ext, centre = np.asarray(extents, float), np.asarray(centre, float)
    ticks = [np.linspace(-e / 2, e / 2, int(np.ceil(e / spacing)) + 1) for e in ext]
    faces = []
    for axis in range(3):
        u, v = [k for k in range(3) if k != axis]
        gu, gv = np.meshgrid(ticks[u], ticks[v], indexing="ij")
        for side in (-1.0, 1.0):
            pts = np.zeros((gu.size, 3))
            pts[:, u], pts[:, v] = gu.ravel(), gv.ravel()
            pts[:, axis] = side * ext[axis] / 2
            faces.append(pts)
    return np.unique(np.round(np.vstack(faces) + centre, 9), axis=0)


def _collision_samples() -> tuple[tuple[str, np.ndarray, float], ...]:
    """Points on the hand for the collision potential: (frame, points (k, 3), radius).

    They cover every collision geometry of the hand (see barrett_sdf): points along
    each finger capsule's axis, cap centre to cap centre (the surface is ``radius``
    away), and points on every face of the palm pad and the base housing (radius 0),
    at most SAMPLE_SPACING apart. The knuckles have no collision geometry.
    """
    rows = []
    prox_half = (PROXIMAL_LENGTH - 0.006 - 2 * FINGER_RADIUS) / 2
    dist_r = 0.92 * FINGER_RADIUS
    dist_half = (DISTAL_LENGTH - 0.004 - 2 * dist_r) / 2
    dist_centre = 0.004 + dist_r + dist_half
    for f in ("f1", "f2", "f3"):
        rows.append((f"{f}_proximal_link",
                     axis_samples(PROXIMAL_LENGTH / 2 - prox_half,
                                   PROXIMAL_LENGTH / 2 + prox_half, SAMPLE_SPACING),
                     FINGER_RADIUS))
        rows.append((f"{f}_distal_link",
                     axis_samples(dist_centre - dist_half, dist_centre + dist_half,
                                   SAMPLE_SPACING), dist_r))
    pad = box_surface_samples(PALM_PAD, (0, 0, PALM_SURFACE_Z - PALM_PAD[2] / 2),
                              SAMPLE_SPACING)
    base = box_surface_samples(BASE_BOX, (0, 0, BASE_BOX[2] / 2), SAMPLE_SPACING)
    # Where the pad sits on the housing, both faces are inside the hand.
    pad = pad[pad[:, 2] > BASE_BOX[2] + 1e-9]
    hidden = ((np.abs(base[:, 0]) < PALM_PAD[0] / 2) & (np.abs(base[:, 1]) < PALM_PAD[1] / 2)
              & (base[:, 2] > BASE_BOX[2] - 1e-9))
    rows.append(("bh_palm", np.vstack([pad, base[~hidden]]), 0.0))
    return tuple(rows)


COLLISION_SAMPLES = _collision_samples()


# Limits of p: base translations and rotations (generous), spread, fingers.
STATE_LOWER = np.r_[-2, -2, -2, -np.pi, -1.4, -np.pi, SPREAD_RANGE[0], [PROXIMAL_RANGE[0]] * 3]


STATE_UPPER = np.r_[2, 2, 2, np.pi, 1.4, np.pi, SPREAD_RANGE[1], [PROXIMAL_RANGE[1]] * 3]


def palm_height() -> float:
    """Height of the palm surface above the hand's base frame (m)."""
    return PALM_SURFACE_Z
