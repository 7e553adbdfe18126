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


def _documented_ports(cls) -> dict:
    """The ``.. pydrake_system::`` block of a class's docstring, as YAML."""
    import textwrap

    import yaml

    doc = inspect.getdoc(cls)
    block = doc.split(".. pydrake_system::", 1)[1]
    lines = []
    for line in block.splitlines()[1:]:
        if line.strip() and not line.startswith(" "):
            break
        lines.append(line)
    return yaml.safe_load(textwrap.dedent("\n".join(lines)))


def test_every_pydrake_system_block_lists_the_ports_the_system_declares():
    """Each LeafSystem of a full grasp diagram (recording, loop extraction), the tester's
    HoldSource and the depth view's PointCloudNoise: its block's name and port lists equal the
    system's, in order."""
    import numpy as np
    from pydrake.geometry import Meshcat
    from pydrake.systems.framework import LeafSystem

    from drake_holegrasp.diagrams.depth_view import PointCloudNoise
    from drake_holegrasp.diagrams.grasp_diagram import build_grasp_diagram
    from drake_holegrasp.evaluation.protocols import cage_protocol
    from drake_holegrasp.evaluation.tester import GraspTester
    from drake_holegrasp.objects import make_object, sample_surface

    ring = make_object("torus")
    points = sample_surface(ring, 800, 0.0, seed=0)
    g = build_grasp_diagram(points, ring, meshcat=Meshcat())
    tester = GraspTester(ring)
    systems = [*g.diagram.GetSystems(), tester._setup(cage_protocol(1.0)).source,
               PointCloudNoise()]
    ours = [s for s in systems if isinstance(s, LeafSystem)
            and type(s).__module__.startswith("drake_holegrasp.")]
    documented = {cls for _, cls in _public_objects()
                  if inspect.isclass(cls) and issubclass(cls, LeafSystem)}
    assert {type(s) for s in ours} == documented, "a system not in a diagram here"
    for system in ours:
        block = _documented_ports(type(system))
        inputs = [system.get_input_port(i).get_name() for i in range(system.num_input_ports())]
        outputs = [system.get_output_port(i).get_name()
                   for i in range(system.num_output_ports())]
        assert block["name"] == type(system).__name__
        assert (block.get("input_ports") or []) == inputs, type(system).__name__
        assert (block.get("output_ports") or []) == outputs, type(system).__name__
    assert np.isfinite(points).all()
