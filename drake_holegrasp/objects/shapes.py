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
from .solid import Box, Cylinder, Slab, Solid, Tube, tube_triangles

# Bars, rings and handles are 2.5 cm thick, as on the paper's scaled objects (a
# real mug handle of about 1 cm, scaled x2.5 as the paper scales its mug).
BAR_RADIUS = 0.0125


def tube_mesh(curve: np.ndarray, radius: float, sides: int = 16) -> trimesh.Trimesh:
    """A watertight tube of constant radius around a closed space curve.

    Args:
        curve: (n, 3) closed curve samples (first point not repeated).
        radius: tube radius (m).
        sides: vertices around each cross-section.
    """
    verts, faces = tube_triangles(np.asarray(curve, dtype=float), radius, sides)
    mesh = trimesh.Trimesh(verts, faces, process=True)
    mesh.fix_normals()
    return mesh


def _built(solid: Solid) -> trimesh.Trimesh:
    """The solid's mesh, carrying the solid so that clouds are sampled from its parts."""
    mesh = solid.mesh()
    mesh.metadata["solid"] = solid
    mesh.metadata["solid_bounds"] = mesh.bounds.copy()
    return mesh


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


def _ring(radius: float, centre=(0.0, 0.0, 0.0), num: int = 128) -> tuple:
    t = np.linspace(0, 2 * np.pi, num, endpoint=False)
    curve = np.stack([radius * np.cos(t), radius * np.sin(t), 0 * t], axis=1) + centre
    return tuple(map(tuple, curve))


def _box(extents, center) -> Box:
    return Box(tuple(center), tuple(extents))


def torus_solid() -> Solid:
    """A torus (one hole): centre-line radius 8 cm, a 2.5 cm thick ring."""
    return Solid((Tube(_ring(0.08), BAR_RADIUS, sides=16),))


CUP_RADIUS, CUP_HEIGHT, CUP_WALL = 0.08, 0.22, 0.008
CUP_BOTTOM = 0.012
CUP_HOLE = (0.11, 0.13)  # the handle hole's width and height


def _cup_shell() -> tuple[Cylinder, Cylinder]:
    outer = Cylinder(CUP_RADIUS, (0.0, CUP_HEIGHT))
    # The cavity rises past the rim, so the rim is open.
    cavity = Cylinder(CUP_RADIUS - CUP_WALL, (CUP_BOTTOM, CUP_BOTTOM + CUP_HEIGHT))
    return outer, cavity


def cup_body_solid() -> Solid:
    """A cup without a handle (genus 0): 16 cm wide, 22 cm tall, 8 mm wall."""
    outer, cavity = _cup_shell()
    return Solid((outer,), (cavity,))


def cup_hole_centre(scale: float = 1.0) -> np.ndarray:
    """(3,) the centre of the cup's handle hole (the hole's axis is y)."""
    x = CUP_RADIUS - CUP_WALL / 2 + (CUP_HOLE[0] + 2 * BAR_RADIUS) / 2
    return scale * np.array([x, 0.0, CUP_HEIGHT / 2 + 0.005])


def cup_solid() -> Solid:
    """A large mug (one hole): the body of :func:`cup_body_solid` with a D-shaped handle.

    The handle's hole is 11 cm wide and 13 cm tall (it stays open under the
    4 cm rule down to 40 % scale); its bar is 2.5 cm thick.
    """
    hole_w, hole_h = CUP_HOLE
    path2 = _rounded_rectangle(hole_w + 2 * BAR_RADIUS, hole_h + 2 * BAR_RADIUS, corner=0.035)
    # The handle's inner straight side runs inside the wall.
    cx, _, cz = cup_hole_centre()
    curve = np.stack([path2[:, 0] + cx, 0 * path2[:, 0], path2[:, 1] + cz], 1)
    outer, cavity = _cup_shell()
    return Solid((outer, Tube(tuple(map(tuple, curve)), BAR_RADIUS, sides=16)), (cavity,))


def double_torus_solid() -> Solid:
    """Two tori merged side by side (genus 2): rings of radius 6 cm, 2.5 cm thick."""
    big = 0.06
    d = 2 * big - 0.8 * BAR_RADIUS  # tubes overlap; the two holes stay apart
    return Solid(tuple(Tube(_ring(big, (sign * d / 2, 0, 0)), BAR_RADIUS, sides=16)
                       for sign in (-1, 1)))


def trefoil_curve(num: int = 256, size: float = 0.065) -> np.ndarray:
    """(num, 3) trefoil knot (sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t) * size."""
    t = np.linspace(0, 2 * np.pi, num, endpoint=False)
    x = np.sin(t) + 2 * np.sin(2 * t)
    y = np.cos(t) - 2 * np.cos(2 * t)
    z = -np.sin(3 * t)
    return size * np.stack([x, y, z], axis=1)


def toy_solid() -> Solid:
    """The "toy": a knotted tube (trefoil, about 38 cm across, 2.5 cm thick).

    One hole, but its strands pass close to each other, so the local
    geometry around the loop is complicated, as for the paper's toy.
    """
    return Solid((Tube(tuple(map(tuple, trefoil_curve())), BAR_RADIUS, sides=14),))


def scissors_solid() -> Solid:
    """Opened scissors, 54 cm long (two finger rings of hole radius 3.3 cm).

    Two crossing halves (blade + arm + ring) joined by a pivot pin. The rings'
    2.5 cm bars are thickened outwards: the holes keep their 3.3 cm radius.
    """
    thick = 0.01
    ring_r = 0.033 + BAR_RADIUS  # centre line of the ring
    ring_c = np.array([-0.22, 0.085])
    blade_tip = np.array([0.26, -0.045])
    parts = []
    for sign in (1.0, -1.0):
        rc = ring_c * [1, sign]
        tip = blade_tip * [1, sign]
        parts.append(Tube(_ring(ring_r, (rc[0], rc[1], 0.0), num=96), BAR_RADIUS, sides=12))
        # Arm: pivot -> ring edge; blade: pivot -> tip (a tapered slab).
        ring_edge = rc + ring_r * (-rc) / np.linalg.norm(rc)
        parts.append(_bar(np.zeros(2), ring_edge, 0.022, 0.016, thick))
        parts.append(_bar(np.zeros(2) - 0.02 * tip / np.linalg.norm(tip), tip, 0.03, 0.008,
                          0.6 * thick))
    parts.append(Cylinder(0.012, (-0.01, 0.01), sections=32))
    return Solid(tuple(parts))


def _bar(a: np.ndarray, b: np.ndarray, width_a: float, width_b: float,
         thickness: float) -> Slab:
    """A flat tapered bar in the xy-plane from a to b."""
    d = (b - a) / np.linalg.norm(b - a)
    n = np.array([-d[1], d[0]])
    corners = []
    for p, w in ((a, width_a), (b, width_b)):
        for s in (-1, 1):
            for z in (-thickness / 2, thickness / 2):
                q = p + s * (w / 2) * n
                corners.append((q[0], q[1], z))
    return Slab(tuple(corners))


def chair_solid() -> Solid:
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
    return Solid(tuple(parts))


def _builder(solid_of: Callable[[], Solid]) -> Callable[..., trimesh.Trimesh]:
    def build(scale: float = 1.0) -> trimesh.Trimesh:
        return _built(solid_of().scaled(scale))

    build.__name__ = solid_of.__name__.removesuffix("_solid")
    build.__doc__ = solid_of.__doc__
    return build


torus = _builder(torus_solid)
cup_body = _builder(cup_body_solid)
cup = _builder(cup_solid)
double_torus = _builder(double_torus_solid)
toy = _builder(toy_solid)
scissors = _builder(scissors_solid)
chair = _builder(chair_solid)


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

    Example:
        >>> mesh = make_object("cup")
        >>> mesh.is_watertight, [round(float(e), 2) for e in mesh.extents]  # metres
        (True, [0.3, 0.16, 0.22])
    """
    if name not in BUILTIN_OBJECTS:
        raise UnknownObjectError(
            f"unknown object {name!r}; built-in objects are: {', '.join(sorted(BUILTIN_OBJECTS))}"
        )
    if not (np.isfinite(scale) and scale > 0):
        raise ObjectError(f"scale must be a positive number, got {scale}")
    return BUILTIN_OBJECTS[name](scale)
