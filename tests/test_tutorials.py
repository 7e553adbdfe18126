"""The tutorials run as a user would run them, and do what they say."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

from conftest import assert_plot, assert_recording

TUTORIALS = Path(__file__).resolve().parent.parent / "tutorials"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, TUTORIALS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_one_grasp_logs_and_plots_the_run(tmp_path, capsys):
    out = tmp_path / "t02.html"
    result = _load("02_one_grasp").main(["--out", str(out)])
    assert result.phase == "DONE" and result.max_linking >= 1.0
    printed = capsys.readouterr().out
    assert "GLI1" in printed and f"wrote {out}" in printed
    rows = re.findall(r"^ *\d+\.\d(?:  -?\d\.\d\d){4}$", printed, re.MULTILINE)
    assert len(rows) >= result.sim_time / 0.5  # a row every half second
    assert_recording(out)
    assert_plot(out.with_suffix(".png"))


def test_your_own_diagram_grasps_the_ring_and_records(tmp_path):
    out = tmp_path / "t04.html"
    result = _load("04_your_own_diagram").main(["--out", str(out), "--duration", "8"])
    assert result["phase"] == 5  # auto-grasp done
    assert max(abs(v) for v in result["linking"]) >= 1.0
    assert_recording(out)
