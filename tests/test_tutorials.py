"""The tutorials, notebooks run as a user runs them (a kernel, top to bottom), do what they
say."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import numpy as np
from conftest import assert_plot, assert_recording
from notebooks import TUTORIALS, cells_tagged, notebook, run_notebook


def test_barrett_hand_closes_on_the_bar_and_the_clutches_break_away(tmp_path):
    out = tmp_path / "t01.html"
    result, printed = run_notebook(
        "01_barrett_hand", tmp_path, {"out": str(out)},
        "{'patches': int(patches), 'engaged': [float(e) for e in engaged], "
        "'distal': [float(d) for d in distal], 'force': float(total_force)}")
    assert f"wrote {out}" in printed
    assert_recording(out)
    # the bar is held by the fingers, and where a proximal link stopped on the bar its
    # clutch broke away and the distal link wrapped on (it moved past proximal / 3)
    assert result["patches"] >= 2 and result["force"] > 0
    assert min(result["engaged"]) == 0.0
    assert max(result["distal"]) > np.deg2rad(20)


def test_one_grasp_logs_and_plots_the_run(tmp_path):
    out = tmp_path / "t02.html"
    result, printed = run_notebook(
        "02_one_grasp", tmp_path, {"out": str(out)},
        "{'phase': result.phase, 'max_linking': result.max_linking, "
        "'sim_time': result.sim_time}")
    assert result["phase"] == "DONE" and result["max_linking"] >= 1.0
    assert "GLI1" in printed and f"wrote {out}" in printed
    rows = re.findall(r"^ *\d+\.\d(?:  -?\d\.\d\d){4}$", printed, re.MULTILINE)
    assert len(rows) >= result["sim_time"] / 0.5  # a row every half second
    assert_recording(out)
    assert_plot(out.with_suffix(".png"))


def test_procedure1_lists_the_hypotheses_most_likely_to_hold_first(tmp_path):
    out = tmp_path / "t03"
    result, printed = run_notebook(
        "03_procedure1", tmp_path, {"out": str(out), "max_hypotheses": 3, "workers": 2},
        "{'loads': [r.load_g for r in ranked(result.records)], "
        "'betti': list(result.betti), 'recordings': [str(p) for p in recordings]}")
    assert result["betti"][1] == 2  # the double torus: two loops
    assert len(result["loads"]) == 3
    assert result["loads"] == sorted(result["loads"], reverse=True)
    for path in result["recordings"]:
        assert_recording(Path(path))
    assert "hypothesis  escape load (x g)  max GLI  finish" in printed


def test_your_own_diagram_grasps_the_ring_as_the_library_does(tmp_path):
    """Tutorial 4's own diagram (one add_topological_grasp call) grasps the ring, and its
    GLI is the library's: build_grasp_diagram on the same cloud and segment, run as long."""
    from pydrake.systems.analysis import Simulator

    from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram

    out = tmp_path / "t04.html"
    result, printed = run_notebook(
        "04_your_own_diagram", tmp_path, {"out": str(out), "duration": 8.0},
        "{'linking': linking.tolist(), 'phase': phase, 'points': points.tolist(), "
        "'vertices': ring.vertices.tolist(), 'faces': ring.faces.tolist()}")
    assert result["phase"] == 5  # auto-grasp done
    assert max(abs(v) for v in result["linking"]) >= 1.0
    assert_recording(out)

    import trimesh

    ring = trimesh.Trimesh(result["vertices"], result["faces"], process=False)
    g = build_grasp_diagram(np.array(result["points"]), ring, loop=0, segment=0)
    root = g.diagram.CreateDefaultContext()
    g.prepare(root, 0, 0)
    Simulator(g.diagram, root).AdvanceTo(8.0)
    library = g.diagram.GetOutputPort("linking").Eval(root)
    assert np.allclose(result["linking"], library, atol=1e-6), (result["linking"], library)


def test_an_arm_picks_the_cup_with_the_best_grasp_the_pick_test_passed(tmp_path):
    """Tutorial 5 (issue 37's target): the arm executes the run's exported grasp from the
    table and the cup comes up with the hand."""
    out = tmp_path / "t05"
    result, printed = run_notebook(
        "05_arm_pick", tmp_path, {"out": str(out), "max_hypotheses": 4, "workers": 2},
        "{'picked': pick.picked, 'rise': pick.rise, 'motion': pick.in_hand_motion, "
        "'key': best['key'], 'recording': str(recording), "
        "'clearance': min(pick.plan.clearance.table, pick.plan.clearance.object)}")
    print(printed)
    assert result["picked"] and result["rise"] > 0.15 and result["motion"] < 0.02
    assert result["clearance"] >= 0.01 and "the arm's links keep" in printed
    assert f"{result['key']}: the arm stands at" in printed and "picked" in printed
    assert_recording(Path(result["recording"]))


def _user_lines(cells) -> list[str]:
    return [ln for c in cells for ln in c.source.splitlines()
            if ln.strip() and not ln.strip().startswith("#")]


def test_tutorial_04_wires_its_diagram_in_at_most_30_lines():
    """What a user writes in tutorial 4 besides the imports and the parameters: the cells
    that make the object, the scene, the chain and the run."""
    book = notebook("04_your_own_diagram")
    code = [c for c in book.cells if c.cell_type == "code"]
    lines = _user_lines(cells_tagged(book, "user-code"))
    assert len(lines) <= 30, "\n".join(lines)
    tagged = {id(c) for t in ("user-code", "imports", "parameters") for c in cells_tagged(book, t)}
    assert all(id(c) in tagged for c in code), "every code cell is counted or is imports"


def test_the_notebooks_are_committed_without_outputs():
    for path in sorted(TUTORIALS.glob("*.ipynb")):
        book = notebook(path.stem)
        for cell in book.cells:
            if cell.cell_type == "code":
                assert not cell.outputs and cell.execution_count is None, path.name
                ast.parse(cell.source)  # plain Python, no magics


def test_every_tutorial_writes_under_the_folder_the_user_names(tmp_path, monkeypatch):
    """Issue 40: a notebook's outputs go under $HOLEGRASP_OUT (default ~/holegrasp_out), not
    into the clone it was opened from."""
    monkeypatch.setenv("HOLEGRASP_OUT", str(tmp_path / "mine"))
    for name in TUTORIALS.glob("*.ipynb"):
        (cell,) = cells_tagged(notebook(name.stem), "parameters")
        namespace: dict = {}
        exec(cell.source, namespace)  # noqa: S102  (the notebook's own parameters cell)
        assert Path(namespace["out"]).is_relative_to(tmp_path / "mine"), name.stem
    monkeypatch.delenv("HOLEGRASP_OUT")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    namespace = {}
    exec(cells_tagged(notebook("01_barrett_hand"), "parameters")[0].source, namespace)  # noqa: S102
    assert Path(namespace["out"]).is_relative_to(tmp_path / "home" / "holegrasp_out")
