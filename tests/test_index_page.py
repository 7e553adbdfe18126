"""index.html: the report rendered, plots embedded, a row per hypothesis with its outcome,
GLI, cage result and recording link; it renders in headless chromium."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
from conftest import headless_dom  # noqa: E402

from drake_holegrasp.reports.index_page import write_index  # noqa: E402


@pytest.fixture
def run_folder(tmp_path):
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.bar([0, 1], [0.8, 0.4])
    fig.savefig(tmp_path / "gli_by_object.png", dpi=80)
    plt.close(fig)
    (tmp_path / "report.md").write_text(
        "# A run\n\n| object | GLI >= 0.75 |\n|---|---|\n| ring | 80 % |\n\n"
        "![max linking](gli_by_object.png)\n")
    ring = tmp_path / "ring"
    ring.mkdir()
    hyps = [
        {"key": "L00S000", "loop": 0, "segment": 0, "accepted": True, "max_linking": 1.62,
         "cage": {"caged_without_friction": True}},
        {"key": "L00S001", "loop": 0, "segment": 1, "accepted": False,
         "reason": "approach obstructed 0.2 m"},
        {"key": "L00S002", "loop": 0, "segment": 2, "accepted": True, "failed": True,
         "reason": "timeout: ran longer"},
    ]
    (ring / "hypotheses.json").write_text(json.dumps({"hypotheses": hyps}))
    (ring / "best_L00S000.html").write_text("<html></html>")
    (ring / "best_L00S000.png").write_bytes(b"\x89PNG")
    return tmp_path


def test_index_page_content(run_folder):
    page = write_index(run_folder).read_text()
    assert "<table>" in page and "<td>ring</td>" in page  # the report's own table
    assert page.count('src="data:image/png;base64,') == 1  # the plot, embedded
    assert "gli_by_object.png" not in page
    assert 'href="ring/best_L00S000.html"' in page  # the recording, linked relatively
    assert 'href="ring/best_L00S000.png">over time' in page
    assert "1.62" in page and "held" in page
    assert "rejected: approach obstructed" in page and "failed: timeout" in page


def test_index_page_renders_in_headless_chromium(run_folder, tmp_path_factory):
    page = write_index(run_folder)
    dom, stderr = headless_dom(page, tmp_path_factory.mktemp("profile"), timeout=120)
    assert dom.count("<table>") == 2, stderr[-1500:]  # the report's and the hypotheses'
    assert dom.count("<tr>") >= 1 + 1 + 1 + 3  # header rows and one per hypothesis
    assert dom.count("<img") == 1 and "data:image/png;base64," in dom
