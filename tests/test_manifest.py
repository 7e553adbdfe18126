"""A manifest of your own objects (issue 40): each with its units, scale, mass or density and
name, run by batch; every problem refused before any work, one line each, naming the entry."""

from __future__ import annotations

import csv
import json

import pytest

from drake_holegrasp.cli import main
from drake_holegrasp.errors import InputFileError
from drake_holegrasp.procedure1.manifest import ObjectEntry, load_manifest


@pytest.fixture
def cup_mm(tmp_path):
    from drake_holegrasp.objects import make_object

    mesh = make_object("cup")
    mesh.apply_scale(1000.0)
    mesh.export(tmp_path / "cup_mm.stl")
    return tmp_path / "cup_mm.stl"


def test_a_manifest_reads_files_relative_to_itself_and_names_built_ins(tmp_path, cup_mm):
    (tmp_path / "set.yaml").write_text(
        "objects:\n  - {file: cup_mm.stl, units: mm, mass: 0.3, name: my_cup, pose: stable}\n"
        "  - {file: torus, density: 800, pose: [90, 0, 15]}\n")
    entries = load_manifest(tmp_path / "set.yaml")
    assert entries == [ObjectEntry(str(cup_mm), "my_cup", "mm", 1.0, 0.3, None, "stable"),
                       ObjectEntry("torus", "torus", None, 1.0, None, 800.0,
                                   (90.0, 0.0, 15.0))]


def test_every_problem_is_refused_at_once_one_line_each(tmp_path, cup_mm, capsys):
    (tmp_path / "bad.yaml").write_text(
        "objects:\n  - {file: missing.stl}\n  - {file: cup_mm.stl, units: furlong}\n"
        "  - {file: torus, mass: -1, colour: red}\n"
        "  - {file: cup_mm.stl, name: torus, pose: sideways}\n"
        "  - {file: torus, units: mm, mass: 1, density: 2}\n")
    with pytest.raises(InputFileError) as err:
        load_manifest(tmp_path / "bad.yaml")
    lines = str(err.value).splitlines()
    expected = ["entry 1 (missing.stl): no such file", "entry 2 (cup_mm.stl): units 'furlong'",
                "entry 3 (torus): unknown key 'colour'", "entry 3 (torus): mass must be a "
                "positive number", "entry 5 (torus): built-in and third-party objects are in "
                "metres", "entry 5 (torus): mass and density both given",
                "entry 4 (cup_mm.stl): object pose 'sideways' is not one I read",
                "the name torus is used by 3 entries"]
    assert len(lines) == len(expected)
    for want in expected:
        assert sum(want in line for line in lines) == 1, (want, lines)
    assert main(["batch", "--manifest", str(tmp_path / "bad.yaml"), "--out",
                 str(tmp_path / "out")]) == 2
    printed = capsys.readouterr().err.splitlines()
    assert len(printed) == len(expected) and all(ln.startswith("holegrasp: error: manifest ")
                                                 for ln in printed)
    assert not (tmp_path / "out" / "summary.csv").exists()  # nothing ran


@pytest.mark.parametrize("text, message", [
    ("objects: []\n", "one key, objects"),
    ("things: [{file: torus}]\n", "one key, objects"),
    ("objects: [torus]\n", "expected a mapping"),
    ("objects: [{name: x}]\n", "no file"),
    ("objects: [{file: torus, scale: .nan}]\n", "scale must be a positive number"),
])
def test_a_manifest_of_the_wrong_shape_says_what_it_needs(tmp_path, text, message):
    (tmp_path / "m.yaml").write_text(text)
    with pytest.raises(InputFileError, match=message):
        load_manifest(tmp_path / "m.yaml")


def test_batch_runs_a_manifest_with_each_objects_units_and_mass(tmp_path, cup_mm):
    (tmp_path / "set.yaml").write_text(
        "objects:\n  - {file: cup_mm.stl, units: mm, mass: 0.3, name: my_cup}\n")
    out = tmp_path / "out"
    assert main(["batch", "torus", "--manifest", str(tmp_path / "set.yaml"), "--out", str(out),
                 "--max-hypotheses", "1", "--workers", "1", "--max-time", "2",
                 # what is read is the test: no search, grip or score to wait through
                 "--no-grasp-search", "--no-force-closure", "--finish", "controller",
                 "--no-score"]) == 0
    rows = {r["object"]: r for r in csv.DictReader((out / "summary.csv").open())}
    assert set(rows) == {"torus", "my_cup"} and rows["my_cup"]["units"] == "mm"
    assert float(rows["my_cup"]["scale"]) == pytest.approx(0.001)
    doc = json.loads((out / "my_cup" / "hypotheses.json").read_text())
    assert doc["config"]["test"]["object_mass"] == pytest.approx(0.3)
