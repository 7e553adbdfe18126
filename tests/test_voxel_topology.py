"""The hole oracle of objects.voxel_topology: Betti numbers of voxel solids against gudhi's
cubical homology, and the finger's holes on shapes whose answer is known by construction."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from oracle import gudhi_cubical_betti

from drake_holegrasp.grasping.hypotheses import hole_resolution
from drake_holegrasp.objects.voxel_topology import cubical_betti, dilate, voxel_holes


def test_cubical_betti_equals_gudhi_on_random_solids():
    rng = np.random.default_rng(3)
    nontrivial = 0
    for _ in range(120):
        solid = rng.random(rng.integers(2, 9, 3)) < rng.uniform(0.2, 0.8)
        ours = cubical_betti(solid)
        assert ours == gudhi_cubical_betti(solid)
        nontrivial += ours[1] > 0
    assert nontrivial > 30  # the sample exercises loops, not only balls


def test_cubical_betti_of_a_voxel_ring_and_a_hollow_box():
    ring = np.ones((5, 5, 1), dtype=bool)
    ring[1:4, 1:4] = False
    assert cubical_betti(ring) == (1, 1, 0)
    box = np.ones((4, 4, 4), dtype=bool)
    box[1:3, 1:3, 1:3] = False
    assert cubical_betti(box) == (1, 0, 1)
    assert cubical_betti(dilate(ring, 2.0)) == (1, 0, 0)  # the dilation closes the hole


@pytest.mark.parametrize("inner,finger", [(0.02, 1), (0.006, 0)])
def test_a_washer_has_one_hole_and_a_finger_passes_only_a_wide_one(inner, finger):
    washer = trimesh.creation.annulus(r_min=inner, r_max=inner + 0.015, height=0.01)
    holes = voxel_holes(washer, radius=0.009)
    assert (holes.genus, holes.finger_holes, holes.components) == (1, finger, 1)


def test_a_torus_has_one_hole_a_finger_passes():
    holes = voxel_holes(trimesh.creation.torus(0.06, 0.015), radius=0.009)
    assert (holes.genus, holes.finger_holes) == (1, 1)


def test_hole_resolution_says_what_the_scale_cannot_show():
    fine = hole_resolution(0.012, 0.002, 2100, finger_thickness=0.018)
    assert fine.finger_holes_visible and fine.points_needed is None and fine.note is None
    coarse = hole_resolution(0.04, 0.012, 2100, finger_thickness=0.018)
    assert coarse.smallest_hole == pytest.approx(2 * 0.04 / np.sqrt(3))
    assert not coarse.finger_holes_visible
    # spacing ~ 1 / sqrt(points): the points that bring max_edge to sqrt(3) x 9 mm
    assert coarse.points_needed == int(np.ceil(2100 * (coarse.smallest_hole / 0.018) ** 2))
    assert "filled" in coarse.note and str(coarse.points_needed) in coarse.note
