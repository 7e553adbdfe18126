"""Run a tutorial notebook as a user would (a Jupyter kernel, top to bottom), with its
``parameters`` cell set, and read values back from its kernel."""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbformat.v4 import new_code_cell

TUTORIALS = Path(__file__).resolve().parent.parent / "tutorials"
MARK = "__notebook_result__"


def notebook(name: str) -> nbformat.NotebookNode:
    """The tutorial notebook ``name`` (without .ipynb), as committed."""
    return nbformat.read(TUTORIALS / f"{name}.ipynb", as_version=4)


def cells_tagged(book, tag: str) -> list:
    return [c for c in book.cells if tag in c.metadata.get("tags", [])]


def run_notebook(name: str, cwd: Path, parameters: dict, extract: str = "{}",
                 timeout: int = 900) -> tuple[dict, str]:
    """Execute a tutorial in a fresh kernel.

    Args:
        name: the notebook (without .ipynb). cwd: the kernel's working folder.
        parameters: replaces the cell tagged ``parameters`` (``name = value`` lines).
        extract: a Python expression evaluated in the kernel afterwards; its JSON is returned.
    Returns:
        (the extracted value, everything the cells printed).
    """
    book = notebook(name)
    (cell,) = cells_tagged(book, "parameters")
    cell.source = "\n".join(f"{k} = {v!r}" for k, v in parameters.items())
    book.cells.append(new_code_cell(f"import json\nprint({MARK!r} + json.dumps({extract}))"))
    NotebookClient(book, timeout=timeout, kernel_name="python3",
                   resources={"metadata": {"path": str(cwd)}}).execute()
    printed = "".join(out.get("text", "") for c in book.cells if c.cell_type == "code"
                      for out in c.get("outputs", []) if out.get("name") == "stdout")
    result = printed[printed.rindex(MARK) + len(MARK):].strip()
    return json.loads(result), printed[:printed.rindex(MARK)]
