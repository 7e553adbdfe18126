"""The holegrasp command: its JSON output (the interface others rely on) and exit codes."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import assert_plot

from drake_holegrasp.cli import main


def test_loops_json_and_html(tmp_path, capsys):
    out, html = tmp_path / "l.json", tmp_path / "l.html"
    assert main(["loops", "cup", "--points", "2100", "--noise", "0.003", "--json", str(out),
                 "--html", str(html)]) == 0
    doc = json.loads(out.read_text())
    assert doc["num_points"] == 2100
    # the default scale: 2.5 x the median 6th-neighbour distance, and what it cannot show
    assert doc["max_edge"] == pytest.approx(2.5 * doc["neighbour_distance"])
    assert doc["smallest_hole"] == pytest.approx(2 * doc["max_edge"] / np.sqrt(3))
    assert doc["betti"] == [1, 1, 0]
    assert set(doc["complex"]) == {"vertices", "edges", "triangles", "tetrahedra"}
    (lp,) = doc["loops"]
    pts = np.array(lp["points"])
    assert pts.shape == (len(lp["vertices"]), 3)
    assert lp["length"] == pytest.approx(np.linalg.norm(np.roll(pts, -1, 0) - pts, axis=1).sum())
    birth, death = lp["persistence"]
    assert birth <= doc["max_edge"] < death
    assert {"complex", "loops"} <= set(doc["timings"])
    text = html.read_text()
    assert len(text) > 100_000 and "three" in text.lower()


def test_point_cloud_file_input(tmp_path, capsys):
    from drake_holegrasp.objects import make_object, sample_surface

    pts = sample_surface(make_object("torus"), 1200, 0.002, seed=1)
    np.save(tmp_path / "t.npy", pts)
    assert main(["loops", str(tmp_path / "t.npy"), "--json", str(tmp_path / "t.json")]) == 0
    doc = json.loads((tmp_path / "t.json").read_text())
    assert doc["num_points"] == 1200 and len(doc["loops"]) == 1


def test_no_loop_is_reported_not_an_error(capsys):
    assert main(["loops", "cup_no_handle"]) == 0
    assert "no loop found" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["loops", "missing_file.npy"], "no such file"),
        (["loops", "cup", "--max-edge", "0"], "max_edge"),
        (["loops", "cup", "--max-edge", "-1"], "max_edge"),
    ],
)
def test_errors_exit_2_with_one_line(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and "\n" not in err and "Traceback" not in err


def test_degenerate_file_exit_code(tmp_path):
    np.save(tmp_path / "flat.npy", np.c_[np.random.default_rng(0).uniform(size=(30, 2)),
                                          np.zeros(30)])
    proc = subprocess.run([sys.executable, "-m", "drake_holegrasp.cli", "loops",
                           str(tmp_path / "flat.npy")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "coplanar" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["loops", "cup", "--scale", "0"], "--scale: must be a positive number"),
        (["loops", "cup", "--noise", "-0.1"], "--noise: must be zero or more"),
        (["loops", "cup", "--seed", "-1"], "--seed: must be zero or more"),
        (["grasp", "cup", "--max-time", "0"], "--max-time: must be a positive number"),
        (["grasp", "cup", "--clearance", "-1"], "--clearance: must be zero or more"),
        (["grasp", "cup", "--loop", "-1"], "--loop: must be zero or more"),
        (["grasp", "cup", "--json", "/proc/no/such/dir/out.json"], "cannot write"),
        (["hypotheses", "cup", "--out", "/proc/holegrasp-out"], "cannot write to the folder"),
    ],
)
def test_bad_values_exit_2_before_any_work(argv, needle, capsys):
    # argparse: exit code 2, a usage line and one error line naming the option and the fix.
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert needle in err[-1] and "Traceback" not in "\n".join(err)


def test_unknown_object_names_the_known_ones():
    from drake_holegrasp.errors import UnknownObjectError
    from drake_holegrasp.objects import load_third_party, make_object

    for call in (lambda: make_object("no_such_thing"), lambda: load_third_party("nope")):
        with pytest.raises(UnknownObjectError, match="known|built-in") as err:
            call()
        assert isinstance(err.value, KeyError) and not str(err.value).startswith("'")


def test_grasp_with_approach_fallback_and_a_trace_plot(tmp_path, capsys):
    out, png = tmp_path / "torus.json", tmp_path / "torus.png"
    # at the paper's 4 cm every segment's approach in its plane crosses the tube
    assert main(["grasp", "torus_pybullet", "--max-edge", "0.04", "--approach-fallback",
                 "--json", str(out),
                 "--plot", str(png)]) == 0
    assert "approached at" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert doc["config"]["planning"]["approach_fallback"] is True
    assert abs(doc["approach_deg"]) == 90.0 and doc["max_linking"] >= 0.75
    # The traces: 20 Hz from 0 to the end, the last sample the final state's.
    traces = doc["traces"]
    t = np.asarray(traces["gamma"]["t"])
    np.testing.assert_allclose(np.diff(t), 0.05, atol=1e-9)
    assert t[0] == 0.0 and t[-1] == pytest.approx(doc["sim_time"])
    assert np.asarray(traces["gamma"]["values"]).shape == (len(t), 5)
    np.testing.assert_allclose(traces["linking"]["values"][-1], doc["linking"], atol=1e-9)
    assert traces["phase"]["values"][0] == [0.0] and traces["phase"]["values"][-1] == [5.0]
    assert_plot(png)


def test_a_folder_run_with_other_settings_is_refused_in_one_line(tmp_path, capsys):
    argv = ["hypotheses", "torus", "--out", str(tmp_path), "--max-hypotheses", "1",
            "--record-best", "0", "--workers", "1"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert re.search(r"best-ranked( is|:) L\d\dS\d{3} \(escape load \d\.\d\d x g, max GLI",
                     out)
    assert "42 accepted not run (--max-hypotheses 1)" in out  # counted, not left out
    assert main(argv + ["--clearance", "0.06"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("holegrasp: error:") and len(err.splitlines()) == 1
    assert "grasp.planning.clearance: 0.05 -> 0.06" in err and "another --out" in err
    assert main(argv) == 0  # the same set-up resumes


def test_each_experiment_has_its_own_help(capsys):
    """``experiment NAME --help`` says what NAME runs and lists only the options it reads."""
    with pytest.raises(SystemExit) as done:
        main(["experiment", "five-objects", "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert "Figs. 5, 8 and 9" in out and "--cage" in out and "--ablation" in out
    assert "--objects" not in out and "--scheduler" not in out
    with pytest.raises(SystemExit):
        main(["experiment", "benchmark", "--help"])
    out = capsys.readouterr().out
    assert "--objects" in out and "--scheduler" in out and "--ablation" not in out


@pytest.mark.parametrize("command", [["loops", "torus"], ["grasp", "torus", "--max-time", "2"]])
def test_meshcat_serves_the_scene_until_enter(command, monkeypatch, capsys):
    """--meshcat prints the viewer's URL and keeps it up until Enter: the page is served while
    the command waits (fetched here in place of the user's Enter)."""
    import urllib.request

    served = {}

    def press_enter(prompt=""):
        url = prompt.split()[1].rstrip(":")
        with urllib.request.urlopen(url, timeout=10) as page:
            served.update(url=url, status=page.status, text=page.read().decode())
        return ""

    monkeypatch.setattr("sys.stdin.isatty", lambda: True)
    monkeypatch.setattr("builtins.input", press_enter)
    assert main([*command, "--meshcat"]) == 0
    out = capsys.readouterr().out
    assert f"Meshcat: {served['url']}" in out
    assert served["status"] == 200 and "meshcat" in served["text"].lower()
