"""The empty-disc test: which loops go round a hole, how wide, and whether a finger fits."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_share

from drake_holegrasp.grasping.hypotheses import graspable_loops
from drake_holegrasp.hand import FINGER_THICKNESS
from drake_holegrasp.objects import EXPECTED_HOLES, make_object, sample_surface
from drake_holegrasp.topology import compute_loops
from drake_holegrasp.topology.holes import hole_evidence, spanning_fan_samples


def _annulus(inner: float, outer: float, n: int, seed: int = 0) -> np.ndarray:
    """Area-uniform points on a flat annulus in the xy-plane."""
    rng = np.random.default_rng(seed)
    r = np.sqrt(rng.uniform(inner**2, outer**2, n))
    t = rng.uniform(0, 2 * np.pi, n)
    return np.stack([r * np.cos(t), r * np.sin(t), 0 * t], axis=1)


def test_the_aperture_of_a_round_hole_is_its_radius():
    pts = _annulus(0.04, 0.07, 3000)
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    loop = 0.045 * np.stack([np.cos(t), np.sin(t), 0 * t], axis=1)
    (ev,) = hole_evidence(pts, [loop], samples=2000)
    # The largest empty ball on the disc is centred at the middle: the hole's radius, less
    # the sampling's gap at the rim.
    assert 0.04 - 3 * ev.spacing < ev.aperture <= 0.04 + 1e-3
    assert ev.ratio > 10


def test_the_fan_spans_the_loop():
    t = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    loop = np.stack([np.cos(t), np.sin(t), 0 * t], axis=1)
    disc = spanning_fan_samples(loop, 5000, np.random.default_rng(0))
    assert np.abs(disc[:, 2]).max() == 0 and np.linalg.norm(disc, axis=1).max() <= 1 + 1e-12
    assert np.linalg.norm(disc, axis=1).mean() == pytest.approx(np.cos(np.pi / 12) * 2 / 3,
                                                                rel=0.03)


@pytest.mark.parametrize("name,scale", [("chair", 1.6), ("cup", 1.6), ("cup_no_handle", 1.6),
                                        ("cup", 2.0)])
def test_default_loops_are_the_holes_of_large_sparse_objects(name, scale):
    # Persistence cannot tell these tears from holes with any one ratio; the empty-disc test
    # can (benchmarks/hole_tests.py measures it over sizes and seeds).
    mesh, genus, outcomes = make_object(name, scale), EXPECTED_HOLES[name], []
    for seed in range(5):
        result = compute_loops(sample_surface(mesh, 2100, 0.003, seed), max_edge=0.04)
        raw = compute_loops(sample_surface(mesh, 2100, 0.003, seed), max_edge=0.04, holes="all")
        outcomes.append(len(result.loops) == genus)
        assert result.tears == len(raw.loops) - len(result.loops)
        if result.loops:
            print(f"  seed {seed}: weakest hole at {min(lp.hole.ratio for lp in result.loops):.1f}"
                  f" x spacing; strongest tear at "
                  f"{max([lp.hole.ratio for lp in raw.loops if lp.hole.ratio < 3.5] or [0]):.1f}")
    assert_share(outcomes, 0.8, f"{name} x{scale}: clouds whose loops are its {genus} hole(s)")


def test_every_loop_reports_its_hole_in_json():
    doc = compute_loops(sample_surface(make_object("cup"), 2100, 0.003, 0), max_edge=0.04).to_json()
    (loop,) = doc["loops"]
    assert loop["hole"]["aperture"] > 0.04 and loop["hole"]["ratio"] > 3.5
    assert doc["holes"] == "holes" and doc["dropped_tears"] == 0


def test_a_hole_too_small_for_a_finger_is_rejected_with_its_reason():
    v = graspable_loops([0.3, 0.3], 0.1, apertures=[0.05, 0.006], spacing=0.005,
                        num_points=2000, finger_thickness=FINGER_THICKNESS)
    assert v[0].accepted and v[0].graspable is True
    assert not v[1].accepted and v[1].graspable is False
    assert "too small for a finger" in v[1].reason


def test_a_cloud_too_sparse_to_tell_is_unknown_with_the_points_needed():
    spacing = 2 * FINGER_THICKNESS
    (v,) = graspable_loops([0.5], 0.1, apertures=[0.1], spacing=spacing, num_points=500,
                           finger_thickness=FINGER_THICKNESS)
    assert v.accepted and v.graspable == "unknown"
    assert "about 2000 points would be needed" in v.reason
