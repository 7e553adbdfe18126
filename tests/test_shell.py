"""An open mesh's contact solid (objects.shell): a closed sheet whose outer side is the mesh,
checked against analytic volumes, the signed distance, and Drake's contact itself."""

import logging

import numpy as np
import pytest
import trimesh
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_holegrasp.grasping.distance import mesh_distance_field, object_distance
from drake_holegrasp.objects.in_plant import add_mesh_object
from drake_holegrasp.objects.shell import (
    OpenMeshError,
    boundary_edges,
    contact_solid,
    shell_thickness,
    thickened_sheet,
)


def channel_ring(r_in=0.10, r_out=0.12, height=0.02, sections=48) -> trimesh.Trimesh:
    """A ring-shaped channel with no bottom (the burner rim's shape): the inverted U profile
    (inner wall, cap, outer wall) revolved, normals outward, open along its two bottom edges."""
    profile = np.array([[r_in, 0.0], [r_in, height], [r_out, height], [r_out, 0.0]])
    angles = np.linspace(0, 2 * np.pi, sections, endpoint=False)
    ring = [np.c_[r * np.cos(angles), r * np.sin(angles), np.full(sections, z)]
            for r, z in profile]
    vertices = np.vstack(ring)
    faces = []
    for k in range(len(profile) - 1):
        for i in range(sections):
            j = (i + 1) % sections
            a, b, c, d = k * sections + i, k * sections + j, (k + 1) * sections + j, \
                (k + 1) * sections + i
            faces += [[a, b, c], [a, c, d]]
    faces = np.array(faces)
    # Outward is away from the channel's inside: the cap's normal points up.
    cap = trimesh.Trimesh(vertices, faces[2 * sections: 4 * sections], process=False)
    if np.mean(cap.face_normals[:, 2]) < 0:
        faces = faces[:, ::-1]
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    return mesh


def back_up_square() -> trimesh.Trimesh:
    """An open 10 cm square in z = 0 whose face normal points down: its back is on top."""
    return trimesh.Trimesh([[-0.05, -0.05, 0], [0.05, -0.05, 0], [0.05, 0.05, 0],
                            [-0.05, 0.05, 0]], [[0, 2, 1], [0, 3, 2]], process=False)


def test_a_closed_mesh_is_its_own_contact_solid():
    torus = trimesh.creation.torus(0.1, 0.02)
    assert len(boundary_edges(torus)) == 0
    assert contact_solid(torus) is torus


def test_the_sheet_is_closed_keeps_the_surface_and_has_the_area_times_thickness():
    mesh = channel_ring()
    edges = boundary_edges(mesh)
    assert len(edges) == 2 * 48  # the channel's two bottom circles
    thickness = 0.002
    sheet = thickened_sheet(mesh, thickness)
    assert sheet.is_watertight and sheet.is_winding_consistent and sheet.volume > 0
    assert np.array_equal(sheet.vertices[: len(mesh.vertices)], mesh.vertices)
    assert np.array_equal(sheet.faces[: len(mesh.faces)], mesh.faces)
    assert len(sheet.faces) == 2 * len(mesh.faces) + 2 * len(edges)
    # The sheet's cross-section is the U profile thickened inwards (two walls and the cap,
    # t thick, less the two corner squares counted twice), revolved (Pappus), on a
    # 48-sided polygon rather than a circle (the factor sin(a) / a of its sectors).
    r_in, r_out, h, t = 0.10, 0.12, 0.02, thickness
    revolved = 2 * np.pi * ((r_in + t / 2) * t * (h - t) + (r_out - t / 2) * t * (h - t)
                            + (r_in + r_out) / 2 * (r_out - r_in) * t)
    sector = 2 * np.pi / 48
    expected = revolved * np.sin(sector) / sector
    print(f"sheet volume {sheet.volume:.4e} against the analytic {expected:.4e}")
    # Within 2 %: at a corner the vertex normal (trimesh's average of its triangles) need not
    # be the bisector, and the offset keeps at least t from every face, so a little more.
    assert expected <= sheet.volume <= 1.02 * expected


def test_the_thickness_is_the_mass_rules_voxel_pitch():
    big = channel_ring(r_in=0.5, r_out=0.6)
    assert shell_thickness(big) == pytest.approx(1.2 / 64, rel=1e-3)
    assert shell_thickness(channel_ring()) == pytest.approx(0.24 / 64, rel=1e-3)
    assert shell_thickness(channel_ring(0.02, 0.03, 0.01)) == 0.002


def test_the_signed_distance_of_the_sheet_has_the_channel_outside():
    mesh = channel_ring()
    under_cap = np.array([[0.11, 0.0, 0.01], [0.0, -0.11, 0.005]])  # inside the channel
    raw = mesh_distance_field(mesh, signed=True).evaluate(under_cap)[0]
    sheet = object_distance(mesh).evaluate(under_cap)[0]
    print("raw open mesh", raw, "sheet", sheet)
    assert np.all(raw < 0)  # the fault: the open mesh calls its empty channel "inside"
    assert np.all(sheet > 0)
    assert np.all(sheet < 0.0101)  # no farther than the nearest wall


def test_inconsistent_windings_are_refused_by_the_sheet_and_kept_with_a_warning(caplog):
    mesh = channel_ring()
    faces = mesh.faces.copy()
    faces[::7] = faces[::7, ::-1]
    broken = trimesh.Trimesh(mesh.vertices, faces, process=False)
    assert not broken.is_winding_consistent
    with pytest.raises(OpenMeshError, match="winding"):
        thickened_sheet(broken, 0.002)
    with caplog.at_level(logging.WARNING):
        assert contact_solid(broken) is broken
    assert "open mesh used as it is" in caplog.text


def _ball_on_sheet(mesh: trimesh.Trimesh, drop: float = 0.6) -> float:
    """Where a compliant ball dropped onto ``mesh`` (welded) is after ``drop`` s: its centre z."""
    from pydrake.geometry import AddCompliantHydroelasticProperties, ProximityProperties, Sphere
    from pydrake.multibody.tree import SpatialInertia, UnitInertia

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.002,
                                                      contact_model="hydroelastic"), builder)
    add_mesh_object(plant, mesh)
    ball = plant.AddRigidBody("ball", plant.AddModelInstance("ball"),
                              SpatialInertia(0.05, np.zeros(3), UnitInertia.SolidSphere(0.01)))
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(0.005, 1e6, props)
    plant.RegisterCollisionGeometry(ball, RigidTransform(), Sphere(0.01), "ball", props)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(context)
    plant.SetFreeBodyPose(pc, ball, RigidTransform([0.0, 0.0, 0.03]))
    Simulator(diagram, context).AdvanceTo(drop)
    return float(plant.EvalBodyPoseInWorld(pc, ball).translation()[2])


def test_a_ball_dropped_on_the_back_of_an_open_sheet_rests_on_it(monkeypatch):
    """A square sheet whose normal points down (its front is underneath): the ball lands on
    its back. The sheet stops it; without the contact solid Drake's rigid hydroelastic
    surface pushes it on through (the fault the module fixes)."""
    square = back_up_square()
    assert square.face_normals[0, 2] < 0
    z = _ball_on_sheet(square)
    monkeypatch.setattr("drake_holegrasp.objects.in_plant.contact_solid", lambda mesh: mesh)
    z_raw = _ball_on_sheet(square)
    print(f"ball centre z after the drop: {z:.4f} on the sheet, {z_raw:.4f} on the raw mesh")
    assert 0.005 < z < 0.0125  # resting on the sheet's back (2 mm up), radius 1 cm
    assert z_raw < -0.01  # through the open mesh's back


def test_a_contact_on_the_back_of_an_open_sheet_gets_the_backs_normal():
    """The grip's epsilon reads its contacts' normals off the contact solid: a contact on the
    back of an open square pushes into the square from the back."""
    from drake_holegrasp.grasping.grasp_quality import contact_normals_from_mesh

    square = back_up_square()
    above = np.array([[0.01, 0.01, 0.003]])  # over the back (the face normal points down)
    _, raw = contact_normals_from_mesh(square, above)
    _, sheet = contact_normals_from_mesh(contact_solid(square), above)
    assert raw[0] @ [0, 0, 1] > 0.99  # the open mesh's inward normal: up, out of its back
    assert sheet[0] @ [0, 0, -1] > 0.99  # the sheet's: down, into it
