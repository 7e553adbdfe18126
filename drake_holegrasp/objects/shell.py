"""The solid an open mesh stands for in contact: its surface made a sheet with two sides.

Many third-party meshes are open: a burner rim modelled as a channel with no bottom (it sits
on its stove), a cup with an unstitched handle. Drake's rigid hydroelastic contact and the
controller's signed distance both take a surface's side from its face normals, so a finger
that reaches an open surface from behind (through the missing bottom) is pushed on through
it, and the signed distance calls the whole channel under the cap "inside". On the benchmark's
burner rim (a channel open underneath) the fingers of its 46 grasps sank a median 26 mm into
the rim and none caged; with the sheet, 7 of its first 8 hypotheses cage
(``docs/design/history.md``).

The rule here is the one the mass already uses (``objects.mass``: an open mesh is a shell
about one voxel thick): an open mesh's surface is kept where it is and given a back face one
``shell_thickness`` behind it (against its normals), joined along the open boundary, so that
the sheet is closed, has an outside on both sides, and its outer surface is the mesh itself.
A closed mesh is used as it is. No Drake import.
"""

from __future__ import annotations

import logging

import numpy as np
import trimesh
from trimesh.grouping import group_rows

from .cache import BoundedCache, array_digest
from .mass import voxel_pitch

log = logging.getLogger(__name__)

#: The last few objects' contact solids: a worker builds several plants and distance fields
#: of one object, and scores many grasps on it.
_SOLIDS = BoundedCache(size=4)


class OpenMeshError(ValueError):
    """An open mesh that cannot be made a sheet (its faces do not agree on a side)."""


def boundary_edges(mesh: trimesh.Trimesh) -> np.ndarray:
    """(E, 2) the open edges of a mesh (used by one face only), in their face's winding order;
    empty for a closed mesh."""
    once = group_rows(mesh.edges_sorted, require_count=1)
    return np.asarray(mesh.edges[once], dtype=np.int64).reshape(-1, 2)


def shell_thickness(mesh: trimesh.Trimesh) -> float:
    """The sheet's thickness (m): the mass rule's voxel pitch (largest extent / 64, at
    least 2 mm), so that the contact solid and the mass are the same shell."""
    return voxel_pitch(mesh)


def sheet_offsets(mesh: trimesh.Trimesh, most: float = 2.0) -> np.ndarray:
    """(V, 3) per vertex, the step along its normal that puts it at least one unit behind
    each face round it: the unit normal over its smallest cosine with those faces' normals
    (at a right-angled corner, along the bisector, sqrt(2) long), at most ``most`` long."""
    normals = np.asarray(mesh.vertex_normals, float)
    cosines = np.einsum("fd,fkd->fk", mesh.face_normals, normals[mesh.faces])
    smallest = np.ones(len(normals))
    np.minimum.at(smallest, mesh.faces.ravel(), cosines.ravel())
    return normals / np.clip(smallest, 1.0 / most, 1.0)[:, None]


def thickened_sheet(mesh: trimesh.Trimesh, thickness: float) -> trimesh.Trimesh:
    """An open mesh as a closed sheet: the surface, its copy ``thickness`` behind every face
    (each vertex moved back along its normal by :func:`sheet_offsets`; faces reversed), and a
    band of quads along every open edge.

    Args:
        mesh: an open mesh whose faces agree on their winding (V vertices, F faces).
        thickness: metres.
    Returns:
        A watertight mesh of 2 V vertices and 2 F + 2 E faces (E open edges), whose first V
        vertices and F faces are the input's.
    Raises:
        OpenMeshError: the faces' windings disagree (no side to offset towards).
    """
    if not mesh.is_winding_consistent:
        raise OpenMeshError("the open mesh's faces disagree on their winding, so it has no "
                            "back side to thicken towards; repair its normals "
                            "(e.g. trimesh.repair.fix_normals) or close it")
    n = len(mesh.vertices)
    back = np.asarray(mesh.vertices, float) - thickness * sheet_offsets(mesh)
    edges = boundary_edges(mesh)
    a, b = edges[:, 0], edges[:, 1]
    # The band's quad (b, a, a', b') runs each open edge the other way round from its face
    # and the back face's copy of that edge the other way round from the back face.
    band = np.concatenate([np.c_[b, a, a + n], np.c_[b, a + n, b + n]])
    faces = np.concatenate([mesh.faces, mesh.faces[:, ::-1] + n, band])
    return trimesh.Trimesh(np.vstack([mesh.vertices, back]), faces, process=False)


def contact_solid(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """The mesh that contact and the signed distance use for an object: the mesh itself when
    it is closed, else its :func:`thickened_sheet` at :func:`shell_thickness` (see the
    module). An open mesh whose faces disagree on their winding is used as it is, with a
    warning: it has no side to thicken towards. The last few are kept, keyed by the mesh's
    vertices and faces."""
    solid = _SOLIDS.get(array_digest(mesh.vertices, mesh.faces), lambda: _contact_solid(mesh))
    return mesh if solid is None else solid


def _contact_solid(mesh: trimesh.Trimesh) -> trimesh.Trimesh | None:
    """The sheet of an open mesh, or None where the mesh is used as it is."""
    if len(boundary_edges(mesh)) == 0:
        return None
    try:
        return thickened_sheet(mesh, shell_thickness(mesh))
    except OpenMeshError as err:
        log.warning("open mesh used as it is in contact: %s", err)
        return None
