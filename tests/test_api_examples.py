"""The API reference's examples run as written (issue 40: an example per public entry point):
each ``Example:`` section of the entry points' docstrings is a doctest, run here. The one
that runs Procedure 1 end to end is slow and runs with ``-m slow``."""

from __future__ import annotations

import doctest
import importlib

import pytest

#: The entry points a user starts from (docs/python.md walks through them), by module.
ENTRY_POINTS = {
    "drake_holegrasp.topology.loops": ["compute_loops"],
    "drake_holegrasp.topology.linking": ["gauss_linking"],
    "drake_holegrasp.topology.winding": ["winding_number"],
    "drake_holegrasp.objects.shapes": ["make_object"],
    "drake_holegrasp.objects.sampling": ["sample_surface"],
    "drake_holegrasp.objects.io": ["resolve_input"],
    "drake_holegrasp.config.nesting": ["override"],
    "drake_holegrasp.config.files": ["load_config"],
    "drake_holegrasp.procedure1.manifest": ["load_manifest"],
    "drake_holegrasp.procedure1.plan": ["plan_procedure1"],
    "drake_holegrasp.hand.assembly": ["add_barrett_hand", "add_hand"],
    "drake_holegrasp.systems.auto_grasp": ["Phase"],
    "drake_holegrasp.diagrams.grasp_run": ["grasp_object"],
    "drake_holegrasp.evaluation.tester": ["GraspTester"],
    "drake_holegrasp.procedure1.run": ["run_procedure1"],
}
SLOW = {"run_procedure1"}
CASES = [(module, name) for module, names in ENTRY_POINTS.items() for name in names]


def _examples(module: str, name: str) -> list[doctest.DocTest]:
    mod = importlib.import_module(module)
    obj = getattr(mod, name)
    tests = doctest.DocTestFinder(recurse=False).find(obj, name, module=mod,
                                                       globs=vars(mod).copy())
    return [t for t in tests if t.examples]


def test_every_entry_point_has_an_example():
    missing = [f"{m}.{n}" for m, n in CASES
               if "Example:" not in (getattr(importlib.import_module(m), n).__doc__ or "")
               or not _examples(m, n)]
    assert not missing, missing


@pytest.mark.parametrize("module,name", [
    pytest.param(m, n, marks=pytest.mark.slow) if n in SLOW else (m, n) for m, n in CASES])
def test_the_example_runs_as_written(module, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for test in _examples(module, name):
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0 and result.failed == 0, f"{module}.{name}: {result}"
