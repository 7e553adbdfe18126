"""Reading point clouds and meshes from files, and resolving command inputs.

Point clouds: ``.npy`` (N x 3), ``.ply`` without faces, ``.xyz`` / ``.txt``
(whitespace or comma separated, first three columns), PCL ``.pcd``. Meshes: ``.obj``,
``.stl``, ``.ply`` with faces (sampled). Anything else is an error that says so. Every
file input can be given in m, cm or mm and scaled; the result is in metres.
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..errors import InputFileError, ObjectError
from .models import MODEL_SUFFIXES, load_object_model
from .object_pose import FILE_POSE, POSE_FILE, ObjectPose, object_pose
from .sampling import DEFAULT_FINGER_THICKNESS, DENSE_POINTS_CAP, sample_mesh
from .sensor import finite_points, load_pcd, subsample, voxel_downsample
from .shapes import BUILTIN_OBJECTS, make_object
from .third_party import THIRD_PARTY_OBJECTS, load_third_party

log = logging.getLogger(__name__)

POINT_CLOUD_SUFFIXES = (".npy", ".xyz", ".txt", ".ply", ".pcd")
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
    if arr.dtype.kind not in "fiu":
        raise InputFileError(f"{path}: expected real numbers (x y z), got an array of "
                             f"{arr.dtype} values")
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
        raw = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # noqa: BLE001
        raise InputFileError(f"{path}: could not read as a mesh ({exc})") from None
    if not isinstance(raw, trimesh.Trimesh) or len(raw.faces) == 0:
        raise InputFileError(f"{path}: the file has no triangles")
    bad = int((~np.isfinite(raw.vertices).all(axis=1)).sum())
    if bad:
        used = int((~np.isfinite(raw.vertices[raw.faces]).all(axis=2)).any(axis=1).sum())
        raise InputFileError(f"{path}: {bad} of {len(raw.vertices)} vertices are NaN or "
                             f"infinite ({used} of {len(raw.faces)} faces use them): the file "
                             "is damaged; repair or re-export it")
    mesh = trimesh.Trimesh(raw.vertices, raw.faces, process=True)
    if len(mesh.faces) < len(raw.faces):
        log.warning("%s: %d of %d faces were dropped on loading (degenerate or repeated)",
                    path, len(raw.faces) - len(mesh.faces), len(raw.faces))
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


UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
#: A file object larger than this (m) with no --units is taken for millimetres (with
#: --units, a warning) ...
MAX_PLAUSIBLE_SIZE = 3.0
#: ... and one smaller than this (m) draws a warning.
MIN_PLAUSIBLE_SIZE = 0.01
#: Objects outside these sizes (m) are refused whatever the units: no hand grasps them and
#: the complex's arithmetic loses its precision.
MIN_OBJECT_SIZE, MAX_OBJECT_SIZE = 1e-4, 1e3
#: A cloud larger than this is refused: its exact loops take minutes (a full 1280 x 960
#: depth view, 117k points, takes about 12 s; 50k points sampled round a cup 32 s, most of
#: it on the tears of so dense a sampling) and 2 million points grow past 3 GB;
#: --max-points or --voxel reduce it first.
MAX_CLOUD_POINTS = 150_000


@dataclass
class ResolvedInput:
    """What an INPUT argument turned into.

    Attributes:
        points: (N, 3) the point cloud the pipeline runs on (metres).
        mesh: the source mesh, if the input was a mesh or a built-in object (metres).
        kind: "builtin", "third-party", "mesh" or "points".
        name: the object name or file path.
        scale: the factor applied to the file's or object's own numbers (units x scale).
        units: the units the file was read in ("m" for built-in objects).
        mass: the object's mass (kg) when its model file gives one (scaled files keep it).
    """

    points: np.ndarray
    mesh: trimesh.Trimesh | None
    kind: str
    name: str
    scale: float = 1.0
    units: str = "m"
    mass: float | None = None
    sampling: str | None = None  # how many points a mesh was sampled with, and why
    shows_finger_holes: bool | None = None  # that sampling's verdict (None: not sampled)
    #: how the object was turned into the world (``points`` and ``mesh`` are turned already)
    pose: ObjectPose = FILE_POSE

    @property
    def X_WO(self) -> np.ndarray:
        """(4, 4) the file's frame in the world ``points`` and ``mesh`` are in."""
        return self.pose.X_WO

    def to_json(self) -> dict:
        return {"name": self.name, "kind": self.kind, "points": int(len(self.points)),
                "scale": self.scale, "units": self.units, "mass": self.mass,
                "sampling": self.sampling, "object_pose": self.pose.to_json()}


def resolve_input(
    spec: str, num_points: int | None = None, noise: float = 0.0, seed: int = 0,
    *,
    scale: float = 1.0, units: str | None = None, voxel: float | None = None,
    max_points: int | None = None, package_paths: tuple | list = (), strict_paths: bool = False,
    points_cap: int = DENSE_POINTS_CAP, finger_thickness: float = DEFAULT_FINGER_THICKNESS,
    pose: str | tuple = POSE_FILE,
) -> ResolvedInput:
    """Turn a command-line INPUT into a point cloud in metres.

    Args:
        spec: a built-in object name, a third-party object name, a mesh file, or a point
            cloud file (.npy, .xyz, .txt, .ply, .pcd).
        num_points, noise, seed: sampling of meshes and objects (noise in metres);
            ``num_points`` None: the resolution rule (objects.sampling.sample_to_show_holes:
            enough points that the cloud's own scale shows every hole a finger of
            ``finger_thickness`` passes, at most ``points_cap``). A cloud file is used as it
            is.
        scale: scale factor, applied to every input after its units.
        units: the file's units, "m", "cm" or "mm"; None: metres, checked for plausibility
            (an object over 3 m across is refused as likely millimetres).
        voxel: voxel-grid downsampling of the cloud (m); max_points: a seeded subsample.
        package_paths: folders of packages for ``package://`` URIs in .sdf / .urdf models.
        strict_paths: refuse a model whose meshes lie outside its folder and packages.
        pose: how to turn the object into the world (:func:`.object_pose.object_pose`):
            "file" as it is, "settled" the resting pose on a table nearest the file's,
            "stable" the pose it most likely rests in, "stable:K" the K-th, or (roll,
            pitch, yaw) degrees; the result's ``pose`` says
            which rotation, and its points and mesh are turned.

    Example:
        A built-in object by name, sampled by the resolution rule (enough points that every
        hole a finger passes shows):

        >>> src = resolve_input("torus", noise=0.003)
        >>> src.kind, src.points.shape[1], src.shows_finger_holes
        ('builtin', 3, True)
    """
    if not scale > 0:
        raise ObjectError(f"scale must be positive, got {scale}")
    if units is not None and units not in UNITS:
        raise InputFileError(f"unknown units {units!r}; use one of {', '.join(UNITS)}")
    if not np.isfinite(scale):
        raise ObjectError(f"scale must be a finite number, got {scale}")
    if num_points is not None and num_points > MAX_CLOUD_POINTS:
        raise ObjectError(f"{num_points:,} points to sample, over the {MAX_CLOUD_POINTS:,} "
                          "the loops are computed on: pass --points N (num_points= in Python) "
                          f"up to {MAX_CLOUD_POINTS:,}")
    if points_cap > MAX_CLOUD_POINTS:
        raise ObjectError(f"a points cap of {points_cap:,} is over the {MAX_CLOUD_POINTS:,} "
                          "points the loops are computed on: give --points-cap N "
                          f"(points_cap= in Python) up to {MAX_CLOUD_POINTS:,}")
    sample = functools.partial(sample_mesh, finger_thickness=finger_thickness,
                               points=num_points, noise=noise, seed=seed, cap=points_cap)
    src = _resolve(spec, sample, scale, units, package_paths, strict_paths)
    src.pose = object_pose(pose, src.mesh, src.points)
    if not src.pose.is_identity:
        src.points = src.pose.apply(src.points)
        if src.mesh is not None:
            src.pose.turn(src.mesh)
        log.info("%s: turned into the world by %s", spec, src.pose.how)
    src.points = _reduce(src.points, voxel, max_points, seed)
    if len(src.points) > MAX_CLOUD_POINTS:
        raise InputFileError(f"{spec}: {len(src.points):,} points, over the "
                             f"{MAX_CLOUD_POINTS:,} the loops are computed on; reduce the "
                             "cloud with --max-points N or --voxel SIZE (max_points= or "
                             "voxel= in Python)")
    return src


def _sampled(sample, mesh: trimesh.Trimesh, kind: str, spec: str, scale: float,
             units: str = "m", mass: float | None = None) -> ResolvedInput:
    """The input of a mesh sampled by ``sample`` (:func:`.sampling.sample_mesh` with the
    run's settings), warned of in one line if its cloud may miss a finger-sized hole."""
    dense = sample(mesh)
    if not dense.shows_finger_holes:
        log.warning("sampled %s", dense.why)
    return ResolvedInput(dense.points, mesh, kind, spec, scale, units, mass, sampling=dense.why,
                         shows_finger_holes=dense.shows_finger_holes)


def is_object_name(spec: str) -> bool:
    """``spec`` names one of this package's objects (built-in or third-party), not a file."""
    return spec in BUILTIN_OBJECTS or spec in THIRD_PARTY_OBJECTS


def _resolve(spec: str, sample, scale: float, units: str | None, package_paths,
             strict_paths: bool = False) -> ResolvedInput:
    if is_object_name(spec):
        if units not in (None, "m"):
            raise InputFileError(f"{spec}: built-in and third-party objects are in metres; "
                                 "--units applies to files")
        if spec in BUILTIN_OBJECTS:
            _check_size(spec, _builtin_size(spec) * scale, "m", warn=False)
            mesh, kind = make_object(spec, scale), "builtin"
        else:
            mesh, kind = load_third_party(spec), "third-party"
            _check_size(spec, float(mesh.extents.max()) * scale, "m", warn=False)
            mesh.apply_scale(scale)
        return _sampled(sample, mesh, kind, spec, scale)
    path = Path(spec)
    suffix = path.suffix.lower()
    if not path.exists():
        raise InputFileError(
            f"{spec}: no such file, and not a built-in object "
            f"({', '.join(sorted(BUILTIN_OBJECTS))}) or a third-party one "
            f"({', '.join(sorted(THIRD_PARTY_OBJECTS))})"
        )
    factor = UNITS[units or "m"] * scale
    if suffix in (".npy", ".xyz", ".txt", ".pcd") or (suffix == ".ply"
                                                      and not _ply_has_faces(path)):
        raw = load_pcd(path) if suffix == ".pcd" else load_point_cloud(path)
        points = finite_points(raw, path.name)
        if len(points) == 0:
            raise InputFileError(f"{spec}: the cloud has no finite points")
        _check_size(spec, float(np.ptp(points, axis=0).max()) * factor, units)
        points = points * factor
        return ResolvedInput(points, None, "points", spec, factor, units or "m")
    if suffix in MODEL_SUFFIXES:
        model = load_object_model(path, package_paths, strict_paths)
        _check_size(spec, float(model.mesh.extents.max()) * factor, units)
        model.mesh.apply_scale(factor)
        return _sampled(sample, model.mesh, "model", spec, factor, units or "m", model.mass)
    if suffix in MESH_SUFFIXES:
        mesh = load_mesh(path)
        _check_size(spec, float(mesh.extents.max()) * factor, units)
        mesh.apply_scale(factor)
        return _sampled(sample, mesh, "mesh", spec, factor, units or "m")
    raise InputFileError(
        f"{spec}: unknown file type {suffix!r}; point clouds: .npy .xyz .txt .ply .pcd, "
        "meshes: .obj .stl .ply .off .glb, models: .sdf .urdf"
    )


@functools.cache
def _builtin_size(name: str) -> float:
    """A built-in object's size (m) at scale 1, so an absurd scale is refused before the
    shape is built at it (its tessellation depends on the scale)."""
    return float(make_object(name).extents.max())


def _check_size(spec: str, size: float, units: str | None, *, warn: bool = True) -> None:
    """Refuse a size no hand grasps (or not finite); without units, refuse one that is
    surely not metres; warn on an implausible one (what the user said is kept)."""
    if not (np.isfinite(size) and MIN_OBJECT_SIZE <= size <= MAX_OBJECT_SIZE):
        raise ObjectError(f"{spec}: the object would be {size:.3g} m across; objects from "
                          f"{MIN_OBJECT_SIZE:g} to {MAX_OBJECT_SIZE:g} m are supported: "
                          "check --scale and --units")
    if units is None and size > MAX_PLAUSIBLE_SIZE:
        raise ObjectError(f"{spec}: the object is {size:.3g} m across, which looks like "
                          "millimetres: pass --units mm (or --units m if it really is metres)")
    if warn and not MIN_PLAUSIBLE_SIZE <= size <= MAX_PLAUSIBLE_SIZE:
        log.warning("%s: the object is %.3g m across, outside the %g-%g m of graspable "
                    "objects; if that is not its size, check --units and --scale", spec, size,
                    MIN_PLAUSIBLE_SIZE, MAX_PLAUSIBLE_SIZE)


def _reduce(points: np.ndarray, voxel: float | None, max_points: int | None,
            seed: int) -> np.ndarray:
    if voxel is not None:
        before = len(points)
        points = voxel_downsample(points, voxel)
        log.info("voxel grid %.4g m: %d -> %d points", voxel, before, len(points))
    if max_points is not None:
        points = subsample(points, max_points, seed)
    return points
