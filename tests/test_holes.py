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


def _capsule(radius: float, length: float, n: int, seed: int = 0) -> np.ndarray:
    """Area-uniform points on a closed tube along x (a cylinder with hemispherical caps)."""
    rng = np.random.default_rng(seed)
    side, cap = 2 * np.pi * radius * length, 4 * np.pi * radius**2
    k = int(round(n * side / (side + cap)))
    x = rng.uniform(-length / 2, length / 2, k)
    t = rng.uniform(0, 2 * np.pi, k)
    tube = np.stack([x, radius * np.cos(t), radius * np.sin(t)], axis=1)
    ends = rng.normal(size=(n - k, 3))
    ends = radius * ends / np.linalg.norm(ends, axis=1, keepdims=True)
    ends[:, 0] += np.where(ends[:, 0] > 0, length / 2, -length / 2)
    return np.vstack([tube, ends])


def _circle(radius: float, normal_tilt: float = 0.0, k: int = 40) -> np.ndarray:
    """A circle of ``radius`` about the x axis, its plane tilted by ``normal_tilt`` (rad)."""
    t = np.linspace(0, 2 * np.pi, k, endpoint=False)
    c = np.stack([0 * t, radius * np.cos(t), radius * np.sin(t)], axis=1)
    rot = np.array([[np.cos(normal_tilt), -np.sin(normal_tilt), 0],
                    [np.sin(normal_tilt), np.cos(normal_tilt), 0], [0, 0, 1]])
    return c @ rot.T


def test_a_closed_tubes_meridian_is_inside_the_solid():
    # The meridian's disc is empty (the tube's inside) and as wide as the tube: only the
    # capped-disc test tells it from a hole, over seeds and tilts of the loop.
    for seed in range(3):
        pts = _capsule(0.03, 0.3, 6000, seed)
        for tilt in (0.0, 0.3):
            (ev,) = hole_evidence(pts, [_circle(0.03, tilt)])
            assert ev.aperture > 0.02 and ev.ratio > 3.5
            assert ev.enclosed and not ev.is_hole()


def _bored_slab(bore: float, half_width: float, depth: float, n: int,
                seed: int = 0) -> np.ndarray:
    """Points on a square slab's two faces (z = +-depth / 2) and on the wall of a round
    bore of radius ``bore`` through it along z."""
    rng = np.random.default_rng(seed)
    faces = rng.uniform(-half_width, half_width, (2 * n, 2))
    faces = faces[np.linalg.norm(faces, axis=1) > bore][:n]
    z = np.where(np.arange(len(faces)) % 2 == 0, depth / 2, -depth / 2)
    t, h = rng.uniform(0, 2 * np.pi, n // 2), rng.uniform(-depth / 2, depth / 2, n // 2)
    wall = np.stack([bore * np.cos(t), bore * np.sin(t), h], axis=1)
    return np.vstack([np.column_stack([faces, z]), wall])


def test_a_bores_loop_is_a_hole_even_tilted():
    # A line through the bore leaves the slab on both sides; the test follows the bore's
    # axis even when the loop's disc is tilted from it.
    for seed in range(3):
        pts = _bored_slab(0.025, 0.1, 0.08, 8000, seed)
        t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
        for tilt in (0.0, 0.25):
            loop = np.stack([0.025 * np.cos(t), 0.025 * np.sin(t),
                             np.tan(tilt) * 0.025 * np.cos(t)], axis=1)
            (ev,) = hole_evidence(pts, [loop])
            assert not ev.enclosed and ev.is_hole(), (seed, tilt, ev)
    (flat,) = hole_evidence(_annulus(0.04, 0.07, 3000), [_circle(0.045)[:, [1, 2, 0]]])
    assert not flat.enclosed


def test_a_thick_torus_keeps_its_hole_and_drops_its_meridian():
    # The noise-free torus stand-in tears its thick tube's shell at 2100 points: the
    # meridian survives as a class, with an empty disc; the capped-disc test drops it.
    mesh, kept, dropped = make_object("torus"), [], []
    for seed in range(5):
        result = compute_loops(sample_surface(mesh, 2100, 0.0, seed), holes="all")
        big = [lp for lp in result.loops if lp.hole.aperture >= FINGER_THICKNESS / 2]
        kept.append(sum(lp.hole.is_hole() for lp in big) == 1)
        dropped += [lp.hole.enclosed for lp in big if lp.length < 0.2]
        assert not any(lp.hole.enclosed for lp in big if lp.length > 0.3)  # the hole itself
    print(f"  meridians dropped: {sum(dropped)} of {len(dropped)}")
    assert_share(kept, 0.8, "torus clouds whose one kept finger-sized loop is its hole")
