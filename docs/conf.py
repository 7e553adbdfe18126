"""Sphinx configuration of drake_holegrasp's documentation (``make docs``)."""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

# The tutorials (tutorials/*.ipynb) are rendered here with their outputs, executed at every
# build in a fresh kernel; Sphinx reads sources under docs/ only, so a copy goes to
# docs/notebooks/ (made anew each build, not committed), and what they write goes to a
# temporary folder (their $HOLEGRASP_OUT), never the clone.
NOTEBOOKS = HERE / "notebooks"
shutil.rmtree(NOTEBOOKS, ignore_errors=True)
NOTEBOOKS.mkdir()
for book in sorted((HERE.parent / "tutorials").glob("*.ipynb")):
    shutil.copy(book, NOTEBOOKS / book.name)
os.environ["HOLEGRASP_OUT"] = tempfile.mkdtemp(prefix="holegrasp_docs_")

project = "drake_holegrasp"
author = "the drake_holegrasp developers"
extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "myst_nb",  # MyST markdown (it includes myst_parser) and the executed notebooks
    "pydrake_system",
]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
nb_execution_mode = "force"  # run every notebook at every build: the outputs are today's
nb_execution_timeout = 900
nb_execution_raise_on_error = True  # a notebook that fails fails the build
nb_output_stderr = "remove"  # Drake's and the workers' log lines
exclude_patterns = ["_build"]
html_theme = "alabaster"
html_static_path: list[str] = []

# The docstrings' "Args:" / "Returns:" sections (Google style, as pydrake's examples write them).
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False
# The systems' port lists read like arguments: one entry a port, with its type and meaning.
napoleon_custom_sections = [("Input ports", "params_style"), ("Output ports", "params_style")]
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": False}
# pydrake's own types are not documented here; their names are enough.
autodoc_type_aliases: dict[str, str] = {}
myst_heading_anchors = 3
# Every cross-reference must resolve (a stale name fails the build); types of the libraries
# underneath, which these pages do not document, are named, not linked.
nitpicky = True
nitpick_ignore_regex = [
    (r"py:(class|obj|data)", r"(numpy|np|trimesh|pydrake|scipy|matplotlib|tqdm|dask|distributed"
                             r"|yaml|sqlite3|argparse|pathlib|collections|enum|concurrent"
                             r"|multiprocessing)(\..*)?"),
    # pydrake's and the standard library's types as the signatures name them
    (r"py:class", r"(RigidTransform|MultibodyPlant|ModelInstanceIndex|Meshcat|MeshcatVisualizer"
                  r"|LeafSystem|FixedOffsetFrame|DiagramBuilder|SceneGraph|Path)"),
    # napoleon reads "name (unit): text" in a ``#:`` comment as a type: units and phrases
    (r"py:class", r".*\s.*|[a-z]+|\d+|V\d"),
]
