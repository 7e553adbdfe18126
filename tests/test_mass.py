"""Mass properties of closed and open meshes (objects.mass) against closed forms."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from drake_holegrasp.objects.mass import mass_properties, voxel_mass_properties


def test_one_cube_has_the_closed_form_inertia():
    props = voxel_mass_properties(np.zeros((1, 3)), 0.1, 1000.0)
    assert props.mass == pytest.approx(1.0)
    np.testing.assert_allclose(props.inertia, np.eye(3) * 1.0 * 0.01 / 6.0)


def test_a_closed_box_is_integrated_exactly():
    box = trimesh.creation.box(extents=(0.1, 0.2, 0.3))
    props = mass_properties(box, 500.0)
    assert props.rule == "closed mesh"
    assert props.mass == pytest.approx(500.0 * 0.006)
    expected = props.mass / 12 * np.array([0.2**2 + 0.3**2, 0.1**2 + 0.3**2, 0.1**2 + 0.2**2])
    np.testing.assert_allclose(np.diag(props.inertia), expected, rtol=1e-9)


def test_an_open_sphere_gets_nearly_the_solid_sphere_mass_not_a_stand_in():
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.05)
    sphere.apply_translation([0.3, -0.1, 0.2])
    keep = np.ones(len(sphere.faces), bool)
    keep[:6] = False  # a small tear: no longer a closed volume
    torn = trimesh.Trimesh(sphere.vertices, sphere.faces[keep], process=False)
    assert not torn.is_volume
    props = mass_properties(torn, 1000.0)
    solid = 1000.0 * 4 / 3 * np.pi * 0.05**3
    assert props.rule.startswith("voxel solid")
    assert props.mass == pytest.approx(solid, rel=0.15)
    np.testing.assert_allclose(props.centre, [0.3, -0.1, 0.2], atol=0.003)
    i_solid = 0.4 * solid * 0.05**2
    np.testing.assert_allclose(np.diag(props.inertia), i_solid, rtol=0.25)


def test_an_open_cup_surface_is_a_shell_lighter_than_its_hull():
    cup = trimesh.creation.cylinder(radius=0.04, height=0.1, sections=48)
    top = cup.triangles_center[:, 2] > 0.049
    shell = trimesh.Trimesh(cup.vertices, cup.faces[~top], process=False)
    props = mass_properties(shell, 1000.0)
    assert 0.0 < props.mass < 0.5 * 1000.0 * cup.volume
