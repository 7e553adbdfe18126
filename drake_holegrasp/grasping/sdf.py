"""A signed-distance grid of a watertight mesh, with exact trilinear gradients.

The collision potential needs the distance from points on the hand to the
object's real (non-convex) surface, thousands of times per grasp. The grid is
built once per mesh: dense surface samples in a KD-tree give the unsigned
distance, the nearest sample's normal gives the sign. Queries interpolate
trilinearly; the gradient is that of the interpolant, so finite differences
of the potential agree with its Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import cKDTree


@dataclass(frozen=True)
class SignedDistanceGrid:
    """Signed distance (negative inside) sampled on a regular grid.

    Attributes:
        origin: (3,) position of grid node (0, 0, 0).
        spacing: node spacing (m).
        values: (nx, ny, nz) signed distances at the nodes.
        outside_value: value returned outside the grid (far from the object).
    """

    origin: np.ndarray
    spacing: float
    values: np.ndarray
    outside_value: float

    def evaluate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance and gradient at points.

        Args:
            points: (n, 3).

        Returns:
            (d (n,), grad (n, 3)); outside the grid d = outside_value, grad = 0.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        u = (pts - self.origin) / self.spacing
        shape = np.array(self.values.shape)
        inside = np.all((u >= 0) & (u <= shape - 1), axis=1)
        d = np.full(len(pts), self.outside_value)
        g = np.zeros((len(pts), 3))
        if not inside.any():
            return d, g
        ui = u[inside]
        i0 = np.minimum(np.floor(ui).astype(int), shape - 2)
        f = ui - i0
        v = self.values
        c = np.empty((len(ui), 2, 2, 2))
        for a in (0, 1):
            for b in (0, 1):
                for e in (0, 1):
                    c[:, a, b, e] = v[i0[:, 0] + a, i0[:, 1] + b, i0[:, 2] + e]
        fx, fy, fz = f[:, 0:1, None], f[:, 1], f[:, 2]
        cx = c[:, 0] * (1 - fx) + c[:, 1] * fx  # (n, 2, 2) over (y, z)
        dcx = c[:, 1] - c[:, 0]
        cxy = cx[:, 0] * (1 - fy[:, None]) + cx[:, 1] * fy[:, None]  # (n, 2) over z
        dval = cxy[:, 0] * (1 - fz) + cxy[:, 1] * fz
        ddx_y = dcx[:, 0] * (1 - fy[:, None]) + dcx[:, 1] * fy[:, None]
        ddx = ddx_y[:, 0] * (1 - fz) + ddx_y[:, 1] * fz
        ddy_z = cx[:, 1] - cx[:, 0]
        ddy = ddy_z[:, 0] * (1 - fz) + ddy_z[:, 1] * fz
        ddz = cxy[:, 1] - cxy[:, 0]
        d[inside] = dval
        g[inside] = np.stack([ddx, ddy, ddz], axis=1) / self.spacing
        return d, g


def signed_distance_grid(
    mesh: trimesh.Trimesh,
    margin: float = 0.04,
    max_cells: int = 96,
    samples: int = 200_000,
    band: float = 0.025,
    seed: int = 0,
) -> SignedDistanceGrid:
    """Build the signed-distance grid of a watertight mesh.

    Distances are exact (to the sample spacing) within ``band`` of the surface
    and clamped to +band beyond it: the collision potential only needs the
    first centimetre. A node more than ``band`` inside a thick solid also reads
    +band, which the hand never reaches in contact simulation.

    Args:
        mesh: the object surface (object frame).
        margin: how far beyond the bounding box the grid reaches (m).
        max_cells: nodes along the longest side.
        samples: surface samples for the distance look-up (accuracy ~ their spacing).
        band: distance up to which values are computed (m).
        seed: sampling seed.
    """
    lo = mesh.bounds[0] - margin
    hi = mesh.bounds[1] + margin
    spacing = float((hi - lo).max() / (max_cells - 1))
    n = np.ceil((hi - lo) / spacing).astype(int) + 1
    axes = [lo[k] + spacing * np.arange(n[k]) for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    pts, face = trimesh.sample.sample_surface(mesh, samples, seed=seed)
    normals = mesh.face_normals[face]
    dist, idx = cKDTree(pts).query(grid, workers=1, distance_upper_bound=band)
    near = np.isfinite(dist)
    values = np.full(len(grid), band)
    sign = np.sign(np.einsum("ij,ij->i", grid[near] - pts[idx[near]], normals[idx[near]]))
    sign[sign == 0] = 1.0
    values[near] = sign * dist[near]
    return SignedDistanceGrid(origin=lo, spacing=spacing, values=values.reshape(n),
                              outside_value=float(band))
