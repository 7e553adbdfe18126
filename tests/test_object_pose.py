"""The object turned into the world (objects.object_pose, ``--object-pose``): the rotations
are Drake's, the tilt is the least one, a ring stood on its rim is laid flat by its stable
pose and then rests on the table, and a turned input's points and mesh turn together."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from drake_holegrasp.errors import ObjectError
from drake_holegrasp.objects.object_pose import (
    object_pose,
    parse_object_pose,
    rpy_rotation,
    tilt_to_down,
)


def _turned(mesh: trimesh.Trimesh, R: np.ndarray) -> trimesh.Trimesh:
    X = np.eye(4)
    X[:3, :3] = R
    return mesh.copy().apply_transform(X)


def test_roll_pitch_yaw_is_drakes():
    from pydrake.math import RollPitchYaw

    rng = np.random.default_rng(3)
    for rpy in rng.uniform(-np.pi, np.pi, (20, 3)):
        drake = RollPitchYaw(*rpy).ToRotationMatrix().matrix()
        np.testing.assert_allclose(rpy_rotation(*rpy), drake, atol=1e-12)


def test_the_tilt_is_the_least_rotation_that_puts_a_direction_down():
    rng = np.random.default_rng(5)
    downs = np.vstack([rng.normal(size=(30, 3)), [[0, 0, 1], [0, 0, -1], [1e-14, 0, 1]]])
    for d in downs:
        R = tilt_to_down(d)
        unit = d / np.linalg.norm(d)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(R @ unit, [0, 0, -1], atol=1e-12)
        # its angle is the angle from d to -z: no spin about the vertical on top of it
        angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
        assert angle == pytest.approx(np.arccos(np.clip(-unit[2], -1, 1)), abs=1e-7)


def test_the_pose_forms_are_read_and_anything_else_is_refused_in_one_line():
    assert parse_object_pose("file") == "file"
    assert parse_object_pose(" stable ") == "stable"
    assert parse_object_pose("settled") == "settled"
    assert parse_object_pose("stable:02") == "stable:2"
    assert parse_object_pose("90,0,-30.5") == (90.0, 0.0, -30.5)
    for bad in ("upright", "stable:0", "stable:x", "90,0", "1,2,nan", ""):
        with pytest.raises(ObjectError) as err:
            parse_object_pose(bad)
        assert "R,P,Y" in str(err.value) and "\n" not in str(err.value)


def test_a_ring_stood_on_its_rim_is_laid_flat_by_its_stable_pose():
    """Over random tilts of the torus (its tube 2 x 0.03 m thick, its ring 0.26 m across),
    the most likely resting pose lays it flat, from its mesh and from a cloud of it alike; a
    rotation given keeps the file's pose where it says none."""
    from drake_holegrasp.objects import make_object

    torus = make_object("torus")
    thick = float(torus.extents[2])
    rng = np.random.default_rng(11)
    for rpy in rng.uniform(-np.pi, np.pi, (4, 3)):
        stood = _turned(torus, rpy_rotation(*rpy))
        for pose in (object_pose("stable", stood),
                     object_pose("stable", None, stood.sample(3000, seed=1))):
            laid = _turned(stood, pose.rotation)
            assert laid.extents[2] == pytest.approx(thick, abs=2e-3), pose.how
            assert "stable pose 1 of" in pose.how
        # the nearest resting pose too, the noisy cloud's hull facets (1e-4 of the drops
        # each) passed over
        cloud = stood.sample(3000, seed=2) + np.random.default_rng(2).normal(0, 0.002, (3000, 3))
        laid = _turned(stood, object_pose("settled", None, cloud).rotation)
        assert laid.extents[2] == pytest.approx(thick, abs=2e-3)
    assert object_pose("stable", torus).is_identity  # flat already: not turned at all
    assert object_pose((0.0, 0.0, 0.0), torus).is_identity
    assert object_pose("file", None).is_identity
    with pytest.raises(ObjectError, match="resting pose") as err:
        object_pose("stable:9", torus)
    # the poses there are, listed so a user can choose: flat either way up
    assert "1 (probability 0.50, turned 0 deg), 2 (probability 0.50, turned 180 deg)" in \
        str(err.value) and "\n" not in str(err.value)


def test_turned_by_its_stable_pose_the_ring_rests_on_the_table():
    from drake_holegrasp.config import table_under
    from drake_holegrasp.evaluation.rest import rest_on_table
    from drake_holegrasp.objects import make_object

    stood = _turned(make_object("torus"), rpy_rotation(np.pi / 2, 0.0, 0.0))
    laid = _turned(stood, object_pose("stable", stood).rotation)
    before = rest_on_table(stood, table_under(stood.vertices))
    after = rest_on_table(laid, table_under(laid.vertices))
    print(f"on its rim: turned {before.turned:.0f} deg; laid by its stable pose: moved "
          f"{1000 * after.moved:.2f} mm, turned {after.turned:.2f} deg")
    assert not before.rests and after.rests
    assert "--object-pose settled" in before.warning


def test_a_turned_input_turns_its_points_and_mesh_together():
    from drake_holegrasp.objects import resolve_input

    plain = resolve_input("cup", num_points=2100, seed=4)
    turned = resolve_input("cup", num_points=2100, seed=4, pose=(90.0, 0.0, 45.0))
    R = rpy_rotation(*np.radians([90.0, 0.0, 45.0]))
    np.testing.assert_allclose(turned.points, plain.points @ R.T, atol=1e-12)
    np.testing.assert_allclose(turned.mesh.vertices, plain.mesh.vertices @ R.T, atol=1e-12)
    np.testing.assert_allclose(turned.X_WO[:3, :3], R, atol=1e-12)
    doc = turned.to_json()["object_pose"]
    assert doc["how"] == "roll 90, pitch 0, yaw 45 deg" and np.allclose(doc["X_WO"],
                                                                         turned.X_WO)
    assert plain.pose.is_identity and plain.to_json()["object_pose"]["how"] == "as in the file"


def test_the_command_line_refuses_a_pose_it_cannot_read(tmp_path, capsys):
    from drake_holegrasp.cli import main

    with pytest.raises(SystemExit) as code:
        main(["loops", "torus", "--object-pose", "sideways", "--json", str(tmp_path / "l.json")])
    assert code.value.code == 2
    err = capsys.readouterr().err
    assert "--object-pose" in err and "R,P,Y" in err


def test_the_settled_pose_turns_just_the_objects_that_do_not_rest_as_their_files_have_them():
    """Two independent answers agree: the settled pose (quasi-static, from the convex hull)
    turns an object iff the rest simulation (hydroelastic, 2 s on the table) sees it move,
    and turned, it rests. On the 31 benchmark objects they agree on all 31 (three turned:
    pybullet's torus 90 deg, the hoop and the handlebar 6 deg); the handlebar, a round bar,
    still rolls 2.8 mm after its turn (the hull's facets are not its round contact) and is
    left out here with the slow ones; these four take about 6 s."""
    from drake_holegrasp.config import table_under
    from drake_holegrasp.evaluation.rest import rest_on_table
    from drake_holegrasp.objects.caging_set import benchmark_objects, load_benchmark_mesh

    objects = {o.name: o for o in benchmark_objects()}
    for name in ("torus_pb", "hoop_mw", "window_frame_mw", "plate_with_hole_rs"):
        mesh = load_benchmark_mesh(objects[name])
        pose = object_pose("settled", mesh)
        as_filed = rest_on_table(mesh, table_under(mesh.vertices))
        turned = _turned(mesh, pose.rotation)
        settled = rest_on_table(turned, table_under(turned.vertices))
        print(f"{name}: {pose.how}; as filed rests {as_filed.rests}, settled moves "
              f"{1000 * settled.moved:.2f} mm")
        assert pose.is_identity == as_filed.rests, name
        assert settled.rests, name
