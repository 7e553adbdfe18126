"""Runs record what made them: package version, commit and library versions."""

from __future__ import annotations

import json
import logging
from importlib import metadata

import numpy as np
import pytest

from drake_holegrasp.errors import RunFolderError
from drake_holegrasp.evaluation.records import HypothesisRecord
from drake_holegrasp.provenance import (
    TRACKED_DISTRIBUTIONS,
    provenance,
    provenance_differences,
    provenance_line,
)
from drake_holegrasp.runs.folder import run_setup
from drake_holegrasp.runs.store import RUN_SETUP, RunStore


def test_provenance_names_the_installed_versions():
    prov = provenance()
    assert set(prov["versions"]) == set(TRACKED_DISTRIBUTIONS)
    assert prov["versions"]["numpy"] == metadata.version("numpy") == np.__version__
    assert prov["drake_holegrasp"] == metadata.version("drake_holegrasp")
    if prov["git"] is not None:  # a checkout, as in CI
        assert len(prov["git"]["commit"]) == 40 and isinstance(prov["git"]["dirty"], bool)
    line = provenance_line(prov)
    assert f"numpy {np.__version__}" in line and "drake " in line


def _setup(grasp=None, drake="1.51.1"):
    setup = run_setup(grasp or {"max_time": 25.0}, False, None, np.zeros((3, 3)),
                      vertices=np.zeros((3, 3)), faces=np.zeros((1, 3), dtype=int))
    setup["provenance"] = {**setup["provenance"],
                           "versions": {**setup["provenance"]["versions"], "drake": drake}}
    return setup


def _store_one(folder, setup):
    with RunStore(folder, setup) as store:
        store.add(HypothesisRecord("L00S000", 0, 0, True, max_linking=1.0))
        store.export()


def test_a_resume_with_other_versions_warns_in_one_line_and_keeps_the_old_record(tmp_path,
                                                                                  caplog):
    _store_one(tmp_path, _setup(drake="1.50.0"))
    with caplog.at_level(logging.WARNING):
        _store_one(tmp_path, _setup(drake="1.51.1"))
    (message,) = [r.getMessage() for r in caplog.records]
    assert "other versions" in message and "drake 1.50.0 -> 1.51.1" in message
    assert "\n" not in message
    saved = json.loads((tmp_path / RUN_SETUP).read_text())
    assert saved["earlier_provenance"][0]["versions"]["drake"] == "1.50.0"
    # Versions are not settings: no refusal. Settings still are.
    with pytest.raises(RunFolderError, match="max_time"):
        RunStore(tmp_path, _setup({"max_time": 5.0}))


def test_the_same_versions_resume_silently(tmp_path, caplog):
    _store_one(tmp_path, _setup())
    with caplog.at_level(logging.WARNING):
        _store_one(tmp_path, _setup())
    assert caplog.records == []
    assert provenance_differences(_setup()["provenance"], _setup()["provenance"]) == []
