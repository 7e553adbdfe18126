"""Every Python block of README.md and docs/*.md runs as written (issue 40): the blocks of one
file in order, in one namespace, as a reader pastes them into one session, in a fresh folder
(the files they write go there)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = ["README.md", "results/README.md",
         *sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").rglob("*.md")
                 if "_build" not in p.parts)]
BLOCK = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)


def python_blocks(page: str) -> list[str]:
    return BLOCK.findall((ROOT / page).read_text())


def test_the_pages_have_python_blocks_and_no_other_python_spelling():
    assert sum(len(python_blocks(p)) for p in PAGES) >= 5
    for page in PAGES:  # a block marked otherwise would escape this test
        assert not re.search(r"^```(py|python3|pycon)\s*$", (ROOT / page).read_text(), re.M)


@pytest.mark.parametrize("page", [p for p in PAGES if python_blocks(p)])
def test_every_python_block_runs_as_written(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__doc_snippet__"}
    for k, block in enumerate(python_blocks(page)):
        exec(compile(block, f"{page} block {k + 1}", "exec"), namespace)  # noqa: S102
