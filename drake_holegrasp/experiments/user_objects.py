"""Your objects through the benchmark's protocols (issue 40): the entries of a manifest
(``procedure1.manifest``: a file or object name each, with its units, scale, mass or density
and name) as benchmark objects, read and sampled as a batch reads them, and reported with the
same table, intervals, AUROC, failure modes, recordings and solved-versus-budget curve
(``holegrasp experiment benchmark --objects-from MANIFEST.yaml``).

An entry has no provenance of the kind the built-in set records (package, version, licence):
its row says where it came from (the file) and what the voxel oracle finds of its genus.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from ..config import override
from ..objects import BUILTIN_OBJECTS, THIRD_PARTY_OBJECTS
from ..objects.io import is_object_name
from ..objects.mass import mass_properties
from ..objects.object_pose import FILE_POSE, ObjectPose
from ..objects.voxel_topology import voxel_holes
from ..procedure1.manifest import ObjectEntry, load_manifest, read_entry

#: What a user's object's row says in the columns the built-in set fills from its sources.
USER_PACKAGE = "yours"
#: ... and a manifest entry that names one of this package's own objects.
NAMED_PACKAGE = "drake_holegrasp"


@dataclass(frozen=True)
class UserObject:
    """A manifest entry with the fields a benchmark row reads (see caging.object_row)."""

    entry: ObjectEntry
    genus_voxel: int | None = None  # the voxel oracle's, once read
    extents_m: tuple = ()  # (m), once read
    #: how its entry turned it, once read (an array inside: not compared)
    pose: ObjectPose = field(default=FILE_POSE, compare=False)

    procedural = False

    @property
    def named(self) -> bool:
        """The entry names one of this package's objects instead of a file."""
        return is_object_name(self.entry.file)

    @property
    def dist(self) -> str:
        return NAMED_PACKAGE if self.named else USER_PACKAGE

    @property
    def kind(self) -> str:
        return "built-in" if self.entry.file in BUILTIN_OBJECTS else self.dist

    @property
    def version(self) -> str:
        return "this one" if self.named else USER_PACKAGE

    @property
    def licence(self) -> str:
        if self.entry.file in THIRD_PARTY_OBJECTS:
            return THIRD_PARTY_OBJECTS[self.entry.file].licence
        return "BSD-3-Clause (this package's)" if self.named else USER_PACKAGE

    @property
    def name(self) -> str:
        return self.entry.name

    @property
    def path(self) -> str:
        return self.entry.file

    @property
    def scale(self) -> str | float:
        """The entry's scale, after its units where it has them (e.g. "mm x 1")."""
        if self.entry.units is None:
            return self.entry.scale
        return f"{self.entry.units} x {self.entry.scale:g}"


def user_objects(manifest: str | Path) -> list[UserObject]:
    """The manifest's entries as benchmark objects (checked: every problem in one line each)."""
    return [UserObject(entry) for entry in load_manifest(manifest)]


def read_user_object(obj: UserObject, config, *, table_under=None):
    """(the object with its extents and voxel genus, mesh, cloud, its run's config, its mass
    properties) of one entry, read and sampled as ``config.grasp.sampling`` says.

    Args:
        table_under: a function of the mesh's vertices giving the table under the object
            (a run with the table), or None.
    """
    entry, sampling = obj.entry, config.grasp.sampling
    src, mesh, own = read_entry(entry, config, num_points=sampling.points,
                                noise=sampling.noise, seed=sampling.seed,
                                points_cap=sampling.points_cap,
                                finger_thickness=config.grasp.planning.finger_thickness)
    if table_under is not None:
        own = override(own, table=table_under(mesh.vertices), pick=True)
    props = mass_properties(mesh, own.test.density)
    mass = src.mass  # the manifest's, else the model's
    if mass is not None:  # the same shape: its inertia scales with the mass
        own = override(own, object_mass=mass)
        props = replace(props, mass=float(mass), inertia=props.inertia * mass / props.mass,
                        rule="given")
    genus = voxel_holes(mesh, radius=config.grasp.planning.finger_thickness / 2).genus
    read = UserObject(entry, genus, tuple(float(e) for e in mesh.extents), src.pose)
    return read, mesh, src.points, own, props
