"""Mass, centre of mass and inertia of an object mesh, closed or not (maths only).

A closed mesh (``is_volume``) is a solid of uniform density, integrated exactly from its
triangles. An open mesh, the common case among third-party models, is made solid by
voxels: every voxel its surface passes through at pitch ``h`` and every voxel that
surface encloses (trimesh's ``fill``), with ``h`` the largest extent / ``VOXELS_ACROSS``
but at least ``MIN_PITCH``. A cup modelled as a bare surface becomes a shell about one
voxel thick; a closed-but-leaky model becomes the solid it encloses. Either way the
mass follows the geometry, not a stand-in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

VOXELS_ACROSS = 64
MIN_PITCH = 0.002  # m
#: The density of an object whose mass nothing gives, in kg per cubic metre (a light plastic).
DEFAULT_DENSITY = 600.0


@dataclass(frozen=True)
class MassProperties:
    """Attributes:
        mass: kg.
        centre: (3,) centre of mass (m), in the mesh frame.
        inertia: (3, 3) about the centre of mass (kg m^2).
        rule: "closed mesh" or "voxel solid, pitch H mm".
        volume: m^3.
    """

    mass: float
    centre: np.ndarray
    inertia: np.ndarray
    rule: str
    volume: float


def voxel_pitch(mesh: trimesh.Trimesh) -> float:
    """The voxel solid's pitch (m): the largest extent / ``VOXELS_ACROSS``, at least
    ``MIN_PITCH`` (the open mesh's shell is about this thick)."""
    return max(float(np.max(mesh.extents)) / VOXELS_ACROSS, MIN_PITCH)


def mass_properties(mesh: trimesh.Trimesh, density: float) -> MassProperties:
    """The mass properties of ``mesh`` at ``density`` (kg/m^3); see the module's rule."""
    if mesh.is_volume:
        m = mesh.copy()
        m.density = density
        return MassProperties(float(m.mass), np.asarray(m.center_mass, float),
                              np.asarray(m.moment_inertia, float), "closed mesh",
                              float(m.volume))
    pitch = voxel_pitch(mesh)
    grid = mesh.voxelized(pitch).fill()
    centres = np.asarray(grid.points, float)  # (n, 3) filled voxel centres
    return voxel_mass_properties(centres, pitch, density)


def voxel_mass_properties(centres: np.ndarray, pitch: float, density: float) -> MassProperties:
    """Mass properties of a union of cubes.

    Args:
        centres: (n, 3) cube centres (m), n >= 1.
        pitch: cube edge (m).
        density: kg/m^3.
    """
    centres = np.asarray(centres, float)
    if len(centres) == 0:
        raise ValueError("the mesh encloses no volume at all (no voxel)")
    cube_mass = density * pitch ** 3
    mass = cube_mass * len(centres)
    com = centres.mean(axis=0)
    r = centres - com
    # Point masses (parallel axis) plus each cube's own inertia, m a^2 / 6 about any axis.
    inertia = cube_mass * (np.eye(3) * np.sum(r * r) - r.T @ r)
    inertia += np.eye(3) * len(centres) * cube_mass * pitch ** 2 / 6.0
    return MassProperties(float(mass), com, inertia,
                          f"voxel solid, pitch {pitch * 1e3:.1f} mm", len(centres) * pitch ** 3)
