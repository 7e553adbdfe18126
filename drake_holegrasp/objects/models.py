"""Object models as Drake users keep them: SDFormat and URDF files, read with Drake's
Parser. The object is the union of the model's collision geometry in the model frame
(meshes, and boxes, cylinders, spheres, capsules and ellipsoids made into meshes), with
the model's mass when it gives one."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..errors import InputFileError, first_line

log = logging.getLogger(__name__)

MODEL_SUFFIXES = (".sdf", ".urdf")


@dataclass
class ObjectModel:
    """A model file's collision geometry as one mesh (model frame, file units).

    Attributes:
        mesh: the collision geometry's union (concatenated, not merged).
        mass: the model's total mass (kg), or None if its links give none.
        geometries: how many collision geometries went into it.
    """

    mesh: trimesh.Trimesh
    mass: float | None
    geometries: int


def load_object_model(path: str | Path, package_paths: list[str] | tuple = (),
                      strict_paths: bool = False) -> ObjectModel:
    """Read an ``.sdf`` or ``.urdf`` model's collision geometry with Drake's Parser.

    ``package://`` URIs resolve through a ``package.xml`` in the file's folder or one of
    its parents, and through ``package_paths`` (folders holding packages). A mesh outside
    the model's folder (its package's, if it has one) and ``package_paths`` is read with a
    warning, or refused with ``strict_paths``.

    Raises:
        InputFileError: unreadable model, unresolved package, no usable collision
            geometry, or (``strict_paths``) a mesh outside the model's folders.
    """
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    if not Path(path).is_file():
        raise InputFileError(f"{path}: no such model file")
    # Absolute, so that a package.xml beside a relative model has a folder Drake can map.
    path = Path(path).resolve()
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    parser = Parser(plant)
    roots = [_add_packages(parser, path, package_paths), *map(Path, package_paths)]
    try:
        instances = parser.AddModels(str(path))
    except Exception as exc:  # noqa: BLE001  (Drake's parse errors are bad input here)
        raise InputFileError(f"{path}: Drake could not read the model: "
                             f"{first_line(exc)} (for package:// paths, pass "
                             "--package-path FOLDER)") from None
    plant.Finalize()
    context = plant.CreateDefaultContext()
    inspector = scene_graph.model_inspector()
    parts, mass, masses_given = [], 0.0, False
    for instance in instances:
        for index in plant.GetBodyIndices(instance):
            body = plant.get_body(index)
            X_MB = body.EvalPoseInWorld(context)
            for gid in plant.GetCollisionGeometriesForBody(body):
                part = _shape_mesh(inspector.GetShape(gid), path, roots, strict_paths)
                if part is not None:
                    X_MG = X_MB.multiply(inspector.GetPoseInFrame(gid))
                    part.apply_transform(X_MG.GetAsMatrix4())
                    parts.append(part)
            m = body.default_mass()
            if np.isfinite(m) and m > 0 and body.name() != "world":
                mass += m
                masses_given = True
    if not parts:
        raise InputFileError(f"{path}: the model has no collision geometry made of meshes, "
                             "boxes, cylinders, spheres, capsules or ellipsoids")
    mesh = trimesh.util.concatenate(parts)
    return ObjectModel(mesh, mass if masses_given else None, len(parts))


def _add_packages(parser, path: Path, package_paths) -> Path:
    """Map the model's package and ``package_paths``; returns the model's own root folder
    (its package's, or the folder it is in)."""
    package_map = parser.package_map()
    root = path.parent
    for folder in [path.parent, *path.parents]:
        if (folder / "package.xml").is_file():
            package_map.AddPackageXml(str(folder / "package.xml"))
            root = folder
            break
    for folder in package_paths:
        if not Path(folder).is_dir():
            raise InputFileError(f"--package-path {folder}: no such folder")
        package_map.PopulateFromFolder(str(folder))
    return root


def _shape_mesh(shape, model_path: Path, roots=(), strict_paths: bool = False
                ) -> trimesh.Trimesh | None:
    """A collision shape as a mesh in its geometry frame (None for half-spaces)."""
    from pydrake.geometry import Box, Capsule, Convex, Cylinder, Ellipsoid, Mesh, Sphere

    if isinstance(shape, (Mesh, Convex)):
        source = shape.source()
        if not source.is_path():
            raise InputFileError(f"{model_path}: an in-memory mesh cannot be read back")
        _check_inside(Path(source.path()).resolve(), model_path, roots, strict_paths)
        try:
            mesh = trimesh.load(str(source.path()), force="mesh")
        except Exception as exc:  # noqa: BLE001
            raise InputFileError(f"{model_path}: its mesh {source.path()} could not be read "
                                 f"({exc})") from None
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            raise InputFileError(f"{model_path}: its mesh {source.path()} has no triangles")
        mesh.apply_scale(np.asarray(shape.scale3()))
        return mesh.convex_hull if isinstance(shape, Convex) else mesh
    if isinstance(shape, Box):
        return trimesh.creation.box(extents=[shape.width(), shape.depth(), shape.height()])
    if isinstance(shape, Cylinder):
        return trimesh.creation.cylinder(radius=shape.radius(), height=shape.length(),
                                         sections=48)
    if isinstance(shape, Sphere):
        return trimesh.creation.icosphere(subdivisions=3, radius=shape.radius())
    if isinstance(shape, Capsule):
        return trimesh.creation.capsule(height=shape.length(), radius=shape.radius())
    if isinstance(shape, Ellipsoid):
        sphere = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
        sphere.apply_scale([shape.a(), shape.b(), shape.c()])
        return sphere
    return None


def _check_inside(mesh_path: Path, model_path: Path, roots, strict_paths: bool) -> None:
    if not roots or any(mesh_path.is_relative_to(Path(r).resolve()) for r in roots):
        return
    message = (f"{model_path}: its mesh {mesh_path} lies outside the model's folder "
               f"{Path(roots[0]).resolve()} and its --package-path folders")
    if strict_paths:
        raise InputFileError(message + " (refused by --strict-paths)")
    log.warning("%s; read anyway (--strict-paths refuses such models)", message)


