"""Built-in clouds come from the objects' primitives, not from a boolean engine's mesh."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.stats import chi2_contingency

from drake_holegrasp.objects import BUILTIN_OBJECTS, make_object, sample_surface
from drake_holegrasp.objects.solid import Box, Solid
from drake_holegrasp.topology.triangles import sample_triangles


@pytest.mark.parametrize("name", sorted(BUILTIN_OBJECTS))
def test_solid_samples_lie_on_the_mesh_and_spread_like_its_area(name):
    mesh = make_object(name)
    ours = sample_surface(mesh, 40000, 0.0, seed=3)
    # Every point is on the boolean engine's surface: none from a face hidden inside another
    # part. Tubes are tested against their centre line: a sliver below 0.3 mm.
    _, dist, _ = trimesh.proximity.closest_point(mesh, ours[::20])
    assert dist.max() < 3e-4, f"{name}: a point {dist.max():.2g} m off the surface"
    # ... and they spread over it as the mesh's own area-uniform sample does (independent
    # oracle: manifold3d's triangulation): the same counts in the cells of a 4 x 4 x 4 grid
    # (edges off every face of the objects, so that flat faces fall inside one cell).
    theirs, _ = sample_triangles(np.asarray(mesh.vertices), np.asarray(mesh.faces), 40000,
                                 np.random.default_rng(4))
    lo, hi = mesh.bounds
    edges = [lo[k] + (hi[k] - lo[k]) * (np.arange(1, 4) / 4 + 0.0137) for k in range(3)]
    cells = [np.ravel_multi_index([np.searchsorted(edges[k], c[:, k]) for k in range(3)],
                                  (4, 4, 4)) for c in (ours, theirs)]
    table = np.array([np.bincount(c, minlength=64) for c in cells])
    table = table[:, table.sum(axis=0) > 0]
    p_value = chi2_contingency(table).pvalue
    print(f"{name}: chi-square p = {p_value:.3g} over {table.shape[1]} cells")
    assert p_value > 1e-3


def test_cloud_does_not_depend_on_the_mesh_triangulation():
    mesh = make_object("chair")
    again = make_object("chair")
    again.vertices, again.faces = again.vertices[::-1].copy(), (len(again.vertices) - 1
                                                               - again.faces[::-1])
    np.testing.assert_array_equal(sample_surface(mesh, 500, 0.003, seed=7),
                                  sample_surface(again, 500, 0.003, seed=7))


def test_a_moved_mesh_is_sampled_from_its_triangles():
    mesh = make_object("torus")
    mesh.apply_translation([1.0, 0.0, 0.0])
    pts = sample_surface(mesh, 300, 0.0, seed=0)
    assert pts[:, 0].min() > 1.0 - 0.1  # where the mesh is now, not where the solid was


def test_coincident_faces_are_sampled_once():
    # Two unit boxes side by side share no face; a box on top of another's top face shares
    # a patch that must not get twice the density.
    base = Box((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    flush = Box((0.0, 0.0, 0.25), (0.5, 0.5, 0.5))  # its top is in base's top plane
    solid = Solid((base, flush))
    pts = solid.sample_surface(60000, np.random.default_rng(0))
    on_top = pts[np.abs(pts[:, 2] - 0.5) < 1e-9]
    inner = np.all(np.abs(on_top[:, :2]) < 0.25, axis=1).mean()
    # The flush box's top is a quarter of the top face: a quarter of its points, not 2/5.
    assert inner == pytest.approx(0.25, abs=0.01)
    assert len(pts) == 60000 and abs(len(on_top) / len(pts) - 1 / 6) < 0.01
