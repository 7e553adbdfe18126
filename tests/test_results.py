"""Committed results: every report names what made it, and the README's table is theirs."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

RESULTS = Path(__file__).resolve().parent.parent / "results"


def _headline():
    spec = importlib.util.spec_from_file_location("headline", RESULTS / "headline.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_readme_tables_are_the_ones_the_summary_files_give():
    headline = _headline()
    assert headline.table() in (RESULTS / "README.md").read_text(), (
        "results/README.md's headline table differs from the summary files: run "
        "python3 results/headline.py --write")
    assert headline.short_table() in (RESULTS.parent / "README.md").read_text(), (
        "README.md's results table differs from the summary files: run "
        "python3 results/headline.py --write")


#: What a measured figure looks like: a share, a count of a total, a duration, a score.
MEASURED = re.compile(r"\d+(?:\.\d+)? ?%|\b\d+ of \d+\b|\b\d+(?:\.\d+)? ?(?:s|min|h)\b"
                      r"|\b0\.\d{2,}\b")


def _prose(text: str) -> str:
    """The text outside the generated tables, code blocks and code spans."""
    for start, end in (("<!-- headline:start -->", "<!-- headline:end -->"),
                       ("<!-- readme:start -->", "<!-- readme:end -->")):
        if start in text:
            head, rest = text.split(start, 1)
            text = head + rest.split(end, 1)[1]
    text = re.sub(r"```.*?```", "", text, flags=re.DOTALL)
    return re.sub(r"`[^`]*`", "", text)


@pytest.mark.parametrize("readme", ["README.md", "results/README.md"])
def test_every_figure_in_the_readmes_comes_from_a_summary_file(readme):
    """Outside the generated tables the READMEs state no measured figure (it would go stale):
    every share, count, time and score they show is generated from the committed runs."""
    found = MEASURED.findall(_prose((RESULTS.parent / readme).read_text()))
    assert not found, f"{readme} states figures by hand: {found}"


REPORTS = sorted([p.relative_to(RESULTS).as_posix() for p in RESULTS.glob("*/report.md")]
                 + ["chair_adult/index.html"])


@pytest.mark.parametrize("report", REPORTS)
def test_every_committed_report_names_its_versions_and_commit(report):
    text = (RESULTS / report).read_text()
    assert "Ran with drake_holegrasp" in text
    assert "at commit `" in text or "at commit <code>" in text  # Markdown, or rendered
    assert "(uncommitted changes)" not in text


def test_a_report_is_rebuilt_from_the_committed_records_without_simulating(tmp_path, monkeypatch):
    """A committed folder's records and set-up are enough: rerunning its command finds every
    hypothesis done, simulates nothing, and writes the committed table again."""
    import shutil

    from drake_holegrasp.cli import main
    from drake_holegrasp.procedure1 import steps, worker

    def simulate(*args, **kwargs):
        raise AssertionError("a committed hypothesis was simulated again")

    for module in (worker, steps):  # its grasps, and the confirmation's cage tests
        monkeypatch.setattr(module, "run_hypothesis", simulate)
        monkeypatch.setattr(module, "confirm_grasp", simulate)
    folder = RESULTS / "chair_adult"
    for name in ("hypotheses.jsonl", "run_setup.json"):
        shutil.copy(folder / name, tmp_path / name)
    assert main(["hypotheses", "chair", "--scale", "1.6", "--points", "2100", "--noise",
                 "0.003", "--out", str(tmp_path), "--workers", "1", "--record-best", "0"]) == 0
    assert (tmp_path / "hypotheses.csv").read_text() == (folder / "hypotheses.csv").read_text()
