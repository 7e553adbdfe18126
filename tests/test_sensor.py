"""Sensor-style clouds: .pcd files (ASCII and binary), NaNs, voxel grid, subsampling."""

from __future__ import annotations

import numpy as np
import pytest

from drake_holegrasp.errors import InputFileError, PointCloudError
from drake_holegrasp.objects.sensor import finite_points, load_pcd, subsample, voxel_downsample


def _write_pcd(path, xyz, encoding):
    from pypcd4 import Encoding, PointCloud

    cloud = PointCloud.from_xyz_points(xyz.astype(np.float32))
    cloud.save(str(path), encoding={"ascii": Encoding.ASCII, "binary": Encoding.BINARY,
                                    "compressed": Encoding.BINARY_COMPRESSED}[encoding])


@pytest.mark.parametrize("encoding", ["ascii", "binary", "compressed"])
def test_pcd_round_trip_keeps_nans_for_finite_points(tmp_path, encoding):
    rng = np.random.default_rng(0)
    xyz = rng.normal(size=(500, 3))
    xyz[::7] = np.nan  # an organised cloud's pixels without depth
    path = tmp_path / f"cloud_{encoding}.pcd"
    _write_pcd(path, xyz, encoding)
    read = load_pcd(path)
    assert read.shape == (500, 3)
    np.testing.assert_allclose(read[np.isfinite(xyz).all(1)],
                               xyz[np.isfinite(xyz).all(1)], rtol=1e-6)
    finite = finite_points(read, path.name)
    assert len(finite) == 500 - len(range(0, 500, 7))


def test_unreadable_pcd_is_named(tmp_path):
    bad = tmp_path / "bad.pcd"
    bad.write_text("hello\n")
    with pytest.raises(InputFileError, match="bad.pcd: not a readable .pcd file"):
        load_pcd(bad)


def test_voxel_downsample_against_a_dictionary():
    rng = np.random.default_rng(1)
    pts = rng.uniform(0, 0.1, (3000, 3))
    size = 0.01
    got = voxel_downsample(pts, size)
    cells: dict = {}
    lo = pts.min(axis=0)
    for p in pts:
        cells.setdefault(tuple(np.floor((p - lo) / size).astype(int)), []).append(p)
    expected = np.array([np.mean(v, axis=0) for v in cells.values()])  # insertion order
    np.testing.assert_allclose(got, expected, atol=1e-12)
    with pytest.raises(PointCloudError, match="voxel size must be positive"):
        voxel_downsample(pts, 0.0)


def test_subsample_is_seeded_and_ordered():
    pts = np.arange(300.0).reshape(100, 3)
    a, b = subsample(pts, 10, seed=3), subsample(pts, 10, seed=3)
    np.testing.assert_array_equal(a, b)
    assert len(a) == 10 and np.all(np.diff(a[:, 0]) > 0)
    assert subsample(pts, 500) is pts


@pytest.mark.parametrize("encoding", ["ascii", "binary"])
def test_a_pcd_whose_header_and_data_disagree_is_refused(tmp_path, encoding):
    path = tmp_path / f"cut_{encoding}.pcd"
    _write_pcd(path, np.random.default_rng(1).normal(size=(50, 3)), encoding)
    raw = path.read_bytes()
    if encoding == "ascii":
        lines = raw.splitlines(keepends=True)
        path.write_bytes(b"".join(lines[:-5]))  # five rows lost
    else:
        path.write_bytes(raw[:-12 * 5])  # cut short by five points
    with pytest.raises(InputFileError, match="header and data disagree") as err:
        load_pcd(path)
    assert "\n" not in str(err.value)
    # A POINTS count that the header's own WIDTH x HEIGHT contradicts.
    _write_pcd(path, np.random.default_rng(1).normal(size=(50, 3)), "ascii")
    text = path.read_text().replace("WIDTH 50", "WIDTH 60")
    path.write_text(text)
    with pytest.raises(InputFileError, match="WIDTH x HEIGHT = 60 but POINTS = 50|disagree"):
        load_pcd(path)
