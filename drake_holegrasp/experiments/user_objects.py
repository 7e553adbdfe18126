"""Your objects through the benchmark's protocols (issue 40): the entries of a manifest
(``procedure1.manifest``: a file or object name each, with its units, scale, mass or density
and name) as benchmark objects, read and sampled as a batch reads them, and reported with the
same table, intervals, AUROC, failure modes, recordings and solved-versus-budget curve
(``holegrasp experiment benchmark --objects-from MANIFEST.yaml``).

An entry has no provenance of the kind the built-in set records (package, version, licence):
its row says where it came from (the file) and what the voxel oracle finds of its genus.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from ..config import override
from ..objects.mass import mass_properties
from ..objects.voxel_topology import voxel_holes
from ..procedure1.manifest import ObjectEntry, load_manifest, read_entry

#: What a user's object's row says in the columns the built-in set fills from its sources.
USER_PACKAGE = "yours"


@dataclass(frozen=True)
class UserObject:
    """A manifest entry with the fields a benchmark row reads (see caging.object_row)."""

    entry: ObjectEntry
    genus_voxel: int | None = None  # the voxel oracle's, once read
    extents_m: tuple = ()  # (m), once read

    dist = version = licence = kind = USER_PACKAGE
    procedural = False

    @property
    def name(self) -> str:
        return self.entry.name

    @property
    def path(self) -> str:
        return self.entry.file

    @property
    def scale(self) -> float:
        return self.entry.scale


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
    read = UserObject(entry, genus, tuple(float(e) for e in mesh.extents))
    return read, mesh, src.points, own, props
