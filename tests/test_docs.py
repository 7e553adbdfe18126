"""Every public function, class and system of the package has a docstring (the API reference
renders them: ``make docs``, warnings as errors, in CI)."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import drake_holegrasp


def _public_objects():
    for info in pkgutil.walk_packages(drake_holegrasp.__path__, "drake_holegrasp."):
        if info.name.endswith("__main__"):
            continue
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if name.startswith("_") or not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if getattr(obj, "__module__", None) == info.name:
                yield f"{info.name}.{name}", obj


def test_every_public_function_and_class_has_a_docstring():
    missing = [name for name, obj in _public_objects() if not inspect.getdoc(obj)]
    assert not missing, missing


def test_every_system_documents_its_ports_in_a_pydrake_system_block():
    from pydrake.systems.framework import LeafSystem

    systems = [(name, obj) for name, obj in _public_objects()
               if inspect.isclass(obj) and issubclass(obj, LeafSystem)]
    assert len(systems) >= 7
    missing = [name for name, obj in systems if ".. pydrake_system::" not in obj.__doc__]
    assert not missing, missing


def test_the_api_pages_list_every_module():
    """docs/api is what tools/api_pages.py writes for today's modules (run it after adding,
    moving or renaming one)."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    spec = importlib.util.spec_from_file_location("api_pages", root / "tools" / "api_pages.py")
    api_pages = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(api_pages)
    for name, text in api_pages.pages().items():
        assert (root / "docs" / "api" / name).read_text() == text, (
            f"docs/api/{name} is stale: run python tools/api_pages.py")
