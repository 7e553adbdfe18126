"""The benchmark's object set: what the manifest promises about every file."""

from __future__ import annotations

import numpy as np
import pytest

from drake_holegrasp.errors import InputFileError, UnknownObjectError
from drake_holegrasp.objects.caging_set import (
    BENCHMARK_DIR,
    benchmark_object,
    benchmark_objects,
    file_sha256,
    load_benchmark_mesh,
)

OBJECTS = benchmark_objects()


def test_the_set_has_30_objects_from_3_packages_at_most_10_procedural():
    assert len(OBJECTS) >= 30, len(OBJECTS)
    assert len({o.dist for o in OBJECTS}) >= 3
    assert sum(o.procedural for o in OBJECTS) <= 10
    assert len({o.name for o in OBJECTS}) == len(OBJECTS)
    assert len({o.sha256 for o in OBJECTS}) == len(OBJECTS)  # no file twice


@pytest.mark.parametrize("obj", OBJECTS, ids=[o.name for o in OBJECTS])
def test_each_file_is_its_sources_with_a_hole_and_a_licence(obj):
    path = BENCHMARK_DIR / obj.file
    assert file_sha256(path) == obj.sha256
    assert obj.licence.split()[0] in ("MIT", "zlib", "CC-BY-SA-3.0")
    assert obj.version and obj.path and obj.why
    assert obj.genus_voxel >= 1  # an independent computation says it has a loop
    if obj.genus_euler is not None:
        assert obj.genus_euler >= 0
    mesh = load_benchmark_mesh(obj)
    np.testing.assert_allclose(mesh.extents, obj.extents_m, atol=1e-3)
    assert 0.01 < mesh.extents.max() < 3.0  # metres, at a graspable object's size


def test_a_changed_file_and_an_unknown_name_are_refused(tmp_path, monkeypatch):
    obj = OBJECTS[0]
    import drake_holegrasp.objects.caging_set as bs

    copy = tmp_path / obj.file
    copy.parent.mkdir(parents=True)
    copy.write_bytes((BENCHMARK_DIR / obj.file).read_bytes() + b"\n")
    monkeypatch.setattr(bs, "BENCHMARK_DIR", tmp_path)
    with pytest.raises(InputFileError, match="SHA-256"):
        load_benchmark_mesh(obj)
    with pytest.raises(UnknownObjectError, match="known"):
        benchmark_object("no_such_object")


def test_a_missing_manifest_says_how_to_collect(tmp_path):
    with pytest.raises(InputFileError, match="make collect-objects"):
        benchmark_objects(tmp_path / "manifest.json")
