"""Object models as input: SDFormat and URDF files read with Drake's Parser (collision
geometry in the model frame, package:// paths, mass), and their errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import RING_URDF

from drake_holegrasp.cli import main
from drake_holegrasp.errors import InputFileError
from drake_holegrasp.objects import make_object, resolve_input
from drake_holegrasp.objects.models import load_object_model

SDF = """<?xml version="1.0"?>
<sdf version="1.9">
  <model name="ring_on_a_post">
    <link name="body">
      <inertial><mass>0.35</mass></inertial>
      <collision name="ring">
        <pose>0 0 0.2 0 0 0</pose>
        <geometry><mesh><uri>package://rings/torus.obj</uri><scale>2 2 2</scale></mesh></geometry>
      </collision>
      <collision name="post">
        <pose>0 0 0.05 0 0 0</pose>
        <geometry><box><size>0.02 0.02 0.1</size></box></geometry>
      </collision>
      <visual name="v"><geometry><sphere><radius>0.5</radius></sphere></geometry></visual>
    </link>
  </model>
</sdf>
"""


PACKAGE_XML = """<?xml version="1.0"?>
<package format="2"><name>rings</name><version>0.0.1</version><description>test</description>
<maintainer email="a@b.c">t</maintainer><license>MIT</license></package>
"""


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    root = tmp_path_factory.mktemp("models")
    torus = make_object("torus")
    (root / "package.xml").write_text(PACKAGE_XML)
    torus.export(root / "torus.obj")
    (root / "ring.sdf").write_text(SDF)
    mm = make_object("torus")
    mm.apply_scale(1000.0)
    mm.export(root / "torus_mm.obj")
    (root / "ring.urdf").write_text(RING_URDF)
    return root, torus.extents


def test_sdf_collision_geometry_package_uri_scale_and_mass(models):
    root, extents = models
    model = load_object_model(root / "ring.sdf")
    assert model.geometries == 2 and model.mass == pytest.approx(0.35)
    lo, hi = model.mesh.bounds
    # The ring (x2) sits 0.2 m up, above a 10 cm post.
    assert hi[2] == pytest.approx(0.2 + extents[2], abs=1e-6)
    assert lo[2] == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(hi[:2] - lo[:2], 2 * extents[:2], atol=1e-6)


def test_urdf_model_with_a_millimetre_mesh_gives_the_torus_loop(models, tmp_path):
    root, extents = models
    src = resolve_input(str(root / "ring.urdf"), 2100, 0.002)
    assert src.kind == "model" and src.mass == pytest.approx(0.2)
    np.testing.assert_allclose(sorted(src.mesh.extents), sorted(extents), atol=1e-6)
    out = tmp_path / "loops.json"
    assert main(["loops", str(root / "ring.urdf"), "--noise", "0.002", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["betti"][1] == 1 and doc["input"]["mass"] == pytest.approx(0.2)


def test_model_errors_exit_2_with_one_line(models, tmp_path, capsys):
    root, _ = models
    no_collision = root / "empty.sdf"  # beside package.xml
    no_collision.write_text(SDF.replace("<collision", "<visual").replace("</collision>",
                                                                          "</visual>"))
    unresolved = tmp_path / "lost.sdf"
    unresolved.write_text(SDF)  # no package.xml beside it
    for path, message in ((no_collision, "no collision geometry"),
                          (unresolved, "--package-path")):
        assert main(["loops", str(path)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
    # The package found through --package-path instead.
    assert main(["loops", str(unresolved), "--package-path", str(root.parent)]) == 0
    with pytest.raises(InputFileError, match="no such folder"):
        load_object_model(unresolved, ["/nonexistent/folder"])


def test_a_relative_model_path_beside_its_package_xml_is_read(models, monkeypatch):
    root, _ = models
    monkeypatch.chdir(root)
    model = load_object_model("ring.sdf")  # package://rings resolves through ./package.xml
    assert model.geometries == 2


def test_a_mesh_outside_the_models_folder_is_reported_or_refused(models, tmp_path, caplog):
    root, _ = models
    inside = tmp_path / "model"
    inside.mkdir()
    (inside / "ring.urdf").write_text(RING_URDF.replace('filename="torus_mm.obj"',
                                                   f'filename="{root / "torus_mm.obj"}"'))
    with caplog.at_level("WARNING"):
        load_object_model(inside / "ring.urdf")
    assert "lies outside the model's folder" in caplog.text
    with pytest.raises(InputFileError, match="refused by --strict-paths"):
        load_object_model(inside / "ring.urdf", strict_paths=True)
    load_object_model(root / "ring.urdf", strict_paths=True)  # its own folder: fine
