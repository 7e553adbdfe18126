"""Committed results: every report names what made it, and the README's table is theirs."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

RESULTS = Path(__file__).resolve().parent.parent / "results"


def _headline():
    spec = importlib.util.spec_from_file_location("headline", RESULTS / "headline.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_readme_table_is_the_one_the_summary_files_give():
    headline = _headline()
    assert headline.table() in (RESULTS / "README.md").read_text(), (
        "results/README.md's headline table differs from the summary files: run "
        "python3 results/headline.py --write")


REPORTS = sorted([p.relative_to(RESULTS).as_posix() for p in RESULTS.glob("*/report.md")]
                 + ["chair_adult/index.html"])


@pytest.mark.parametrize("report", REPORTS)
def test_every_committed_report_names_its_versions_and_commit(report):
    text = (RESULTS / report).read_text()
    assert "Ran with drake_holegrasp" in text
    assert "at commit `" in text or "at commit <code>" in text  # Markdown, or rendered
    assert "(uncommitted changes)" not in text
