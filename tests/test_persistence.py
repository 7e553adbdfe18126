"""H1 barcode of the Delaunay filtration (against gudhi) and the automatic max_edge."""

from __future__ import annotations

import gudhi
import numpy as np
import pytest
from conftest import assert_share, torus_points

from drake_holegrasp.cli import main
from drake_holegrasp.objects import BUILTIN_OBJECTS, EXPECTED_HOLES, make_object, sample_surface
from drake_holegrasp.topology import filtered_delaunay
from drake_holegrasp.topology.complex import delaunay_complex
from drake_holegrasp.topology.persistence import choose_max_edge, h1_barcode


def test_barcode_matches_gudhi():
    pts = torus_points(400, 0.08, 0.012, seed=3, noise=0.001)
    dt = delaunay_complex(pts)
    st = gudhi.SimplexTree()
    st.insert_batch(np.arange(len(pts))[None], np.zeros(len(pts)))
    st.insert_batch(dt.edges.T, dt.edge_value)
    st.insert_batch(dt.triangles.T, dt.triangle_value)
    st.insert_batch(dt.tetrahedra.T, dt.tet_value)
    st.compute_persistence()
    ref = np.array(sorted(tuple(b) for b in st.persistence_intervals_in_dimension(1)
                          if b[1] > b[0]))
    ours = np.array(sorted(map(tuple, h1_barcode(dt))))
    assert ours.shape == ref.shape
    np.testing.assert_allclose(ours, ref, rtol=1e-12)


@pytest.mark.parametrize("name", sorted(BUILTIN_OBJECTS))
def test_auto_max_edge_gives_the_genus(name):
    # Over 10 clouds (measured over 20 seeds: the chair 17 of 20, the others 20).
    mesh, genus, outcomes = make_object(name), EXPECTED_HOLES[name], []
    for seed in range(10):
        pts = sample_surface(mesh, 2100, 0.003, seed=seed)
        choice = choose_max_edge(pts)
        outcomes.append(filtered_delaunay(pts, choice.max_edge).betti[1] == genus
                        and choice.fallback == (genus == 0))
    assert_share(outcomes, 0.7, f"{name}: clouds where the chosen scale gives genus {genus}")


def test_cli_auto(capsys):
    assert main(["loops", "scissors", "--noise", "0.003", "--max-edge", "auto"]) == 0
    out = capsys.readouterr().out
    assert "chosen from H1 persistence" in out and "2 loop(s)" in out
