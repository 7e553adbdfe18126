"""Does the object rest where it is put on the table (evaluation.rest)? A ring standing on its
rim falls over, the same ring lying flat and the cup on its base stay; a run with a table
says which, and warns."""

from __future__ import annotations

import logging

import numpy as np
import pytest
import trimesh

from drake_holegrasp.config import table_under
from drake_holegrasp.evaluation.rest import REST_MOVE, REST_TURN, rest_on_table, table_size
from drake_holegrasp.objects import make_object


def _upright(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """The mesh turned a quarter about x: a flat ring stood on its rim."""
    turned = mesh.copy()
    turned.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    return turned


def test_a_ring_on_its_rim_falls_over_and_lying_flat_it_rests():
    flat = make_object("torus")
    upright = _upright(flat)
    lying = rest_on_table(flat, table_under(flat.vertices))
    standing = rest_on_table(upright, table_under(upright.vertices))
    print(f"flat: moved {1000 * lying.moved:.2f} mm, turned {lying.turned:.2f} deg; on its "
          f"rim: moved {100 * standing.moved:.1f} cm, turned {standing.turned:.0f} deg")
    assert lying.rests and lying.moved < REST_MOVE / 2 and lying.warning is None
    # on its rim it topples: its centre drops by about the tube's outer radius minus its own
    assert not standing.rests and standing.turned > 45.0 and standing.drop < -0.02
    assert "does not rest" in standing.warning and "\n" not in standing.warning
    assert standing.to_json()["rests"] is False


def test_the_cup_rests_on_its_base():
    cup = make_object("cup")
    rest = rest_on_table(cup, table_under(cup.vertices))
    assert rest.rests and rest.turned < REST_TURN / 2


def test_the_table_slab_holds_a_wide_object():
    wide = trimesh.creation.box((3.0, 0.2, 0.05))
    assert table_size(wide) >= 3.0 * 2 and table_size(make_object("cup")) == 2.0
    assert rest_on_table(wide, table_under(wide.vertices)).rests


def test_a_run_with_a_table_records_and_warns_when_the_object_does_not_rest(tmp_path, caplog):
    import json

    from drake_holegrasp.config import override
    from drake_holegrasp.objects import sample_surface
    from drake_holegrasp.procedure1 import Procedure1Config, run_procedure1

    mesh = _upright(make_object("torus"))
    points = sample_surface(mesh, 2100, noise=0.003, seed=0)
    config = override(Procedure1Config(), table=table_under(mesh.vertices), max_hypotheses=1,
                      grasp_search=False, force_closure=False, confirm_top=0)
    with caplog.at_level(logging.WARNING):
        result = run_procedure1(points, mesh, tmp_path, config=config, workers=1,
                                progress=False, label="ring on its rim")
    assert result.table_rest is not None and result.table_rest["rests"] is False
    doc = json.loads((tmp_path / "hypotheses.json").read_text())
    assert doc["table_rest"]["turned"] == pytest.approx(result.table_rest["turned"])
    said = [r.getMessage() for r in caplog.records if "does not rest" in r.getMessage()]
    assert len(said) == 1 and "\n" not in said[0]
    # with what the settled pose would do: lay the ring flat, a quarter turn
    assert "--object-pose settled" in said[0] and "turned 90 deg" in said[0], said[0]
