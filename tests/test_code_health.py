"""Code health the issues ask for, checked on the package's source and the tutorials: short
functions, modules one person can hold, and no private names imported across modules."""

from __future__ import annotations

import ast
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "drake_holegrasp"
MAX_FUNCTION_LINES = 60
MAX_MODULE_LINES = 400
MAX_POSITIONAL = 4  # public functions take the rest of their arguments by keyword


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        yield path, ast.parse(path.read_text())


def _tutorials():
    """Each tutorial notebook's code cells, as one module."""
    for path in sorted((ROOT / "tutorials").glob("*.ipynb")):
        book = nbformat.read(path, as_version=4)
        code = "\n\n".join(c.source for c in book.cells if c.cell_type == "code")
        yield path, ast.parse(code)


def _code_lines(node: ast.FunctionDef) -> int:
    """A function's lines without its docstring (an API example is documentation, not
    code to hold in mind)."""
    lines = node.end_lineno - node.lineno + 1
    first = node.body[0]
    if isinstance(first, ast.Expr) and isinstance(getattr(first, "value", None), ast.Constant) \
            and isinstance(first.value.value, str):
        lines -= first.end_lineno - first.lineno + 1
    return lines


def test_no_function_longer_than_60_lines():
    long = [f"{path.relative_to(ROOT)}:{node.name} ({_code_lines(node)})"
            for path, tree in [*_modules(), *_tutorials()] for node in ast.walk(tree)
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and _code_lines(node) > MAX_FUNCTION_LINES]
    assert not long, long


def test_no_public_function_takes_more_than_4_positional_parameters():
    wide = []
    for path, tree in _modules():
        for node in ast.walk(tree):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            if node.name.startswith("_") and node.name != "__init__":
                continue
            names = [a.arg for a in node.args.posonlyargs + node.args.args]
            positional = [n for n in names if n not in ("self", "cls")]
            if len(positional) > MAX_POSITIONAL:
                wide.append(f"{path.relative_to(ROOT)}:{node.name} ({len(positional)})")
    assert not wide, wide


def test_no_private_names_imported_across_modules():
    private = [f"{path.relative_to(PACKAGE)}: {alias.name} from {node.module}"
               for path, tree in _modules() for node in ast.walk(tree)
               if isinstance(node, ast.ImportFrom) and node.module
               for alias in node.names
               if alias.name.startswith("_") and not alias.name.startswith("__")]
    assert not private, private


def test_no_module_longer_than_400_lines():
    long = [f"{path.relative_to(PACKAGE)} ({n})" for path in sorted(PACKAGE.rglob("*.py"))
            if (n := len(path.read_text().splitlines())) > MAX_MODULE_LINES]
    assert not long, long


#: The package's layers, bottom up: a module imports only from its own layer or lower ones
#: (docs/design/layout.md). Lazy imports inside functions count too.
RANK = {"errors": 0, "provenance": 0, "topology": 1, "objects": 2, "grasping": 3, "hand": 4,
        "config": 5, "systems": 6, "viz": 7, "diagrams": 8, "evaluation": 9, "runs": 10,
        "reports": 10, "procedure1": 11, "experiments": 12, "cli": 13, "launch": 14}


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "drake_holegrasp" else None


def test_imports_only_go_down_the_layers():
    upward = []
    for path, tree in _modules():
        rel = path.relative_to(PACKAGE).with_suffix("")
        here = ".".join(("drake_holegrasp", *rel.parts)).removesuffix(".__init__")
        own = _layer(here)
        if own is None:
            continue
        package = here if path.name == "__init__.py" else here.rsplit(".", 1)[0]
        for node in ast.walk(tree):
            if not isinstance(node, ast.ImportFrom) or not node.level:
                continue
            base = package.split(".")[: len(package.split(".")) - node.level + 1]
            target = ".".join(base + ([node.module] if node.module else []))
            other = _layer(target)
            if other is not None and RANK[other] > RANK[own]:
                upward.append(f"{here} imports {target}")
    assert not upward, upward
