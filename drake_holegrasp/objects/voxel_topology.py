"""How many holes a mesh has, and how many a finger passes through: an independent oracle.

The loop extractor answers from a sampled cloud; this answers from the mesh itself, by other
means (a voxel solid and gudhi's cubical homology), so the two can be checked against each
other. A finger of radius r threads a hole exactly when its centre line can go round the
solid's bar at distance r, i.e. when the hole is a loop of the solid dilated by r (the
dilation closes every gap narrower than the finger, and a gap narrower than the finger that
closes a C into a ring does make a cage for it). So:

* ``genus``: b1 of the voxel solid (every hole, however small);
* ``finger_holes``: b1 of the voxel solid dilated by the finger's radius.

The Betti numbers of a union of closed voxels come without a matrix reduction: b0 is its
26-connected components, b2 the 6-connected components of its complement less the outside
(Alexander duality), and b1 = b0 + b2 - chi from the Euler characteristic of its cubical
complex (the tests check it against gudhi's cubical homology).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage


@dataclass(frozen=True)
class VoxelHoles:
    """The oracle's answer for one mesh.

    Attributes:
        genus: b1 of the voxel solid.
        finger_holes: b1 of the solid dilated by ``radius``: holes a finger of that radius
            passes through.
        components: b0 of the voxel solid.
        radius: the finger radius used (m).
        pitch: the voxel size (m).
    """

    genus: int
    finger_holes: int
    components: int
    radius: float
    pitch: float

    def to_json(self) -> dict:
        return {"genus": self.genus, "finger_holes": self.finger_holes,
                "components": self.components, "radius": self.radius, "pitch": self.pitch}


def voxel_solid(mesh, pitch: float, pad: int = 2) -> np.ndarray:
    """(X, Y, Z) bool occupancy of the mesh's surface voxels and what they enclose, padded."""
    grid = mesh.voxelized(float(pitch)).fill()
    return np.pad(grid.matrix.astype(bool), int(pad))


def _cells(solid: np.ndarray, axes: tuple[int, ...]) -> int:
    """How many cells of the union's cubical complex are spanned along ``axes`` (a vertex:
    none; an edge: one; a face: two): those next to at least one occupied voxel."""
    occ = np.pad(solid, 1)
    for axis in range(3):
        if axis not in axes:  # a cell off this axis' grid line touches both neighbours
            lo = [slice(None)] * 3
            hi = [slice(None)] * 3
            lo[axis], hi[axis] = slice(None, -1), slice(1, None)
            occ = occ[tuple(lo)] | occ[tuple(hi)]
        else:
            occ = occ[tuple(slice(1, -1) if a == axis else slice(None) for a in range(3))]
    return int(occ.sum())


def cubical_betti(solid: np.ndarray) -> tuple[int, int, int]:
    """(b0, b1, b2) over Z2 of the union of a 3-D array's occupied (True) closed voxels."""
    solid = np.asarray(solid, dtype=bool)
    chi = (_cells(solid, ()) - sum(_cells(solid, (a,)) for a in range(3))
           + sum(_cells(solid, tuple(a for a in range(3) if a != b)) for b in range(3))
           - int(solid.sum()))
    b0 = ndimage.label(solid, structure=np.ones((3, 3, 3)))[1]
    b2 = ndimage.label(~np.pad(solid, 1))[1] - 1
    return int(b0), int(b0 + b2 - chi), int(b2)


def dilate(solid: np.ndarray, radius_voxels: float) -> np.ndarray:
    """The solid dilated by a ball: every voxel whose centre is within the radius of it."""
    return ndimage.distance_transform_edt(~solid) <= radius_voxels


def voxel_holes(mesh, radius: float = 0.009, voxels_across: int = 128,
                max_voxels_across: int = 256) -> VoxelHoles:
    """Holes of a mesh, and how many of them a finger of ``radius`` passes through.

    Args:
        mesh: a trimesh.Trimesh (open meshes too: their surface voxels are the solid).
        radius: the finger's radius (m); the Barrett finger is 18 mm thick.
        voxels_across: voxels across the largest extent, at least; finer still when that
            leaves fewer than 2 voxels in the finger's radius, up to ``max_voxels_across``.

    Returns:
        A :class:`VoxelHoles`.
    """
    extent = float(np.max(mesh.extents))
    pitch = min(extent / voxels_across, max(radius / 2, extent / max_voxels_across))
    solid = voxel_solid(mesh, pitch, pad=int(np.ceil(radius / pitch)) + 2)
    b0, b1, _ = cubical_betti(solid)
    finger = cubical_betti(dilate(solid, radius / pitch))[1]
    return VoxelHoles(int(b1), int(finger), int(b0), float(radius), float(pitch))
