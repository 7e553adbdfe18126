"""Object models as Drake users keep them: SDFormat and URDF files, read with Drake's
Parser. The object is the union of the model's collision geometry in the model frame
(meshes, and boxes, cylinders, spheres, capsules and ellipsoids made into meshes), with
the model's mass when it gives one."""

from __future__ import annotations

import logging
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..errors import InputFileError, first_line

log = logging.getLogger(__name__)

MODEL_SUFFIXES = (".sdf", ".urdf")
#: Deeper ``<include>`` chains than this are refused (Drake has no limit of its own and a
#: file that includes itself crashes the parser).
MAX_INCLUDE_DEPTH = 16
#: ``--package-path`` folders are searched for ``package.xml`` files up to this many
#: folders; a larger tree (``/``, a home folder) is refused instead of crawled.
MAX_PACKAGE_FOLDERS = 10_000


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
    check_includes(path, parser.package_map())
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
        for xml in _package_files(Path(folder)):
            try:
                package_map.AddPackageXml(str(xml))
            except Exception as exc:  # noqa: BLE001  (a bad or repeated package.xml)
                log.warning("--package-path %s: %s not used: %s", folder, xml,
                            first_line(exc))
    return root


def _package_files(folder: Path) -> list[Path]:
    """The ``package.xml`` files under ``folder``, as Drake's ``PopulateFromFolder`` finds
    them but without following links or hidden folders, refusing a tree too large to be a
    folder of packages."""
    found, seen = [], 0
    for here, subfolders, files in os.walk(folder, followlinks=False):
        seen += 1
        if seen > MAX_PACKAGE_FOLDERS:
            raise InputFileError(f"--package-path {folder}: over {MAX_PACKAGE_FOLDERS} "
                                 "folders to search for package.xml; pass the folder that "
                                 "holds the model's packages, not a whole disk or home")
        if "package.xml" in files:
            found.append(Path(here) / "package.xml")
        subfolders[:] = sorted(d for d in subfolders if not d.startswith("."))
    return found


def check_includes(path: Path, package_map, chain: tuple[Path, ...] = ()) -> None:
    """Follow an SDFormat model's ``<include>`` URIs before Drake parses it, and refuse a
    file that includes itself (directly or through others) or a chain deeper than
    ``MAX_INCLUDE_DEPTH``; Drake would recurse until it crashes. URIs that do not resolve
    are left to Drake's parser to report.

    Raises:
        InputFileError: naming the chain of files.
    """
    real = Path(os.path.realpath(path))
    names = " -> ".join(p.name for p in (*chain, real))
    if real in chain:
        raise InputFileError(f"{chain[0]}: the model includes itself ({names}); remove the "
                             "<include> that closes the circle")
    if len(chain) >= MAX_INCLUDE_DEPTH:
        raise InputFileError(f"{chain[0]}: <include> nested over {MAX_INCLUDE_DEPTH} deep "
                             f"({names})")
    if real.suffix.lower() != ".sdf" or not real.is_file():
        return
    try:
        root = ET.parse(real).getroot()
    except (ET.ParseError, OSError) as exc:
        raise InputFileError(f"{real}: not a readable SDFormat (XML) file: {exc}") from None
    for include in root.iter("include"):
        uri = (include.findtext("uri") or "").strip()
        target = _include_target(uri, package_map)
        if target is not None:
            check_includes(target, package_map, (*chain, real))


def _include_target(uri: str, package_map) -> Path | None:
    """The model file an ``<include><uri>`` names, as SDFormat finds it (a folder means its
    model.config's ``<sdf>`` file, else model.sdf); None if it cannot be resolved here."""
    if "://" in uri:
        try:
            target = Path(package_map.ResolveUrl(uri))
        except Exception:  # noqa: BLE001  (unresolved: Drake's parser says so)
            return None
    elif uri.startswith("/"):
        target = Path(uri)
    else:  # Drake does not resolve a relative URI; its parser says so
        return None
    if target.is_dir():
        config = target / "model.config"
        if config.is_file():
            try:
                sdf = ET.parse(config).getroot().findtext("sdf")
            except (ET.ParseError, OSError):
                sdf = None
            if sdf:
                return target / sdf.strip()
        return target / "model.sdf"
    return target if target.exists() else None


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


