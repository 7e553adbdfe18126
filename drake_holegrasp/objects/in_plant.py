"""Objects as bodies of a MultibodyPlant: rigid-hydroelastic meshes that keep their holes.

A rigid-hydroelastic ``Mesh`` is used as it is, so a handle's hole stays a
hole in contact (compliant meshes, point contact and the rigid-rigid fallback
would all use the convex hull); an open mesh collides as its closed sheet
(``objects.shell``), since contact takes a surface's side from its normals.
The hand's geometry is compliant, so every hand-object pair is a
rigid-compliant hydroelastic pair.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    Mesh,
    ProximityProperties,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import RotationalInertia, SpatialInertia

from .cache import array_digest, cache_dir, write_atomically
from .mass import DEFAULT_DENSITY, mass_properties
from .shell import contact_solid


def obj_text(mesh: trimesh.Trimesh) -> str:
    """A mesh as OBJ text with vertex normals (needed by the renderers)."""
    v, f, n = mesh.vertices, mesh.faces, mesh.vertex_normals
    lines = [f"v {a:.7f} {b:.7f} {c:.7f}" for a, b, c in v]
    lines += [f"vn {a:.6f} {b:.6f} {c:.6f}" for a, b, c in n]
    lines += [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in (f + 1)]
    return "\n".join(lines) + "\n"


def write_obj(mesh: trimesh.Trimesh, path: Path | None = None) -> Path:
    """Write a mesh as OBJ with vertex normals, atomically.

    Without ``path``, the file goes to the per-user mesh cache (``cache_dir("meshes")``)
    under a name derived from the mesh's content, so the same mesh is written once; any
    number of processes may write the same entry at once (see :mod:`.cache`).
    """
    if path is None:
        path = cache_dir("meshes") / f"{array_digest(mesh.vertices, mesh.faces)}.obj"
        if path.exists():
            return path
    return write_atomically(Path(path), obj_text(mesh))


def mesh_spatial_inertia(mesh: trimesh.Trimesh, density: float) -> SpatialInertia:
    """Mass, centre of mass and inertia of a mesh of uniform density, closed or open
    (the rule for open meshes: objects.mass.mass_properties)."""
    props = mass_properties(mesh, density)
    i = props.inertia
    return SpatialInertia.MakeFromCentralInertia(
        props.mass, props.centre,
        RotationalInertia(i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]))


def rigid_proximity(mu: float = 0.6) -> ProximityProperties:
    """Proximity properties of a rigid hydroelastic object with Coulomb friction ``mu``."""
    props = ProximityProperties()
    AddRigidHydroelasticProperties(props)
    AddContactMaterial(dissipation=3.0, friction=CoulombFriction(mu, mu), properties=props)
    return props


def add_mesh_object(
    plant: MultibodyPlant,
    mesh: trimesh.Trimesh,
    *,
    name: str = "object",
    pose: RigidTransform | None = None,
    welded: bool = True,
    density: float = DEFAULT_DENSITY,
    mu: float = 0.6,
    rgba=(0.85, 0.55, 0.25, 1.0),
):
    """Add a mesh as a rigid-hydroelastic body (an open mesh collides as its sheet,
    ``objects.shell.contact_solid``; it is drawn as it is).

    Args:
        plant: the (unfinalised) plant.
        mesh: the object's mesh in the object frame (m).
        name: model instance and body name.
        pose: X_WO; for a welded object its fixed pose, else the default free pose.
        welded: weld to the world (the paper's setting) or leave it free.
        density: kg/m^3 for the mass and inertia of a free object.
        mu: Coulomb friction coefficient.

    Returns:
        The body.
    """
    pose = pose or RigidTransform()
    path = write_obj(mesh)
    solid = contact_solid(mesh)
    solid_path = path if solid is mesh else write_obj(solid)
    instance = plant.AddModelInstance(name)
    inertia = mesh_spatial_inertia(mesh, density)
    body = plant.AddRigidBody(name, instance, inertia)
    plant.RegisterCollisionGeometry(body, RigidTransform(), Mesh(str(solid_path)),
                                    f"{name}_collision", rigid_proximity(mu))
    plant.RegisterVisualGeometry(body, RigidTransform(), Mesh(str(path)), f"{name}_visual",
                                 np.asarray(rgba, dtype=float))
    if welded:
        plant.WeldFrames(plant.world_frame(), body.body_frame(), pose)
    else:
        plant.SetDefaultFloatingBaseBodyPose(body, pose)
    return body


def add_floor(plant: MultibodyPlant, height: float = 0.0, *, size: float = 2.0,
              modulus: float = 1e7, mu: float = 0.6):
    """A compliant-hydroelastic floor slab whose top surface is at ``height``."""
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(resolution_hint=0.1, hydroelastic_modulus=modulus,
                                       properties=props)
    AddContactMaterial(dissipation=3.0, friction=CoulombFriction(mu, mu), properties=props)
    thickness = 0.1
    X = RigidTransform([0.0, 0.0, height - thickness / 2])
    plant.RegisterCollisionGeometry(plant.world_body(), X, Box(size, size, thickness), "floor",
                                    props)
    plant.RegisterVisualGeometry(plant.world_body(), X, Box(size, size, thickness), "floor",
                                 np.array([0.8, 0.8, 0.8, 1.0]))
