"""Inputs as robotics users have them: meshes in millimetres, any input scaled, PCL files
from a sensor with NaNs, voxel downsampling; each checked by extents in metres or by the
loop count, and every bad value exits with code 2 and one line."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from drake_holegrasp.cli import main
from drake_holegrasp.errors import InputFileError, ObjectError
from drake_holegrasp.objects import make_object, resolve_input, sample_surface


@pytest.fixture(scope="module")
def torus_mm(tmp_path_factory):
    path = tmp_path_factory.mktemp("mm") / "torus_mm.stl"
    mesh = make_object("torus")
    mesh.apply_scale(1000.0)  # the file in millimetres, as most STL files are
    mesh.export(path)
    return path, make_object("torus").extents


def test_mesh_in_millimetres_is_refused_without_units_and_read_with_them(torus_mm):
    path, extents_m = torus_mm
    with pytest.raises(ObjectError, match="looks like millimetres: pass --units mm"):
        resolve_input(str(path), 500)
    src = resolve_input(str(path), 500, units="mm")
    np.testing.assert_allclose(src.mesh.extents, extents_m, rtol=1e-6)
    assert src.scale == pytest.approx(0.001) and src.units == "mm"
    doubled = resolve_input(str(path), 500, units="mm", scale=2.0)
    np.testing.assert_allclose(doubled.mesh.extents, 2 * extents_m, rtol=1e-6)


def test_scale_applies_to_third_party_objects():
    small = resolve_input("mug_pybullet", 300)
    large = resolve_input("mug_pybullet", 300, scale=2.0)
    np.testing.assert_allclose(large.mesh.extents, 2 * small.mesh.extents, rtol=1e-9)


def test_pcd_from_a_sensor_in_mm_with_nans_gives_the_torus_loop(tmp_path, capsys):
    from pypcd4 import Encoding, PointCloud

    pts = sample_surface(make_object("torus"), 2100, 0.002, seed=0) * 1000.0
    organised = np.full((3150, 3), np.nan)  # every third pixel without depth
    organised[np.arange(3150) % 3 != 2] = pts
    path = tmp_path / "view.pcd"
    PointCloud.from_xyz_points(organised.astype(np.float32)).save(
        str(path), encoding=Encoding.BINARY)
    out = tmp_path / "loops.json"
    assert main(["loops", str(path), "--units", "mm", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["betti"][1] == 1 and len(doc["loops"]) == 1
    assert doc["input"]["units"] == "mm" and doc["input"]["scale"] == pytest.approx(0.001)
    assert doc["input"]["points"] == int(np.isfinite(organised).all(1).sum())


def test_voxel_and_max_points_reduce_the_cloud(tmp_path):
    pts = sample_surface(make_object("torus"), 6000, 0.0, seed=0)
    path = tmp_path / "dense.npy"
    np.save(path, pts)
    voxel = resolve_input(str(path), voxel=0.01)
    assert 300 < len(voxel.points) < len(pts)
    capped = resolve_input(str(path), max_points=2000, seed=1)
    assert len(capped.points) == 2000
    out = tmp_path / "loops.json"
    assert main(["loops", str(path), "--voxel", "0.006", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["betti"][1] == 1


@pytest.mark.parametrize("argv, message", [
    (["--units", "inch"], "invalid choice: 'inch'"),
    (["--scale", "0"], "--scale: must be a positive number"),
    (["--voxel", "-1"], "--voxel: must be a positive number"),
    (["--max-points", "0"], "must be positive"),
])
def test_bad_input_options_exit_2(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["loops", "torus", *argv])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_mm_mesh_without_units_exits_2_with_the_hint(torus_mm, capsys):
    assert main(["loops", str(torus_mm[0])]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pass --units mm" in err[0]


def test_a_mesh_with_nan_vertices_is_refused_in_one_line(tmp_path):
    import struct

    from drake_holegrasp.objects import load_mesh

    mesh = trimesh.creation.icosphere(2, radius=0.05)
    path = tmp_path / "damaged.stl"
    mesh.export(path)
    raw = bytearray(path.read_bytes())
    # Binary STL: 80-byte header, count, then 50 bytes per face (normal, 3 vertices, attr).
    for face in range(0, len(mesh.faces), 3):
        struct.pack_into("<f", raw, 84 + 50 * face + 12, float("nan"))
    path.write_bytes(bytes(raw))
    with pytest.raises(InputFileError, match="vertices are NaN or infinite") as err:
        load_mesh(path)
    assert "\n" not in str(err.value)
