"""Built-in objects: watertight, the genus they claim, the paper's loop counts."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_share

from drake_holegrasp.objects import (
    BUILTIN_OBJECTS,
    EXPECTED_HOLES,
    THIRD_PARTY_OBJECTS,
    load_mesh,
    load_point_cloud,
    load_third_party,
    make_object,
    resolve_input,
    sample_surface,
)
from drake_holegrasp.topology import InputFileError, compute_loops

PAPER_LOOPS = {"chair": 7, "scissors": 2, "double_torus": 2, "toy": 1, "cup": 1}


@pytest.mark.parametrize("name", sorted(BUILTIN_OBJECTS))
def test_objects_are_watertight_with_expected_genus(name):
    mesh = make_object(name)
    assert mesh.is_watertight and mesh.is_volume
    assert (2 - mesh.euler_number) // 2 == EXPECTED_HOLES[name]


# A count claim over seeds, not of one sample: the paper's loop counts at its settings come
# out on at least 70 % of 10 clouds (measured over 20 seeds: chair 17, scissors 19, the
# others 20; the misses are one extra tear).
LOOP_COUNT_SEEDS = range(10)


@pytest.mark.parametrize("name", sorted(PAPER_LOOPS))
def test_paper_loop_counts_at_2100_points_and_3mm_noise(name):
    mesh = make_object(name)
    outcomes = []
    for seed in LOOP_COUNT_SEEDS:
        result = compute_loops(sample_surface(mesh, 2100, noise=0.003, seed=seed), max_edge=0.04)
        assert result.complex.betti[0] == 1
        outcomes.append(len(result.loops) == PAPER_LOOPS[name])
    assert_share(outcomes, 0.7, f"{name}: clouds with the paper's {PAPER_LOOPS[name]} loop(s)")


def test_genus_zero_cup_has_no_loop():
    pts = sample_surface(make_object("cup_no_handle"), 2100, 0.003, seed=0)
    assert compute_loops(pts).loops == []


def test_scale_scales_extents():
    a, b = make_object("torus"), make_object("torus", 0.5)
    np.testing.assert_allclose(b.extents, 0.5 * a.extents, rtol=1e-9)
    with pytest.raises(ValueError):
        make_object("torus", -1)


def test_sampling_is_seeded():
    mesh = make_object("cup")
    a = sample_surface(mesh, 500, 0.003, seed=4)
    np.testing.assert_array_equal(a, sample_surface(mesh, 500, 0.003, seed=4))
    assert not np.array_equal(a, sample_surface(mesh, 500, 0.003, seed=5))
    assert a.shape == (500, 3)


def test_file_round_trips(tmp_path):
    mesh = make_object("torus")
    pts = sample_surface(mesh, 300, 0.0, seed=0)
    np.save(tmp_path / "c.npy", pts)
    np.savetxt(tmp_path / "c.xyz", pts)
    np.savetxt(tmp_path / "c.txt", pts, delimiter=",")
    import trimesh

    trimesh.PointCloud(pts).export(tmp_path / "c.ply")
    for ext in ("npy", "xyz", "txt", "ply"):
        np.testing.assert_allclose(load_point_cloud(tmp_path / f"c.{ext}"), pts, atol=1e-6)
    for ext in ("obj", "stl", "ply"):
        mesh.export(tmp_path / f"m.{ext}")
        loaded = load_mesh(tmp_path / f"m.{ext}")
        assert loaded.is_watertight
        res = resolve_input(str(tmp_path / f"m.{ext}"), 200, 0.0, 0)
        assert res.kind == "mesh" and res.points.shape == (200, 3)
    assert resolve_input(str(tmp_path / "c.ply")).kind == "points"


def test_bad_files(tmp_path):
    with pytest.raises(InputFileError, match="no such file"):
        resolve_input(str(tmp_path / "missing.npy"))
    (tmp_path / "x.foo").write_text("1 2 3")
    with pytest.raises(InputFileError, match="unknown file type"):
        resolve_input(str(tmp_path / "x.foo"))
    (tmp_path / "bad.npy").write_text("not numpy")
    with pytest.raises(InputFileError, match="could not read"):
        load_point_cloud(tmp_path / "bad.npy")
    np.save(tmp_path / "flat.npy", np.zeros((5, 2)))
    with pytest.raises(InputFileError, match="shape"):
        load_point_cloud(tmp_path / "flat.npy")
    (tmp_path / "bad.obj").write_text("this is not an obj file\n")
    with pytest.raises(InputFileError):
        load_mesh(tmp_path / "bad.obj")
    with pytest.raises(KeyError, match="built-in objects are"):
        make_object("teapot")


# Loops at 2100 points, 0.3 cm noise, 4 cm edges: the solid's holes. (The pybullet torus
# at 22.5 cm is a hollow shell at 4 cm; its void is filled, so its tube's meridian goes.)
THIRD_PARTY_LOOPS = {"mug_pybullet": 1, "torus_pybullet": 1, "hoop_metaworld": 1,
                     "peg_ring_metaworld": 1, "window_frame_metaworld": 1,
                     "button_ring_metaworld": 1}


@pytest.mark.parametrize("name", sorted(THIRD_PARTY_OBJECTS))
def test_third_party_objects_load_at_their_stated_scale_with_their_holes(name):
    mesh = load_third_party(name)
    assert 0.05 < mesh.extents.max() < 0.6  # metres, at the stated scale
    pts = sample_surface(mesh, 2100, noise=0.003, seed=0)
    result = compute_loops(pts, max_edge=0.04, max_segment=0.015)
    assert len(result.loops) == THIRD_PARTY_LOOPS[name], result.complex.betti
    # The longest bar of the barcode lives well past its birth: a real hole, not a tear.
    bars = [lp.persistence[1] / lp.persistence[0] for lp in result.loops]
    assert max(bars) > 1.4


def test_third_party_object_needs_its_package(monkeypatch):
    from drake_holegrasp.objects import third_party

    monkeypatch.setattr(third_party.importlib.util, "find_spec", lambda name: None)
    with pytest.raises(InputFileError, match="pip install"):
        load_third_party("hoop_metaworld")
    with pytest.raises(KeyError, match="known"):
        load_third_party("no_such_object")
