"""What a results folder was run with, so that a resumed run never mixes set-ups.

A run appends finished hypotheses to ``hypotheses.jsonl`` and a rerun skips them. That is
only right if the rerun asks for what the folder holds: the same object and the same
settings. ``run_setup.json`` records both beside the log; a rerun with another set-up is
refused with the settings that differ, instead of silently merging two experiments.
"""

from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path

import numpy as np

from ..errors import RunFolderError
from ..provenance import provenance, provenance_differences

log = logging.getLogger(__name__)

RUN_SETUP = "run_setup.json"


def run_setup(grasp_settings: dict, cage: bool, object_mass: float | None,
              points: np.ndarray, vertices: np.ndarray, faces: np.ndarray) -> dict:
    """What a folder's hypothesis records depend on (JSON-ready).

    Args:
        grasp_settings: the grasp run's settings (``GraspConfig.to_json()``).
        cage: whether the records hold cage tests; object_mass: the cage test's (kg).
        points: (N, 3) the cloud; vertices (V, 3), faces (F, 3): the object's mesh.
    """
    digest = hashlib.sha1()
    for array in (points, vertices, faces):
        digest.update(np.ascontiguousarray(array).tobytes())
    setup = {"grasp": grasp_settings, "cage": bool(cage), "object_mass": object_mass,
             "object_sha1": digest.hexdigest(), "provenance": provenance()}
    return json.loads(json.dumps(setup))  # tuples as lists, as read back


def setup_differences(old: dict, new: dict, prefix: str = "") -> list[str]:
    """The settings that differ between two run set-ups, as ``name: old -> new``.

    Only settings both record are compared: one added to the package since the old run
    defaults to what the package did before it existed. The versions that made a run are not
    settings (see :func:`claim_folder`)."""
    out = []
    for key in sorted((set(old) & set(new)) - {"provenance", "earlier_provenance"}):
        a, b = old.get(key), new.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            out += setup_differences(a, b, f"{prefix}{key}.")
        elif a != b:
            out.append(f"{prefix}{key}: {a} -> {b}")
    return out


def claim_folder(out: Path, setup: dict, log_name: str = "hypotheses.jsonl") -> None:
    """Record ``setup`` in ``out``, refusing a folder whose log was run with another one.

    A resumed run made with other versions (or at another commit) is not refused, but warned
    of in one line: its records may differ in the last digits.

    Raises:
        RunFolderError: ``out`` holds hypotheses of a different object or settings.
    """
    path, records = out / RUN_SETUP, out / log_name
    if records.exists() and records.stat().st_size > 0:
        if path.exists():
            old = json.loads(path.read_text())
            versions = provenance_differences(old.get("provenance"), setup["provenance"])
            if versions:
                log.warning("%s: resuming records made with other versions (%s)", out,
                            "; ".join(versions))
                # Keep what made the earlier records.
                earlier = old.get("earlier_provenance", []) + [old.get("provenance")]
                setup = {**setup, "earlier_provenance": earlier}
            diff = setup_differences(old, setup)
            if diff:
                shown = "; ".join(diff[:4]) + ("; ..." if len(diff) > 4 else "")
                raise RunFolderError(
                    f"{out} holds hypotheses run with another set-up ({shown}); resuming "
                    f"would mix the two. Use another --out, or delete {records} to start "
                    "this folder again.")
        else:
            log.warning("%s has no %s (an older run): resuming without checking that its "
                        "set-up is this one", out, RUN_SETUP)
    path.write_text(json.dumps(setup, indent=1))
