"""Objects with holes that no one here made: meshes shipped by public robotics packages.

They are read from the installed packages (``pip install -e '.[objects]'``; the
tests and the ``real-objects`` experiment install them) and used as they come:
one uniform scale each, stated below, and the vertices that a texture seam
splits are welded back together. Nothing is reshaped, thickened or thinned.

The set (each entry of ``THIRD_PARTY_OBJECTS`` gives its file, scale and licence):

- ``mug_pybullet``: pybullet's ``objects/mug.obj``, x2.5 as the paper scales its mug.
- ``torus_pybullet``: pybullet's ``torus/torus_textured.obj``, x0.15 (22.5 cm across,
  a 7.4 cm tube).
- ``hoop_metaworld``: Meta-World's basketball hoop, at the benchmark's own size.
- ``peg_ring_metaworld``: Meta-World's assembly-task ring, at its own size.
- ``window_frame_metaworld``: Meta-World's window frame, at its own size.
- ``button_ring_metaworld``: Meta-World's coffee-machine button ring, x2.5.

pybullet's data is Bullet Physics' example data (zlib licence); Meta-World is MIT.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path

import trimesh

from ..errors import InputFileError, UnknownObjectError


@dataclass(frozen=True)
class ThirdPartyObject:
    """One third-party mesh: where it is installed, its scale, where it comes from."""

    name: str
    package: str  # the importable top-level package that ships the file
    path: str  # inside that package's folder
    scale: float
    source: str
    licence: str
    pip_name: str


THIRD_PARTY_OBJECTS: dict[str, ThirdPartyObject] = {
    o.name: o
    for o in (
        ThirdPartyObject("mug_pybullet", "pybullet_data", "objects/mug.obj", 2.5,
                         "Bullet Physics example data (pybullet_data)", "zlib", "pybullet"),
        ThirdPartyObject("torus_pybullet", "pybullet_data", "torus/torus_textured.obj", 0.15,
                         "Bullet Physics example data (pybullet_data)", "zlib", "pybullet"),
        ThirdPartyObject("hoop_metaworld", "metaworld",
                         "assets/objects/meshes/basketball/hoop.stl", 1.0,
                         "Meta-World benchmark, basketball task", "MIT", "metaworld"),
        ThirdPartyObject("peg_ring_metaworld", "metaworld",
                         "assets/objects/meshes/assembly_peg/assembly_peg_ring.stl", 1.0,
                         "Meta-World benchmark, assembly task", "MIT", "metaworld"),
        ThirdPartyObject("window_frame_metaworld", "metaworld",
                         "assets/objects/meshes/window/window_frame.stl", 1.0,
                         "Meta-World benchmark, window tasks", "MIT", "metaworld"),
        ThirdPartyObject("button_ring_metaworld", "metaworld",
                         "assets/objects/meshes/coffeemachine/buttonring.stl", 2.5,
                         "Meta-World benchmark, coffee-machine task", "MIT", "metaworld"),
    )
}


def third_party_path(obj: ThirdPartyObject) -> Path:
    """Where the object's file is installed (the package is located, not imported).

    Raises:
        InputFileError: the package is not installed, or does not ship the file.
    """
    spec = importlib.util.find_spec(obj.package)
    if spec is None or not spec.submodule_search_locations:
        raise InputFileError(
            f"{obj.name}: needs the {obj.pip_name!r} package, which is not installed; "
            f"install the object set with: pip install -e '.[objects]'")
    path = Path(list(spec.submodule_search_locations)[0]) / obj.path
    if not path.is_file():
        raise InputFileError(f"{obj.name}: {path} is missing from the installed "
                             f"{obj.pip_name!r} package")
    return path


def load_third_party(name: str) -> trimesh.Trimesh:
    """The named third-party mesh at its stated scale (metres).

    Raises:
        UnknownObjectError: for an unknown name (a KeyError), with the known ones.
        InputFileError: when its package is missing.
    """
    if name not in THIRD_PARTY_OBJECTS:
        raise UnknownObjectError(f"unknown third-party object {name!r}; known: "
                       f"{', '.join(sorted(THIRD_PARTY_OBJECTS))}")
    obj = THIRD_PARTY_OBJECTS[name]
    mesh = trimesh.load(third_party_path(obj), force="mesh", process=True)
    # Texture seams split vertices; weld them so the surface is one piece again.
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    mesh.apply_scale(obj.scale)
    return mesh
