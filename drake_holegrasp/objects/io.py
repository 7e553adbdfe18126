"""Reading point clouds and meshes from files, and resolving command inputs.

Point clouds: ``.npy`` (N x 3), ``.ply`` without faces, ``.xyz`` / ``.txt``
(whitespace or comma separated, first three columns). Meshes: ``.obj``,
``.stl``, ``.ply`` with faces (sampled). Anything else is an error that says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..topology.errors import InputFileError
from .sampling import sample_surface
from .shapes import BUILTIN_OBJECTS, make_object
from .third_party import THIRD_PARTY_OBJECTS, load_third_party

POINT_CLOUD_SUFFIXES = (".npy", ".xyz", ".txt", ".ply")
MESH_SUFFIXES = (".obj", ".stl", ".ply", ".off", ".glb")


def _check_file(path: Path) -> None:
    if not path.exists():
        raise InputFileError(f"{path}: no such file")
    if not path.is_file():
        raise InputFileError(f"{path}: not a file")


def load_point_cloud(path) -> np.ndarray:
    """Read an N x 3 point cloud from ``.npy``, ``.xyz``/``.txt`` or face-less ``.ply``.

    Raises:
        InputFileError: missing, unreadable, wrong shape, or unknown type.
    """
    path = Path(path)
    _check_file(path)
    suffix = path.suffix.lower()
    try:
        if suffix == ".npy":
            arr = np.load(path, allow_pickle=False)
        elif suffix in (".xyz", ".txt"):
            text = path.read_text().replace(",", " ")
            rows = [ln.split() for ln in text.splitlines() if ln.strip() and ln[0] != "#"]
            arr = np.array([[float(v) for v in r[:3]] for r in rows], dtype=float)
            if arr.size == 0:
                arr = np.zeros((0, 3))
        elif suffix == ".ply":
            geom = trimesh.load(path, process=False)
            arr = np.asarray(geom.vertices, dtype=float)
        else:
            raise InputFileError(
                f"{path}: unknown point cloud type {suffix!r}; use one of "
                f"{', '.join(POINT_CLOUD_SUFFIXES)}"
            )
    except InputFileError:
        raise
    except Exception as exc:  # noqa: BLE001 - any reader failure is a bad file
        raise InputFileError(f"{path}: could not read as a point cloud ({exc})") from None
    if arr.ndim != 2 or arr.shape[1] < 3:
        raise InputFileError(f"{path}: expected N rows of x y z, got an array of shape {arr.shape}")
    return np.ascontiguousarray(arr[:, :3], dtype=np.float64)


def load_mesh(path) -> trimesh.Trimesh:
    """Read a triangle mesh (``.obj``, ``.stl``, ``.ply``, ``.off``, ``.glb``).

    Raises:
        InputFileError: missing, unreadable, no faces, or unknown type.
    """
    path = Path(path)
    _check_file(path)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise InputFileError(
            f"{path}: unknown mesh type {path.suffix!r}; use one of {', '.join(MESH_SUFFIXES)}"
        )
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as exc:  # noqa: BLE001
        raise InputFileError(f"{path}: could not read as a mesh ({exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputFileError(f"{path}: the file has no triangles")
    return mesh


def _ply_has_faces(path: Path) -> bool:
    try:
        with path.open("rb") as fh:
            header = fh.read(4096).split(b"end_header")[0].decode("ascii", "replace")
    except OSError as exc:
        raise InputFileError(f"{path}: could not read ({exc})") from None
    for line in header.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[0] == "element" and parts[1] == "face":
            return int(parts[2]) > 0
    return False


@dataclass
class ResolvedInput:
    """What an INPUT argument turned into.

    Attributes:
        points: (N, 3) the point cloud the pipeline runs on.
        mesh: the source mesh, if the input was a mesh or a built-in object.
        kind: "builtin", "third-party", "mesh" or "points".
        name: the object name or file path.
    """

    points: np.ndarray
    mesh: trimesh.Trimesh | None
    kind: str
    name: str


def resolve_input(
    spec: str, num_points: int = 2100, noise: float = 0.0, seed: int = 0, scale: float = 1.0
) -> ResolvedInput:
    """Turn a command-line INPUT into a point cloud.

    Args:
        spec: a built-in object name, a mesh file, or a point cloud file.
        num_points, noise, seed: sampling of meshes and built-in objects.
        scale: scale factor applied to built-in objects.
    """
    if spec in BUILTIN_OBJECTS:
        mesh = make_object(spec, scale)
        return ResolvedInput(sample_surface(mesh, num_points, noise, seed), mesh, "builtin", spec)
    if spec in THIRD_PARTY_OBJECTS:
        mesh = load_third_party(spec)
        return ResolvedInput(sample_surface(mesh, num_points, noise, seed), mesh, "third-party",
                             spec)
    path = Path(spec)
    suffix = path.suffix.lower()
    if not path.exists():
        raise InputFileError(
            f"{spec}: no such file, and not a built-in object "
            f"({', '.join(sorted(BUILTIN_OBJECTS))}) or a third-party one "
            f"({', '.join(sorted(THIRD_PARTY_OBJECTS))})"
        )
    if suffix in (".npy", ".xyz", ".txt") or (suffix == ".ply" and not _ply_has_faces(path)):
        return ResolvedInput(load_point_cloud(path), None, "points", spec)
    if suffix in MESH_SUFFIXES:
        mesh = load_mesh(path)
        return ResolvedInput(sample_surface(mesh, num_points, noise, seed), mesh, "mesh", spec)
    raise InputFileError(
        f"{spec}: unknown file type {suffix!r}; point clouds: .npy .xyz .txt .ply, "
        "meshes: .obj .stl .ply .off .glb"
    )
