"""An object set of your own: a YAML manifest of objects, each a file or a built-in name with
its own units, scale, mass or density and name (``holegrasp batch --manifest FILE``)::

    objects:
      - file: meshes/handle.stl    # relative to the manifest's folder
        units: mm
        mass: 0.21                 # kg; or density (kg/m^3); neither: the default density
      - file: scans/mug.ply
        name: mug_scan
        scale: 1.1
      - file: cup                  # a built-in object

The manifest is checked before any work: every problem (a missing file, a bad unit, a mass
that is not positive, a name used twice, a key that is not one of these) is reported at once,
one line each, naming the entry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path

from ..errors import InputFileError
from ..objects.io import UNITS, is_object_name
from ..objects.object_pose import POSE_FILE

#: A manifest lists at most this many objects (a larger set is a benchmark of its own).
MAX_OBJECTS = 10_000


@dataclass(frozen=True)
class ObjectEntry:
    """One object of a manifest.

    Attributes:
        file: the path (absolute, or resolved against the manifest's folder) or a built-in
            or third-party object's name.
        name: its results folder's name (default: the file's stem).
        units: "m", "cm" or "mm" (files only; None: metres, checked for plausibility).
        scale: a factor after the units.
        mass: the object's mass (kg) for the physics tests, or None.
        density: its density (kg/m^3) when no mass is given, or None (the default).
        pose: how it is turned into the world (``objects.object_pose``): "file" (the
            default), "settled", "stable", "stable:K", or roll, pitch, yaw in degrees (a
            list of three).
    """

    file: str
    name: str
    units: str | None = None
    scale: float = 1.0
    mass: float | None = None
    density: float | None = None
    pose: str | tuple = POSE_FILE


def load_manifest(path: str | Path) -> list[ObjectEntry]:
    """The entries of a manifest file, every one checked.

    Raises:
        InputFileError: the file cannot be read, or lists problems (one line each).

    Example:
        >>> import tempfile
        >>> from pathlib import Path
        >>> path = Path(tempfile.mkdtemp()) / "set.yaml"
        >>> _ = path.write_text("objects:\\n  - {file: torus, mass: 0.2, name: ring}\\n")
        >>> [(entry.name, entry.mass) for entry in load_manifest(path)]
        [('ring', 0.2)]
    """
    import yaml

    from ..config.files import strict_yaml_loader

    path = Path(path)
    try:
        doc = yaml.load(path.read_text(), Loader=strict_yaml_loader())
    except OSError as exc:
        raise InputFileError(f"cannot read manifest {path}: {exc.strerror or exc}") from None
    except (yaml.YAMLError, InputFileError) as exc:
        raise InputFileError(f"manifest {path} is not valid YAML: "
                             f"{str(exc).splitlines()[0]}") from None
    if not isinstance(doc, dict) or set(doc) != {"objects"} or not isinstance(
            doc["objects"], list) or not doc["objects"]:
        raise InputFileError(f"manifest {path}: expected a mapping with one key, objects, "
                             "holding a list of entries (file, and optionally name, units, "
                             "scale, mass, density)")
    if len(doc["objects"]) > MAX_OBJECTS:
        raise InputFileError(f"manifest {path}: over {MAX_OBJECTS} objects")
    entries, problems, seen = [], [], {}
    for k, raw in enumerate(doc["objects"], 1):
        entry, wrong, name = _entry(raw, path.parent)
        problems += [f"manifest {path}: entry {k}"
                     + (f" ({raw.get('file')})" if isinstance(raw, dict) and "file" in raw
                        else "") + f": {w}" for w in wrong]
        if entry is not None:
            entries.append(entry)
        if isinstance(name, str):
            seen[name] = seen.get(name, 0) + 1
    problems += [f"manifest {path}: the name {n} is used by {c} entries; give each its own "
                 "name" for n, c in seen.items() if c > 1]
    if problems:
        raise InputFileError("\n".join(problems))
    return entries


def _entry(raw, folder: Path) -> tuple[ObjectEntry | None, list[str], str | None]:
    """(the entry, or None, what is wrong with it, and its name where it has one)."""
    keys = [f.name for f in fields(ObjectEntry)]
    if not isinstance(raw, dict):
        return None, [f"expected a mapping of {', '.join(keys)}, got {type(raw).__name__}"], \
            None
    wrong = [f"unknown key {key!r}; an entry has {', '.join(keys)}"
             for key in raw if key not in keys]
    spec = raw.get("file")
    if not isinstance(spec, str) or not spec.strip():
        return None, wrong + ["no file: give the path of a mesh, cloud or model, or an "
                              "object's name"], raw.get("name")
    named = is_object_name(spec)
    if not named:
        path = Path(spec) if Path(spec).is_absolute() else folder / spec
        if not path.is_file():
            wrong.append(f"no such file {path}")
        spec = str(path)
    units = raw.get("units")
    if units is not None and units not in UNITS:
        wrong.append(f"units {units!r} is not one of {', '.join(UNITS)}")
    elif units not in (None, "m") and named:
        wrong.append("built-in and third-party objects are in metres; units apply to files")
    for key in ("scale", "mass", "density"):
        value = raw.get(key)
        if value is not None and not (isinstance(value, (int, float))
                                      and not isinstance(value, bool)
                                      and math.isfinite(value) and value > 0):
            wrong.append(f"{key} must be a positive number, got {value!r}")
    if raw.get("mass") is not None and raw.get("density") is not None:
        wrong.append("mass and density both given; keep one")
    pose = _pose(raw.get("pose", POSE_FILE), wrong)
    name = raw.get("name", spec if named else Path(spec).stem)
    if not isinstance(name, str) or not name.strip() or "/" in name:
        wrong.append(f"name must be a folder name, got {name!r}")
    if wrong:
        return None, wrong, name
    return ObjectEntry(spec, name, units, float(raw.get("scale", 1.0)),
                       None if raw.get("mass") is None else float(raw["mass"]),
                       None if raw.get("density") is None else float(raw["density"]),
                       pose), [], name


def _pose(raw, wrong: list[str]) -> str | tuple:
    """An entry's ``pose`` read (a word, or three angles as a list or "R,P,Y"); what is
    wrong with it goes on ``wrong``."""
    from ..errors import ObjectError
    from ..objects.object_pose import parse_object_pose

    if isinstance(raw, (list, tuple)):
        raw = ",".join(str(v) for v in raw)
    try:
        return parse_object_pose(str(raw))
    except ObjectError as exc:
        wrong.append(str(exc))
        return POSE_FILE


def read_entry(entry: ObjectEntry, config, **read):
    """(the resolved input, its contact mesh, the run's config) of one entry read as it says:
    its file at its units and scale (``read``: the other options of
    ``objects.resolve_input``), its mass over the model's, its contact mesh (the input's, else
    the filtered Delaunay surface at the run's max edge) and its density in the tests."""
    from ..config import override
    from ..grasping.distance import cloud_surface_mesh
    from ..objects import resolve_input

    src = resolve_input(entry.file, scale=entry.scale, units=entry.units, pose=entry.pose,
                        **read)
    if entry.mass is not None:
        src.mass = entry.mass
    mesh = (src.mesh if src.mesh is not None
            else cloud_surface_mesh(src.points, config.grasp.loops.max_edge))
    own = config if entry.density is None else override(config, density=entry.density)
    return src, mesh, own
