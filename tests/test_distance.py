"""The collision potential's distance field (exact, against independent computations)
and the hand samples it is read at (they cover every collision geometry)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from drake_holegrasp.config import override
from drake_holegrasp.grasping.distance import closest_points_on_triangles, mesh_distance_field
from drake_holegrasp.grasping.task_map import COLLISION_INFLUENCE, collision_potential
from drake_holegrasp.hand.layout import COLLISION_SAMPLES, SAMPLE_SPACING


def test_closest_points_on_a_triangle_against_brute_force():
    rng = np.random.default_rng(1)
    a, b, c = np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0.2, 0.8, 0])
    p = rng.uniform(-1, 2, (400, 3))
    q = closest_points_on_triangles(p, *(np.broadcast_to(v, p.shape) for v in (a, b, c)))
    # Brute force: a fine barycentric lattice of the triangle.
    s, t = np.meshgrid(np.linspace(0, 1, 401), np.linspace(0, 1, 401))
    keep = s + t <= 1
    lattice = a + np.outer(s[keep], b - a) + np.outer(t[keep], c - a)
    brute = np.min(np.linalg.norm(p[:, None] - lattice[None], axis=2), axis=1)
    np.testing.assert_allclose(np.linalg.norm(p - q, axis=1), brute, atol=3e-3)
    assert np.all(np.linalg.norm(p - q, axis=1) <= brute + 1e-12)


def test_sphere_distance_sign_and_band():
    sphere = trimesh.creation.icosphere(subdivisions=5, radius=0.05)
    field = mesh_distance_field(sphere)
    assert field.signed
    pts = np.array([[0.06, 0, 0], [0, 0.045, 0], [0.03, 0.03, 0.02], [0.2, 0, 0]])
    d, g = field.evaluate(pts)
    exact = np.linalg.norm(pts, axis=1) - 0.05
    np.testing.assert_allclose(d[:3], exact[:3], atol=2e-4)  # the facets' chord error
    np.testing.assert_allclose(g[:3], pts[:3] / np.linalg.norm(pts[:3], axis=1)[:, None],
                               atol=0.03)
    assert d[3] == field.band and np.all(g[3] == 0)
    unsigned = mesh_distance_field(sphere, signed=False)
    assert unsigned.evaluate(pts[1:2])[0][0] == pytest.approx(-d[1], abs=1e-12)


@pytest.fixture(scope="module")
def cup_near_points():
    from drake_holegrasp.objects import make_object

    mesh = make_object("cup")
    surface, face = trimesh.sample.sample_surface(mesh, 200, seed=3)
    offset = np.random.default_rng(0).uniform(0.002, 0.010, len(surface))
    return mesh, surface + mesh.face_normals[face] * offset[:, None], offset


def test_cup_distance_matches_trimesh(cup_near_points):
    mesh, pts, _ = cup_near_points
    d, _ = mesh_distance_field(mesh).evaluate(pts)
    exact = trimesh.proximity.signed_distance(mesh, pts)  # trimesh: positive inside
    np.testing.assert_allclose(d, -exact, atol=1e-4)


def test_potential_gradient_finite_differences_2_to_10_mm(cup_near_points):
    """The potential of the distance at points 2-10 mm from the cup, against central
    differences of the potential of trimesh's own exact distance (h = 0.2 mm)."""
    mesh, pts, _ = cup_near_points
    field = mesh_distance_field(mesh)

    def potential_each(x, d):
        return np.array([collision_potential(np.array([v]))[0] for v in d])

    d, grad = field.evaluate(pts)
    _, dphi = collision_potential(d)
    analytic = dphi[:, None] * grad
    h = 2e-4
    numeric = np.zeros_like(pts)
    for k, e in enumerate(np.eye(3)):
        up = -trimesh.proximity.signed_distance(mesh, pts + h * e)
        down = -trimesh.proximity.signed_distance(mesh, pts - h * e)
        numeric[:, k] = (potential_each(pts, up) - potential_each(pts, down)) / (2 * h)
    err = np.linalg.norm(analytic - numeric, axis=1)
    scale = 2.0 / COLLISION_INFLUENCE  # the potential's largest slope
    # Off the mesh's edges (where the distance has a kink) they agree to 1 %.
    assert np.percentile(err, 90) < 0.01 * scale
    assert np.median(err) < 1e-3 * scale


def _capsule_surface(radius, length, n=2000, seed=0):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    z = rng.uniform(-length / 2, length / 2, n)
    side = np.c_[radius * v[:, :2] / np.linalg.norm(v[:, :2], axis=1)[:, None], z]
    caps = radius * v + np.c_[np.zeros((n, 2)), np.sign(v[:, 2]) * length / 2]
    return np.vstack([side, caps])


def test_samples_cover_every_collision_geometry_of_the_hand():
    """No point of any hand collision surface is farther than SAMPLE_SPACING (1 cm, the
    potential's range) from the surface of a sample's sphere; checked on the shapes the
    plant itself registers."""
    from pydrake.geometry import Box, Capsule

    from drake_holegrasp.diagrams.scene import make_hand_scene

    assert SAMPLE_SPACING <= COLLISION_INFLUENCE
    scene = make_hand_scene()
    plant, inspector = scene.plant, scene.scene_graph.model_inspector()
    samples = {frame: (pts, r) for frame, pts, r in COLLISION_SAMPLES}
    checked = 0
    for index in plant.GetBodyIndices(scene.hand.instance):
        body = plant.get_body(index)
        for gid in plant.GetCollisionGeometriesForBody(body):
            shape, X_BG = inspector.GetShape(gid), inspector.GetPoseInFrame(gid)
            if isinstance(shape, Capsule):
                local = _capsule_surface(shape.radius(), shape.length())
            elif isinstance(shape, Box):
                ext = np.array([shape.width(), shape.depth(), shape.height()])
                u = np.random.default_rng(0).uniform(-0.5, 0.5, (6000, 3)) * ext
                axis = np.arange(6000) % 3
                u[np.arange(6000), axis] = np.sign(u[np.arange(6000), axis]) * ext[axis] / 2
                local = u
            else:
                raise AssertionError(f"unexpected hand collision shape {type(shape).__name__}")
            surface = X_BG.multiply(local.T).T  # in the body frame
            if isinstance(shape, Box):  # faces inside the hand (pad on housing) excluded
                surface = surface[~_inside_hand(surface)]
            pts, radius = samples[body.name()]
            gap = np.min(np.linalg.norm(surface[:, None] - pts[None], axis=2), axis=1) - radius
            assert gap.max() <= SAMPLE_SPACING, (body.name(), gap.max())
            checked += 1
    assert checked == 8  # palm pad, base housing, three proximal and three distal links


def _inside_hand(points: np.ndarray) -> np.ndarray:
    from drake_holegrasp.hand.barrett_sdf import BASE_BOX, PALM_PAD

    z_seam = BASE_BOX[2]
    return ((np.abs(points[:, 0]) < PALM_PAD[0] / 2 - 1e-9)
            & (np.abs(points[:, 1]) < PALM_PAD[1] / 2 - 1e-9)
            & (np.abs(points[:, 2] - z_seam) < 1e-9))


def test_band_covers_the_potential_range_of_every_sample():
    from drake_holegrasp.grasping.distance import DEFAULT_BAND

    largest_radius = max(r for _, _, r in COLLISION_SAMPLES)
    assert DEFAULT_BAND >= COLLISION_INFLUENCE + largest_radius


def test_view_potential_is_the_clouds_own_unsigned_surface():
    from drake_holegrasp.config import GraspConfig
    from drake_holegrasp.grasping.distance import potential_field
    from drake_holegrasp.objects import make_object, sample_surface

    mesh = make_object("cup")
    cloud = sample_surface(mesh, 2100, 0.0, seed=0)
    view = potential_field(cloud, mesh, "view")
    true = potential_field(cloud, mesh)
    assert not view.signed and true.signed
    d_view, _ = view.evaluate(cloud)
    assert np.all(d_view >= 0) and np.median(d_view) < 1e-6  # the cloud lies on its surface
    # Off the true surface along its normal: the true field says +5 mm outside and
    # -2 mm inside (the cup's walls are thin); the view's open surface, + either way.
    surface, face = trimesh.sample.sample_surface(mesh, 50, seed=1)
    normal = mesh.face_normals[face]
    out_d = true.evaluate(surface + 0.005 * normal)[0]
    in_d = true.evaluate(surface - 0.002 * normal)[0]
    assert np.median(out_d) == pytest.approx(0.005, abs=5e-4)
    assert np.median(in_d) == pytest.approx(-0.002, abs=5e-4)
    assert np.median(view.evaluate(surface - 0.002 * normal)[0]) == pytest.approx(0.002, abs=1e-3)
    with pytest.raises(ValueError, match="potential_surface"):
        override(GraspConfig(), potential_surface="camera")
    with pytest.raises(ValueError, match="potential surface"):
        potential_field(cloud, mesh, "camera")
