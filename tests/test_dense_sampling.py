"""A mesh input is sampled to show its holes: as many points as the cloud's own scale needs
so that no hole a finger passes is filled (objects.sampling.sample_to_show_holes)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from drake_holegrasp.cli import main
from drake_holegrasp.hand import FINGER_THICKNESS
from drake_holegrasp.objects import make_object, resolve_input
from drake_holegrasp.objects.sampling import (
    DEFAULT_FINGER_THICKNESS,
    DEFAULT_POINTS,
    SamplingParams,
    sample_to_show_holes,
)
from drake_holegrasp.topology.scale import smallest_hole, spacing_max_edge


def test_the_default_finger_is_the_hands():
    assert DEFAULT_FINGER_THICKNESS == FINGER_THICKNESS
    assert SamplingParams().points is None  # the rule, unless a count is given


@pytest.mark.parametrize("name,scale", [("torus", 1.0), ("cup", 1.0), ("chair", 0.6),
                                        ("scissors", 1.6)])
def test_the_rules_cloud_shows_every_finger_sized_hole(name, scale):
    # The property the count is chosen for, checked on the cloud itself, over seeds and
    # noises: its own scale's smallest visible hole is no wider than the finger.
    mesh = make_object(name, scale)
    for seed, noise in ((0, 0.0), (1, 0.003), (2, 0.003)):
        dense = sample_to_show_holes(mesh, FINGER_THICKNESS, noise, seed)
        assert dense.count == len(dense.points) >= DEFAULT_POINTS
        assert dense.shows_finger_holes
        assert smallest_hole(spacing_max_edge(dense.points)) <= FINGER_THICKNESS + 1e-12
        assert str(dense.count) in dense.why


def test_the_count_follows_the_area_and_the_finger():
    # The scale falls as 1 / sqrt(N): an object twice as large needs about four times the
    # points, a finger twice as thick about a quarter (never under the paper's 2100).
    small = sample_to_show_holes(make_object("chair", 0.6), FINGER_THICKNESS, 0.0, 0).count
    large = sample_to_show_holes(make_object("chair", 1.2), FINGER_THICKNESS, 0.0, 0).count
    print(f"  chair x0.6: {small} points, x1.2: {large} ({large / small:.2f} x)")
    assert 3.0 < large / small < 5.5
    thick = sample_to_show_holes(make_object("chair", 1.2), 2 * FINGER_THICKNESS, 0.0, 0)
    assert thick.count < large / 2.5 and thick.shows_finger_holes
    tiny = sample_to_show_holes(make_object("cup", 0.4), FINGER_THICKNESS, 0.0, 0)
    assert tiny.count == DEFAULT_POINTS and "the default" in tiny.why


def test_the_cap_or_a_given_count_is_kept_and_says_what_it_may_miss(caplog):
    mesh = make_object("chair", 1.6)
    dense = sample_to_show_holes(mesh, FINGER_THICKNESS, 0.0, 0, cap=5000)
    assert dense.count == 5000 and not dense.shows_finger_holes
    assert "the cap" in dense.why and f"{dense.smallest_hole:.3f}" in dense.why
    needed = int(dense.why.split("about ")[1].split()[0])
    assert needed > 5000
    fuller = sample_to_show_holes(mesh, FINGER_THICKNESS, 0.0, 0, start=needed, given=True)
    assert fuller.count == needed and fuller.shows_finger_holes  # the estimate suffices
    with caplog.at_level("WARNING"):
        src = resolve_input("chair", 2100, scale=1.6)
    assert len(src.points) == 2100 and src.shows_finger_holes is False
    assert "(as given): holes narrower" in caplog.text and "points would show" in caplog.text


def test_resolve_input_says_how_it_sampled(tmp_path):
    given = resolve_input("cup", 500)
    assert len(given.points) == 500 and given.sampling.startswith("500 points (as given")
    src = resolve_input("chair", noise=0.003)
    assert len(src.points) > DEFAULT_POINTS and "finger passes" in src.sampling
    assert src.to_json()["sampling"] == src.sampling
    capped = resolve_input("chair", points_cap=3000)
    assert len(capped.points) == 3000 and "the cap" in capped.sampling
    path = tmp_path / "cloud.npy"
    np.save(path, src.points[:3000])
    assert resolve_input(str(path)).sampling is None  # a cloud is used as it is


def test_the_loops_command_records_the_count(tmp_path, capsys):
    out = tmp_path / "loops.json"
    assert main(["loops", "chair", "--scale", "0.6", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    doc = json.loads(out.read_text())["input"]
    assert doc["points"] > DEFAULT_POINTS and f"sampled {doc['sampling']}" in printed
    assert main(["loops", "chair", "--scale", "0.6", "--points", "2100", "--json",
                 str(out)]) == 0
    assert json.loads(out.read_text())["input"]["points"] == 2100


def test_a_count_that_tears_the_surface_is_backed_off():
    # Noise-free, the big cup's 40,000-point scale comes down to its wall's thickness and
    # the complex tears into thousands of classes; the rule halves back until it does not.
    from drake_holegrasp.objects.sampling import TORN_CLASSES
    from drake_holegrasp.topology.scale import filtered_delaunay

    dense = sample_to_show_holes(make_object("cup_no_handle", 2.0), FINGER_THICKNESS, 0.0, 0)
    classes = filtered_delaunay(dense.points).betti[1]
    print(f"  {dense.why}; kept {classes} classes")
    assert DEFAULT_POINTS < dense.count < 40_000 and classes <= TORN_CLASSES
    assert "tore the surface" in dense.why
