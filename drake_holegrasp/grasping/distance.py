"""Exact distance from points to a triangle mesh, with its gradient, for the collision
potential.

The potential acts within 1 cm of the object, where a distance grid of 3.5-6.4 mm
cells (what fits in memory for a 0.3-0.7 m object) misplaces its gradient by
degrees. Here the mesh is subdivided into small faces once; each query takes the
faces with the nearest centroids (a KD-tree) and the exact closest point on them.
The gradient is then the unit vector from that point: exact wherever the distance
is differentiable (off the medial axis).

Signed for an object's mesh (negative inside); unsigned for an open surface, such
as the filtered Delaunay surface of a single view, which has no inside.

The surfaces a cloud gives live here too: the filtered Delaunay surface the obstruction test
reads (:func:`delaunay_surface`), the same surface as the view the controller's potential
may keep the hand from (:func:`view_surface`), and the repaired mesh a cloud without a mesh
is simulated against (:func:`cloud_surface_mesh`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from ..objects.cache import BoundedCache, array_digest
from ..objects.shell import contact_solid
from ..topology import DEFAULT_MAX_EDGE, filtered_delaunay, port_points

#: Beyond this distance (m) a query reads ``band`` with a zero gradient: the
#: collision potential needs only its 1 cm range plus the hand's sample radii (9 mm).
DEFAULT_BAND = 0.02
#: The far-point mask's voxels (m).
VOXEL_SIZE = 0.005


def closest_points_on_triangles(p: np.ndarray, a: np.ndarray, b: np.ndarray,
                                c: np.ndarray) -> np.ndarray:
    """The closest point to each p on its triangle (a, b, c), row by row.

    By the triangle's Voronoi regions (vertex, edge, face), as in Ericson, Real-Time
    Collision Detection, 5.1.5.

    Args:
        p, a, b, c: (n, 3).

    Returns:
        (n, 3) the closest points.
    """
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    bp = p - b
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    cp = p - c
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    # Face region by default: barycentric (u, v, w) from the signed areas.
    denom = va + vb + vc
    denom = np.where(np.abs(denom) > 1e-300, denom, 1e-300)
    v, w = vb / denom, vc / denom
    out = a + ab * v[:, None] + ac * w[:, None]
    # Edge regions (assigned before the vertex regions, which take precedence).
    in_bc = (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0)
    t = _safe_ratio(d4 - d3, (d4 - d3) + (d5 - d6))
    out = np.where(in_bc[:, None], b + (c - b) * t[:, None], out)
    in_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
    t = _safe_ratio(d2, d2 - d6)
    out = np.where(in_ac[:, None], a + ac * t[:, None], out)
    in_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
    t = _safe_ratio(d1, d1 - d3)
    out = np.where(in_ab[:, None], a + ab * t[:, None], out)
    out = np.where(((d6 >= 0) & (d5 <= d6))[:, None], c, out)
    out = np.where(((d3 >= 0) & (d4 <= d3))[:, None], b, out)
    out = np.where(((d1 <= 0) & (d2 <= 0))[:, None], a, out)
    return out


def _dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", x, y)


def _safe_ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    return np.clip(num / np.where(np.abs(den) > 1e-300, den, 1e-300), 0.0, 1.0)


@dataclass(frozen=True)
class MeshDistanceField:
    """Distance to a triangle mesh (see :func:`mesh_distance_field`).

    Attributes:
        triangles: (F, 3, 3) the mesh's faces, subdivided so that no edge is longer
            than ``max_face_edge``; normals: (F, 3) their unit normals.
        tree: KD-tree of the triangles' centroids.
        signed: negative inside (a watertight mesh), or unsigned (an open surface).
        band: queries farther than this read ``band`` with a zero gradient (m).
        max_face_edge: the subdivision's longest edge (m).
        near_voxels: (nx, ny, nz) bool, True for the voxels (of ``voxel_size``, from
            ``voxel_origin``) that may hold a point within band of the surface: a
            vectorised look-up that spares the KD-tree the hand's far points.
        candidates: triangles tested per query (those with the nearest centroids).
    """

    triangles: np.ndarray
    normals: np.ndarray
    tree: cKDTree
    signed: bool
    band: float
    max_face_edge: float
    near_voxels: np.ndarray
    voxel_origin: np.ndarray
    voxel_size: float
    candidates: int = 8

    def maybe_near(self, points: np.ndarray) -> np.ndarray:
        """(n,) bool: False where a point is surely farther than band from the surface."""
        idx = np.floor((points - self.voxel_origin) / self.voxel_size).astype(np.int64)
        shape = np.array(self.near_voxels.shape)
        inside = np.all((idx >= 0) & (idx < shape), axis=1)
        out = np.zeros(len(points), dtype=bool)
        i = idx[inside]
        out[inside] = self.near_voxels[i[:, 0], i[:, 1], i[:, 2]]
        return out

    @property
    def outside_value(self) -> float:
        return self.band

    def evaluate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distance and its gradient at points.

        Args:
            points: (n, 3).

        Returns:
            (d (n,), grad (n, 3)); beyond ``band``: d = band, grad = 0.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        d = np.full(len(pts), self.band)
        grad = np.zeros((len(pts), 3))
        # Every surface point is within max_face_edge of a centroid: a point with no
        # centroid within band + max_face_edge is beyond band.
        rows = np.flatnonzero(self.maybe_near(pts))
        if len(rows) == 0:
            return d, grad
        k = min(self.candidates, len(self.triangles))
        near, face = self.tree.query(pts[rows], k=k,
                                     distance_upper_bound=self.band + self.max_face_edge)
        near, face = near.reshape(len(rows), k), face.reshape(len(rows), k)
        found = np.isfinite(near[:, 0])
        rows, near, face = rows[found], near[found], face[found]
        if len(rows) == 0:
            return d, grad
        # Fewer than k centroids within reach: repeat the nearest (same answer).
        face = np.where(np.isfinite(near), face, face[:, :1])
        tri = self.triangles[face.ravel()]
        p_rep = np.repeat(pts[rows], k, axis=0)
        q = closest_points_on_triangles(p_rep, tri[:, 0], tri[:, 1], tri[:, 2])
        dist = np.linalg.norm(p_rep - q, axis=1).reshape(len(rows), k)
        best = np.argmin(dist, axis=1)
        m = np.arange(len(rows))
        q, dist = q[m * k + best], dist[m, best]
        offset = pts[rows] - q
        n_face = self.normals[face[m, best]]
        unit = np.where(dist[:, None] > 1e-12, offset / np.maximum(dist, 1e-12)[:, None],
                        n_face)
        sign = (np.where(_dot(offset, n_face) < 0, -1.0, 1.0) if self.signed
                else np.ones(len(rows)))
        near = dist < self.band
        d[rows[near]] = (sign * dist)[near]
        grad[rows[near]] = (sign[:, None] * unit)[near]
        return d, grad


def mesh_distance_field(mesh: trimesh.Trimesh, signed: bool = True,
                        band: float = DEFAULT_BAND,
                        max_face_edge: float = 0.008) -> MeshDistanceField:
    """Build the distance field of a mesh.

    Args:
        mesh: the object surface (world frame).
        signed: negative inside, by the closest face's normal (an object's mesh, even
            one with small seams); False: unsigned (an open surface such as a view's).
        band: distance up to which the field is computed (m).
        max_face_edge: faces are subdivided to edges no longer than this (m), so that
            the nearest centroids find the closest face.
    """
    if len(mesh.faces) == 0:
        raise ValueError("mesh_distance_field: the mesh has no faces")
    normals = np.asarray(mesh.face_normals, dtype=float)
    vertices, faces, index = trimesh.remesh.subdivide_to_size(
        mesh.vertices, mesh.faces, max_edge=max_face_edge, return_index=True)
    triangles = np.asarray(vertices, float)[faces]
    centroids = triangles.mean(axis=1)
    reach = band + max_face_edge  # a point within band has a centroid this close
    size = VOXEL_SIZE
    voxels, origin = _near_voxels(centroids, reach, size)
    return MeshDistanceField(triangles, normals[index], cKDTree(centroids), signed,
                             float(band), float(max_face_edge), voxels, origin, size)


def _near_voxels(centroids: np.ndarray, reach: float,
                 size: float) -> tuple[np.ndarray, np.ndarray]:
    """Voxels of ``size`` that may hold a point within ``reach`` of a centroid: those whose
    centre lies within reach + size sqrt(3) of the centre of a voxel holding one (the
    triangle inequality, across both voxels). Returns (mask, origin (3,))."""
    from scipy.ndimage import distance_transform_edt

    margin = reach + size * np.sqrt(3)
    origin = centroids.min(axis=0) - margin - size
    idx = np.floor((centroids - origin) / size).astype(np.int64)
    shape = idx.max(axis=0) + int(np.ceil(margin / size)) + 2
    empty = np.ones(shape, dtype=bool)
    empty[idx[:, 0], idx[:, 1], idx[:, 2]] = False
    return distance_transform_edt(empty) * size <= margin, origin


#: Distance fields of the last few meshes: a worker meets one object's hypotheses together,
#: and a long batch must not keep every object's field.
_DISTANCE_CACHE = BoundedCache(size=4)


def object_distance(mesh: trimesh.Trimesh, signed: bool = True) -> MeshDistanceField:
    """The distance field of a mesh (unsigned for an open surface), built once per mesh
    (the last few are kept, keyed by the mesh's vertices and faces). A signed field is that
    of the object's contact solid (``objects.shell.contact_solid``: an open mesh's sheet),
    so it reads the distance the plant's contact sees."""
    key = (array_digest(mesh.vertices, mesh.faces), signed)
    return _DISTANCE_CACHE.get(
        key, lambda: mesh_distance_field(contact_solid(mesh) if signed else mesh, signed))


def delaunay_surface(points: np.ndarray,
                     max_edge: float | str = DEFAULT_MAX_EDGE) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (N, 3), triangles (F, 3)) of the filtered Delaunay surface of the points as
    a cloud port holds them (voids filled: the outer surface), which the obstruction test
    checks."""
    cx = filtered_delaunay(port_points(points), max_edge)
    return cx.points, cx.boundary_triangles()


def view_surface(points: np.ndarray,
                 max_edge: float | str = DEFAULT_MAX_EDGE) -> trimesh.Trimesh:
    """:func:`delaunay_surface` as a mesh, unprocessed: all a robot has of an object it sees
    from one side (open, so its distance field is unsigned)."""
    vertices, triangles = delaunay_surface(points, max_edge)
    return trimesh.Trimesh(vertices, triangles, process=False)


def cloud_surface_mesh(points: np.ndarray,
                       max_edge: float | str = DEFAULT_MAX_EDGE) -> trimesh.Trimesh:
    """The mesh a cloud without one is simulated against: its filtered Delaunay surface,
    merged and with consistent normals."""
    cx = filtered_delaunay(points, max_edge)
    mesh = trimesh.Trimesh(cx.points, cx.boundary_triangles(), process=True)
    mesh.fix_normals()
    return mesh


def potential_field(points: np.ndarray, object_mesh: trimesh.Trimesh, surface: str = "object",
                    max_edge: float | str = DEFAULT_MAX_EDGE) -> MeshDistanceField:
    """The distance field the controller's collision potential reads.

    Args:
        points: (N, 3) the cloud. object_mesh: the true object.
        surface: ``"object"``, the true mesh's (signed) field; ``"view"``, that of the
            cloud's own surface (unsigned; see GraspConfig.potential_surface).
        max_edge: the complex's scale for the view surface.
    """
    if surface == "view":
        return object_distance(view_surface(points, max_edge), signed=False)
    if surface != "object":
        raise ValueError(f"potential surface must be 'object' or 'view', got {surface!r}")
    return object_distance(object_mesh)
