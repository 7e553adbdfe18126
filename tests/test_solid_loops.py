"""Loops of the solid, not of the shell: voids filled, tears dropped by persistence."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fixture_cloud, torus_points

from drake_holegrasp.topology import compute_loops, gauss_linking
from drake_holegrasp.topology.errors import ComplexParameterError


def test_sparse_thick_torus_gives_the_loop_round_its_hole():
    # A 3 cm tube on an 8 cm circle, sampled on its surface: at 4 cm the complex is a
    # shell, with the tube's meridian as a second class.
    pts = torus_points(1500, 0.08, 0.03, seed=2)
    raw = compute_loops(pts, max_edge=0.04, fill_voids=False, holes="all")
    assert len(raw.loops) == 2
    core = 0.08 * np.stack([np.cos(t := np.linspace(0, 2 * np.pi, 200, endpoint=False)),
                            np.sin(t), 0 * t], axis=1)
    # The meridian links the core circle; the loop round the hole does not.
    assert sorted(round(abs(gauss_linking(lp.points, core, True, True))) for lp in raw.loops) \
        == [0, 1]
    solid = compute_loops(pts, max_edge=0.04)
    assert solid.complex.voids_filled == 1 and solid.complex.betti == (1, 1, 0)
    (loop,) = solid.loops
    assert abs(gauss_linking(loop.points, core, True, True)) < 0.05
    # It goes round the hole: it links the torus's axis.
    axis = np.array([[0, 0, -1.0], [0, 0, 1.0]])
    assert abs(gauss_linking(loop.points, axis, True, False)) == pytest.approx(1, abs=0.05)


# No test claims the x1.6 chair's 7 loops: no death / birth ratio separates its real holes
# from the tears of its sparse surface at every seed (README, "Known limitations").


@pytest.mark.parametrize("scale", [120, 140])
def test_large_cups_give_one_loop(scale):
    pts = fixture_cloud(f"cup_{scale}_1000.npy")
    raw = compute_loops(pts, max_edge=0.04, holes="all")
    assert len(raw.loops) > 1  # tears in the sparse surface
    result = compute_loops(pts, max_edge=0.04, min_persistence=1.6, holes="all")
    assert len(result.loops) == 1, result.message
    assert result.to_json()["dropped_loops"] == result.dropped
    # The default empty-disc test drops the same tears, with no ratio to choose.
    default = compute_loops(pts, max_edge=0.04)
    assert len(default.loops) == 1 and default.tears == len(raw.loops) - 1
    assert default.loops[0].length == pytest.approx(result.loops[0].length, rel=1e-12)


def test_min_persistence_is_checked():
    pts = torus_points(300, 0.08, 0.015, seed=5)
    with pytest.raises(ComplexParameterError, match="at least 1"):
        compute_loops(pts, max_edge=0.04, min_persistence=0.5)


def test_min_persistence_keeps_the_clearest_hole():
    # The 40 % cup's handle hole is small next to the 4 cm edges: its bar is short-lived
    # (death / birth about 1.2-1.3), below the tears of a large sparse cup. The filter
    # never drops the most persistent loop, so it survives.
    pts = fixture_cloud("cup_040_1000.npy")
    (loop,) = compute_loops(pts, max_edge=0.04).loops
    assert loop.death / loop.birth < 1.6
    result = compute_loops(pts, max_edge=0.04, min_persistence=1.6)
    assert len(result.loops) == 1 and result.dropped == 0
