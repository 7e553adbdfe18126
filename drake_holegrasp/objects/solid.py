"""Solids made of primitives, sampled without a boolean engine.

A built-in object is a union of primitives (boxes, cylinders, tubes, slabs) minus a union of
cavities. Its mesh, which the plant and the planner use, comes from manifold3d's booleans; its
point clouds do not. They are drawn from the primitives' own surfaces, area-uniformly, and a
point is kept where it lies on the solid's boundary, decided by exact membership tests. So a
cloud depends on the object's geometry and the seed only, never on how a version of a boolean
engine happens to triangulate the result (manifold3d 4.0 retriangulated the chair and changed
its clouds).

Every primitive triangulates itself (no trimesh.creation), so the sample does not depend on a
library's vertex order either; the membership tests match those triangulations exactly, except
for a tube, which is tested against its centre line (a sliver below 0.3 mm at 2.5 cm).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import trimesh

from ..topology.triangles import sample_triangles

# Points sampled on a face are within rounding of it; ties between coincident faces of two
# parts are broken by part order within this distance (m). A part's depth(p) is the signed
# distance-like margin of p inside it (> 0 inside, 0 on its surface).
_TIE = 1e-9


def _quads_to_triangles(quads: np.ndarray) -> np.ndarray:
    return np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])


# The six faces of a hexahedron whose corner 4 i + 2 j + k sits at (i, j, k) of a cube.
_HEXAHEDRON_QUADS = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6],
                              [0, 2, 6, 4], [1, 5, 7, 3]])


def tube_triangles(curve: np.ndarray, radius: float,
                   sides: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """A closed tube's triangles round a closed space curve.

    Frames are parallel-transported along the curve and the residual twist is spread evenly,
    so the tube closes without a seam.

    Args:
        curve: (n, 3) closed curve samples (first point not repeated).
        radius: tube radius (m).
        sides: vertices around each cross-section.

    Returns:
        (n * sides, 3) vertices and (2 n sides, 3) faces.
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
    return verts, faces


@dataclass(frozen=True)
class Box:
    """An axis-aligned box: ``center`` (3,) and ``extents`` (3,) in metres."""

    center: tuple
    extents: tuple

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        corner = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
        verts = np.asarray(self.center) + 0.5 * corner * np.asarray(self.extents)
        return verts, _quads_to_triangles(_HEXAHEDRON_QUADS)

    def depth(self, p: np.ndarray) -> np.ndarray:
        half = 0.5 * np.asarray(self.extents)
        return np.min(half - np.abs(p - np.asarray(self.center)), axis=1)

    def scaled(self, s: float) -> Box:
        return Box(tuple(s * np.asarray(self.center)), tuple(s * np.asarray(self.extents)))


@dataclass(frozen=True)
class Cylinder:
    """A prism on a regular ``sections``-gon of circumradius ``radius``, axis z.

    ``z`` is (bottom, top) and ``xy`` the axis's position (m).
    """

    radius: float
    z: tuple
    xy: tuple = (0.0, 0.0)
    sections: int = 64

    def _angles(self) -> np.ndarray:
        return 2 * np.pi * np.arange(self.sections) / self.sections

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        n, t = self.sections, self._angles()
        ring = np.stack([self.xy[0] + self.radius * np.cos(t),
                         self.xy[1] + self.radius * np.sin(t)], axis=1)
        bottom = np.column_stack([ring, np.full(n, self.z[0])])
        top = np.column_stack([ring, np.full(n, self.z[1])])
        centres = np.array([[*self.xy, self.z[0]], [*self.xy, self.z[1]]])
        verts = np.concatenate([bottom, top, centres])
        k, k1 = np.arange(n), (np.arange(n) + 1) % n
        side = _quads_to_triangles(np.stack([k, k1, n + k1, n + k], axis=1))
        caps = np.concatenate([np.stack([np.full(n, 2 * n), k1, k], axis=1),
                               np.stack([np.full(n, 2 * n + 1), n + k, n + k1], axis=1)])
        return verts, np.concatenate([side, caps])

    def depth(self, p: np.ndarray) -> np.ndarray:
        # The polygon: under every edge's supporting line (apothem r cos(pi / n)).
        mid = self._angles() + np.pi / self.sections
        normals = np.stack([np.cos(mid), np.sin(mid)], axis=1)
        offset = (p[:, :2] - np.asarray(self.xy)) @ normals.T
        radial = self.radius * np.cos(np.pi / self.sections) - offset.max(axis=1)
        return np.minimum(radial, np.minimum(p[:, 2] - self.z[0], self.z[1] - p[:, 2]))

    def scaled(self, s: float) -> Cylinder:
        return replace(self, radius=s * self.radius, z=tuple(s * np.asarray(self.z)),
                       xy=tuple(s * np.asarray(self.xy)))


@dataclass(frozen=True)
class Slab:
    """A convex hexahedron given by its 8 corners, ordered as (x, y, z) in {-1, 1}^3 bits:
    corner ``4 i + 2 j + k`` is at the (i, j, k) corner of a deformed cube."""

    corners: tuple

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray(self.corners, float), _quads_to_triangles(_HEXAHEDRON_QUADS)

    def depth(self, p: np.ndarray) -> np.ndarray:
        verts, faces = self.triangles()
        tri = verts[faces]
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        centre = verts.mean(axis=0)
        # Orient each plane outward, whatever the corners' handedness.
        normal *= np.sign(np.einsum("ij,ij->i", tri[:, 0] - centre, normal))[:, None]
        height = np.einsum("mfi,fi->mf", p[:, None, :] - tri[None, :, 0], normal)
        return -height.max(axis=1)

    def scaled(self, s: float) -> Slab:
        return Slab(tuple(map(tuple, s * np.asarray(self.corners))))


@dataclass(frozen=True)
class Tube:
    """A tube of ``radius`` round a closed polyline ``curve`` (n, 3), ``sides`` per ring."""

    curve: tuple
    radius: float
    sides: int = 16

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        return tube_triangles(np.asarray(self.curve), self.radius, self.sides)

    def depth(self, p: np.ndarray) -> np.ndarray:
        a = np.asarray(self.curve)
        b = np.roll(a, -1, axis=0)
        ab = b - a
        t = np.einsum("mni,ni->mn", p[:, None, :] - a[None], ab) / np.einsum("ni,ni->n", ab, ab)
        closest = a[None] + np.clip(t, 0.0, 1.0)[..., None] * ab[None]
        dist = np.linalg.norm(p[:, None, :] - closest, axis=2).min(axis=1)
        # Between the polygon's apothem and circumradius.
        return 0.5 * self.radius * (1 + np.cos(np.pi / self.sides)) - dist

    def scaled(self, s: float) -> Tube:
        return replace(self, curve=tuple(map(tuple, s * np.asarray(self.curve))),
                       radius=s * self.radius)


@dataclass(frozen=True)
class Solid:
    """The union of ``add`` minus the union of ``subtract`` (primitives above).

    Attributes:
        add: the parts that make the object.
        subtract: cavities cut out of it.
    """

    add: tuple
    subtract: tuple = field(default=())

    def scaled(self, s: float) -> Solid:
        return Solid(tuple(p.scaled(s) for p in self.add),
                     tuple(p.scaled(s) for p in self.subtract))

    def mesh(self) -> trimesh.Trimesh:
        """The solid as one watertight mesh (manifold3d's booleans)."""
        add = [_part_mesh(p) for p in self.add]
        out = add[0] if len(add) == 1 else trimesh.boolean.union(add, engine="manifold")
        if self.subtract:
            out = trimesh.boolean.difference([out, *(_part_mesh(p) for p in self.subtract)],
                                             engine="manifold")
        out.fix_normals()
        return out

    def sample_surface(self, num: int, rng: np.random.Generator) -> np.ndarray:
        """(num, 3) area-uniform points on the solid's boundary.

        Rejection sampling: points are drawn on every part's surface and kept where they are on
        the boundary of the result. Of two coincident faces, the earlier part's is kept.
        """
        parts = [*self.add, *self.subtract]
        soups = [p.triangles() for p in parts]
        offsets = np.cumsum([0] + [len(v) for v, _ in soups])
        verts = np.concatenate([v for v, _ in soups])
        faces = np.concatenate([f + o for (_, f), o in zip(soups, offsets)])
        owner = np.concatenate([np.full(len(f), i) for i, (_, f) in enumerate(soups)])
        kept, total = [], 0
        batch = 2 * num + 64
        while total < num:
            pts, face = sample_triangles(verts, faces, batch, rng)
            keep = self._on_boundary(pts, owner[face])
            kept.append(pts[keep])
            total += int(keep.sum())
            if total == 0 and len(kept) > 50:
                raise ValueError("the solid has no boundary: every part is cut away")
        return np.concatenate(kept)[:num]

    def _on_boundary(self, pts: np.ndarray, owner: np.ndarray) -> np.ndarray:
        """Whether each point, on the surface of part ``owner``, bounds the solid."""
        n_add = len(self.add)
        in_add = np.zeros(len(pts), dtype=bool)
        in_sub = np.zeros(len(pts), dtype=bool)
        for j, part in enumerate([*self.add, *self.subtract]):
            others = np.flatnonzero(owner != j)
            if len(others) == 0:
                continue
            depth = part.depth(pts[others])
            # Closed for parts before the owner, open after: of two coincident faces only
            # the earlier part's points survive.
            inside = np.where(j < owner[others], depth >= -_TIE, depth > _TIE)
            (in_add if j < n_add else in_sub)[others] |= inside
        from_add = owner < n_add
        # On an added part: the solid changes across it iff no other part covers the point.
        # On a cavity: iff the point is inside the material and no other cavity covers it.
        return np.where(from_add, ~in_add & ~in_sub, in_add & ~in_sub)


def _part_mesh(part) -> trimesh.Trimesh:
    verts, faces = part.triangles()
    mesh = trimesh.Trimesh(verts, faces, process=True)
    mesh.fix_normals()
    return mesh
