"""Watertight procedural meshes of objects with holes, in metres.

The paper's AIM@SHAPE meshes are not available, so these are recognisable
stand-ins built to have exactly the holes the paper reports (chair 7,
scissors 2, double torus 2, toy 1, cup 1). Like the paper's simulation objects
(its real mug is scaled x2.5 before grasping), they are larger than household
objects: every hole must stay open under the 4 cm edge rule, which fills any
hole whose inradius is below 4 / sqrt(3) = 2.3 cm. Their bars, rings and
handles are 2.5 cm thick, the paper's proportions (a 1 cm mug handle at x2.5).

Every builder takes ``scale`` (1.0 = the size documented in its docstring).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import trimesh

from ..errors import ObjectError, UnknownObjectError

# Bars, rings and handles are 2.5 cm thick, as on the paper's scaled objects (a
# real mug handle of about 1 cm, scaled x2.5 as the paper scales its mug).
BAR_RADIUS = 0.0125


def tube_mesh(curve: np.ndarray, radius: float, sides: int = 16) -> trimesh.Trimesh:
    """A watertight tube of constant radius around a closed space curve.

    Frames are parallel-transported along the curve and the residual twist is
    spread evenly, so the tube closes without a seam.

    Args:
        curve: (n, 3) closed curve samples (first point not repeated).
        radius: tube radius (m).
        sides: vertices around each cross-section.
    """
    c = np.asarray(curve, dtype=float)
    n = len(c)
    tangent = np.roll(c, -1, axis=0) - np.roll(c, 1, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    seed = np.cross(tangent[0], [0.0, 0.0, 1.0])
    if np.linalg.norm(seed) < 1e-6:
        seed = np.cross(tangent[0], [1.0, 0.0, 0.0])
    normals = np.zeros_like(c)
    normals[0] = seed / np.linalg.norm(seed)
    for i in range(1, n + 1):
        t = tangent[i % n]
        v = normals[i - 1] - (normals[i - 1] @ t) * t
        v /= np.linalg.norm(v)
        if i < n:
            normals[i] = v
        else:
            closing = v
    # Twist left over after one turn, removed gradually.
    b0 = np.cross(tangent[0], normals[0])
    twist = np.arctan2(closing @ b0, closing @ normals[0])
    angles = -twist * np.arange(n) / n
    binormals = np.cross(tangent, normals)
    n_rot = np.cos(angles)[:, None] * normals + np.sin(angles)[:, None] * binormals
    b_rot = np.cross(tangent, n_rot)
    phi = 2 * np.pi * np.arange(sides) / sides
    verts = (
        c[:, None, :]
        + radius * np.cos(phi)[None, :, None] * n_rot[:, None, :]
        + radius * np.sin(phi)[None, :, None] * b_rot[:, None, :]
    ).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n), np.arange(sides), indexing="ij")
    a = i * sides + j
    b = ((i + 1) % n) * sides + j
    cc = ((i + 1) % n) * sides + (j + 1) % sides
    d = i * sides + (j + 1) % sides
    faces = np.concatenate([np.stack([a, b, cc], -1), np.stack([a, cc, d], -1)]).reshape(-1, 3)
    mesh = trimesh.Trimesh(verts, faces, process=True)
    mesh.fix_normals()
    return mesh


def _union(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    out = trimesh.boolean.union(meshes, engine="manifold")
    out.fix_normals()
    return out


def _difference(a: trimesh.Trimesh, b: trimesh.Trimesh) -> trimesh.Trimesh:
    out = trimesh.boolean.difference([a, b], engine="manifold")
    out.fix_normals()
    return out


def _box(extents, center) -> trimesh.Trimesh:
    pose = trimesh.transformations.translation_matrix(center)
    return trimesh.creation.box(extents=extents, transform=pose)


def _rounded_rectangle(width: float, height: float, corner: float, n: int = 96) -> np.ndarray:
    """(n, 2) closed path of a rounded rectangle centred at the origin."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    # Superellipse-like rounding: a rectangle with circular corners, sampled by angle.
    hx, hy = width / 2 - corner, height / 2 - corner
    x = np.cos(t)
    y = np.sin(t)
    px = np.sign(x) * hx + corner * x
    py = np.sign(y) * hy + corner * y
    return np.stack([px, py], axis=1)


def torus(scale: float = 1.0) -> trimesh.Trimesh:
    """A torus (one hole): centre-line radius 8 cm, a 2.5 cm thick ring."""
    t = np.linspace(0, 2 * np.pi, 128, endpoint=False)
    curve = 0.08 * np.stack([np.cos(t), np.sin(t), 0 * t], axis=1)
    return tube_mesh(curve * scale, BAR_RADIUS * scale, sides=16)


def cup_body(scale: float = 1.0) -> trimesh.Trimesh:
    """A cup without a handle (genus 0): 16 cm wide, 22 cm tall, 8 mm wall."""
    radius, height, wall, bottom = 0.08, 0.22, 0.008, 0.012
    outer = trimesh.creation.cylinder(radius=radius, height=height, sections=64)
    outer.apply_translation([0, 0, height / 2])
    inner = trimesh.creation.cylinder(radius=radius - wall, height=height, sections=64)
    inner.apply_translation([0, 0, bottom + height / 2])
    body = _difference(outer, inner)
    body.apply_scale(scale)
    return body


CUP_RADIUS, CUP_HEIGHT, CUP_WALL = 0.08, 0.22, 0.008
CUP_HOLE = (0.11, 0.13)  # the handle hole's width and height


def cup_hole_centre(scale: float = 1.0) -> np.ndarray:
    """(3,) the centre of the cup's handle hole (the hole's axis is y)."""
    x = CUP_RADIUS - CUP_WALL / 2 + (CUP_HOLE[0] + 2 * BAR_RADIUS) / 2
    return scale * np.array([x, 0.0, CUP_HEIGHT / 2 + 0.005])


def cup(scale: float = 1.0) -> trimesh.Trimesh:
    """A large mug (one hole): the body of :func:`cup_body` with a D-shaped handle.

    The handle's hole is 11 cm wide and 13 cm tall (it stays open under the
    4 cm rule down to 40 % scale); its bar is 2.5 cm thick.
    """
    radius, height, wall, bottom = CUP_RADIUS, CUP_HEIGHT, CUP_WALL, 0.012
    tube_r = BAR_RADIUS
    hole_w, hole_h = CUP_HOLE
    path2 = _rounded_rectangle(hole_w + 2 * tube_r, hole_h + 2 * tube_r, corner=0.035)
    # The handle's inner straight side runs inside the wall.
    cx, _, cz = cup_hole_centre()
    curve = np.stack([path2[:, 0] + cx, 0 * path2[:, 0], path2[:, 1] + cz], 1)
    handle = tube_mesh(curve, tube_r, sides=16)
    outer = trimesh.creation.cylinder(radius=radius, height=height, sections=64)
    outer.apply_translation([0, 0, height / 2])
    cavity = trimesh.creation.cylinder(radius=radius - wall, height=height, sections=64)
    cavity.apply_translation([0, 0, bottom + height / 2])
    mesh = _difference(_union([outer, handle]), cavity)
    mesh.apply_scale(scale)
    return mesh


def double_torus(scale: float = 1.0) -> trimesh.Trimesh:
    """Two tori merged side by side (genus 2): rings of radius 6 cm, 2.5 cm thick."""
    big, tube = 0.06, BAR_RADIUS
    d = 2 * big - 0.8 * tube  # tubes overlap; the two holes stay apart
    t = np.linspace(0, 2 * np.pi, 128, endpoint=False)
    ring = big * np.stack([np.cos(t), np.sin(t), 0 * t], axis=1)
    a = tube_mesh(ring - [d / 2, 0, 0], tube, sides=16)
    b = tube_mesh(ring + [d / 2, 0, 0], tube, sides=16)
    mesh = _union([a, b])
    mesh.apply_scale(scale)
    return mesh


def trefoil_curve(num: int = 256, size: float = 0.065) -> np.ndarray:
    """(num, 3) trefoil knot (sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t) * size."""
    t = np.linspace(0, 2 * np.pi, num, endpoint=False)
    x = np.sin(t) + 2 * np.sin(2 * t)
    y = np.cos(t) - 2 * np.cos(2 * t)
    z = -np.sin(3 * t)
    return size * np.stack([x, y, z], axis=1)


def toy(scale: float = 1.0) -> trimesh.Trimesh:
    """The "toy": a knotted tube (trefoil, about 38 cm across, 2.5 cm thick).

    One hole, but its strands pass close to each other, so the local
    geometry around the loop is complicated, as for the paper's toy.
    """
    mesh = tube_mesh(trefoil_curve(), BAR_RADIUS, sides=14)
    mesh.apply_scale(scale)
    return mesh


def scissors(scale: float = 1.0) -> trimesh.Trimesh:
    """Opened scissors, 54 cm long (two finger rings of hole radius 3.3 cm).

    Two crossing halves (blade + arm + ring) joined by a pivot pin. The rings'
    2.5 cm bars are thickened outwards: the holes keep their 3.3 cm radius.
    """
    ring_tube, thick = BAR_RADIUS, 0.01
    ring_r = 0.033 + ring_tube  # centre line of the ring
    ring_c = np.array([-0.22, 0.085])
    blade_tip = np.array([0.26, -0.045])
    parts = []
    t = np.linspace(0, 2 * np.pi, 96, endpoint=False)
    for sign in (1.0, -1.0):
        rc = ring_c * [1, sign]
        tip = blade_tip * [1, sign]
        ring = np.stack([rc[0] + ring_r * np.cos(t), rc[1] + ring_r * np.sin(t), 0 * t], 1)
        parts.append(tube_mesh(ring, ring_tube, sides=12))
        # Arm: pivot -> ring edge; blade: pivot -> tip (a tapered slab).
        ring_edge = rc + ring_r * (-rc) / np.linalg.norm(rc)
        parts.append(_bar(np.zeros(2), ring_edge, 0.022, 0.016, thick))
        parts.append(_bar(np.zeros(2) - 0.02 * tip / np.linalg.norm(tip), tip, 0.03, 0.008,
                          0.6 * thick))
    pin = trimesh.creation.cylinder(radius=0.012, height=0.02, sections=32)
    parts.append(pin)
    mesh = _union(parts)
    mesh.apply_scale(scale)
    return mesh


def _bar(a: np.ndarray, b: np.ndarray, width_a: float, width_b: float,
         thickness: float) -> trimesh.Trimesh:
    """A flat tapered bar in the xy-plane from a to b (convex hull of two slabs)."""
    d = (b - a) / np.linalg.norm(b - a)
    n = np.array([-d[1], d[0]])
    corners = []
    for p, w in ((a, width_a), (b, width_b)):
        for s in (-1, 1):
            for z in (-thickness / 2, thickness / 2):
                q = p + s * (w / 2) * n
                corners.append([q[0], q[1], z])
    return trimesh.convex.convex_hull(np.array(corners))


def chair(scale: float = 1.0) -> trimesh.Trimesh:
    """A child's chair (7 holes): 28 x 28 cm seat at 24 cm, back up to 48 cm.

    Four 2.5 cm legs joined by a ring of stretchers under the seat (4 side
    holes) and a backrest of two posts, a top rail and two slats (3 holes, 6
    cm gaps; at a 24 cm seat the 4.7 cm gaps fill in under the 4 cm rule). At
    2100 points its parts are sampled densely enough to fill nearly solid; at
    larger sizes they come out hollow (b2 > 0).
    """
    side, seat_h, seat_t, leg = 0.28, 0.24, 0.02, 2 * BAR_RADIUS
    back_top, stretch_h = 0.48, 0.064
    half = side / 2 - leg / 2
    parts = [_box([side, side, seat_t], [0, 0, seat_h - seat_t / 2])]
    for sx in (-1, 1):
        for sy in (-1, 1):
            top = back_top if sy > 0 else seat_h
            parts.append(_box([leg, leg, top], [sx * half, sy * half, top / 2]))
    span = side - 2 * leg + 0.0032  # overlap into the legs so the union is solid
    z = stretch_h + leg / 2
    parts.append(_box([span, leg, leg], [0, -half, z]))
    parts.append(_box([span, leg, leg], [0, half, z]))
    parts.append(_box([leg, span, leg], [-half, 0, z]))
    parts.append(_box([leg, span, leg], [half, 0, z]))
    rail_z = back_top - 0.04
    parts.append(_box([span, leg, 0.024], [0, half, rail_z]))
    gap = (side - 2 * leg - 2 * leg) / 3
    slat_h = rail_z - seat_h + 0.0032
    for k in (1, 2):
        x = -side / 2 + leg + k * gap + (k - 0.5) * leg
        parts.append(_box([leg, leg * 0.8, slat_h], [x, half, seat_h + slat_h / 2 - 0.0016]))
    mesh = _union(parts)
    mesh.apply_scale(scale)
    return mesh


BUILTIN_OBJECTS: dict[str, Callable[..., trimesh.Trimesh]] = {
    "cup": cup,
    "cup_no_handle": cup_body,
    "torus": torus,
    "double_torus": double_torus,
    "scissors": scissors,
    "chair": chair,
    "toy": toy,
}

# Holes each object is built to have (genus of the solid: b1).
EXPECTED_HOLES = {
    "cup": 1,
    "cup_no_handle": 0,
    "torus": 1,
    "double_torus": 2,
    "scissors": 2,
    "chair": 7,
    "toy": 1,
}


def make_object(name: str, scale: float = 1.0) -> trimesh.Trimesh:
    """Build a built-in object by name (see ``BUILTIN_OBJECTS``).

    Raises:
        UnknownObjectError: for an unknown name (a KeyError), with the known names.
        ObjectError: for a scale that is not a positive number.
    """
    if name not in BUILTIN_OBJECTS:
        raise UnknownObjectError(
            f"unknown object {name!r}; built-in objects are: {', '.join(sorted(BUILTIN_OBJECTS))}"
        )
    if not (np.isfinite(scale) and scale > 0):
        raise ObjectError(f"scale must be a positive number, got {scale}")
    return BUILTIN_OBJECTS[name](scale)
