"""The Ferrari-Canny epsilon quality (grasping.grasp_quality): zero where a grasp cannot
resist every wrench, invariant under rigid motions and scale, monotone in friction, and
equal to an independent linear-programming computation of the same ball."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from drake_holegrasp.grasping.grasp_quality import (
    contact_normals_from_mesh,
    contact_wrenches,
    epsilon_from_wrenches,
    epsilon_quality,
    tangent_basis,
)

FACES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)


def _sphere_contacts(k: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(k, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    return 0.05 * p, -p  # on a 5 cm sphere, normals into it


def _reach(wrenches: np.ndarray, u: np.ndarray) -> float:
    """Largest t with t u in the hull of the wrenches (an LP, independent of qhull)."""
    n = len(wrenches)
    c = np.r_[np.zeros(n), -1.0]
    a_eq = np.vstack([np.c_[wrenches.T, -u], np.r_[np.ones(n), 0.0]])
    b_eq = np.r_[np.zeros(6), 1.0]
    res = linprog(c, A_eq=a_eq, b_eq=b_eq, bounds=[(0, None)] * n + [(None, None)],
                  method="highs")
    assert res.status == 0
    return float(res.x[-1])


def test_tangents_are_orthonormal_to_every_normal():
    n = np.random.default_rng(0).normal(size=(50, 3))
    n = np.vstack([n / np.linalg.norm(n, axis=1, keepdims=True), np.eye(3), -np.eye(3)])
    t1, t2 = tangent_basis(n)
    for a, b in ((t1, t2), (t1, n), (t2, n)):
        np.testing.assert_allclose(np.einsum("ij,ij->i", a, b), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(t1, axis=1), 1.0)
    np.testing.assert_allclose(np.cross(t1, t2), n, atol=1e-12)


def test_grasps_that_cannot_resist_every_wrench_score_zero():
    centre = np.zeros(3)
    # Frictionless contacts whose normals all pass through the centre exert no torque.
    assert epsilon_quality(0.05 * FACES, -FACES, centre, mu=0.0) == 0.0
    # Two antipodal contacts cannot resist a torque about the line through them.
    assert epsilon_quality(0.05 * FACES[:2], -FACES[:2], centre, mu=0.6) == 0.0
    # Every contact on one side: nothing pulls the object back.
    side = np.array([[0.05, y, z] for y in (-0.02, 0.02) for z in (-0.02, 0.02)])
    assert epsilon_quality(side, np.tile([-1.0, 0, 0], (4, 1)), centre, mu=0.6) == 0.0
    assert epsilon_quality(np.zeros((0, 3)), np.zeros((0, 3)), centre) == 0.0


def test_a_box_held_on_all_six_faces_is_in_force_closure_and_its_epsilon_is_the_lp_ball():
    w = contact_wrenches(0.05 * FACES, -FACES, np.zeros(3), mu=0.6)
    eps = epsilon_from_wrenches(w)
    assert eps > 0.1
    # The LP reaches at least eps along every direction, and exactly eps along some.
    rng = np.random.default_rng(1)
    reach = []
    for _ in range(60):
        u = rng.normal(size=6)
        reach.append(_reach(w, u / np.linalg.norm(u)))
    assert min(reach) >= eps - 1e-7
    print(f"box: epsilon {eps:.4f}, least sampled LP reach {min(reach):.4f}")


@pytest.mark.parametrize("seed", range(6))
def test_epsilon_is_the_radius_the_lp_reaches_in_the_weakest_direction(seed):
    p, n = _sphere_contacts(6, seed)
    w = contact_wrenches(p, n, np.zeros(3), mu=0.8)
    eps = epsilon_from_wrenches(w)
    if eps == 0.0:
        return  # not force closure: nothing to compare
    from scipy.spatial import ConvexHull

    hull = ConvexHull(w)
    nearest = hull.equations[np.argmin(-hull.equations[:, -1]), :-1]
    assert _reach(w, nearest) == pytest.approx(eps, rel=1e-6)


def test_epsilon_does_not_change_under_a_rigid_motion_or_a_common_scale():
    p, n = _sphere_contacts(7, 3)
    centre = np.array([0.01, -0.02, 0.0])
    base = epsilon_quality(p, n, centre, mu=0.6, torque_radius=0.08)
    assert base > 0
    for seed in range(5):
        shift = np.random.default_rng(seed).normal(size=3)
        assert epsilon_quality(p + shift, n, centre + shift, mu=0.6,
                               torque_radius=0.08) == pytest.approx(base, rel=1e-9)
        # A rotation turns each 8-edge cone about its normal: the same to within what the
        # octagon loses against the round cone (1 - cos(pi / 8) of the friction).
        R = Rotation.random(random_state=seed).as_matrix()
        moved = epsilon_quality(p @ R.T + shift, n @ R.T, R @ centre + shift, mu=0.6,
                                torque_radius=0.08)
        assert abs(moved - base) <= (1 - np.cos(np.pi / 8)) * base
    assert epsilon_quality(3 * p, n, 3 * centre, mu=0.6, torque_radius=0.24) == pytest.approx(
        base, rel=1e-9)


def test_more_friction_never_lowers_epsilon():
    worse = 0
    for seed in range(20):
        p, n = _sphere_contacts(5, seed)
        values = [epsilon_quality(p, n, np.zeros(3), mu=mu, torque_radius=0.05)
                  for mu in (0.2, 0.4, 0.6, 0.9)]
        worse += any(b < a - 1e-9 for a, b in zip(values, values[1:]))
    assert worse == 0


def test_contact_normals_point_into_a_closed_mesh():
    import trimesh

    box = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    points = np.array([[0.05, 0.0, 0.01], [0.0, -0.0499, 0.0], [0.01, 0.02, 0.0501]])
    surface, normals = contact_normals_from_mesh(box, points)
    np.testing.assert_allclose(normals, [[-1, 0, 0], [0, 1, 0], [0, 0, -1]], atol=1e-12)
    assert np.abs(surface).max() <= 0.05 + 1e-12


def test_a_grasp_on_a_mesh_is_scored_at_its_nearest_surface_points_about_the_centre():
    import trimesh

    from drake_holegrasp.grasping.grasp_quality import grasp_epsilon, object_centre_and_radius

    box = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    centre, radius = object_centre_and_radius(box)
    np.testing.assert_allclose(centre, 0.0, atol=1e-12)
    assert radius == pytest.approx(0.05 * np.sqrt(3))
    # Patch centroids a little inside each face, as hydroelastic contact puts them.
    contacts = 0.049 * FACES
    expected = epsilon_quality(0.05 * FACES, -FACES, centre, mu=0.6, torque_radius=radius)
    assert expected > 0
    assert grasp_epsilon(box, contacts) == pytest.approx(expected)
    assert grasp_epsilon(box, contacts, centre_and_radius=(centre, radius)) == pytest.approx(
        expected)
    assert grasp_epsilon(box, []) == 0.0
