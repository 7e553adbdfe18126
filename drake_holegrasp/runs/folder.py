"""What a results folder was run with, so that a resumed run never mixes set-ups.

A run stores finished hypotheses as they come and a rerun skips them. That is only right if
the rerun asks for what the folder holds: the same object and the same settings. The set-up
below is stored with the records (:mod:`.store`); a rerun with another one is refused
with the settings that differ, instead of silently merging two experiments.
"""

from __future__ import annotations

import hashlib
import json

import numpy as np

from ..config import GraspConfig, nested_form
from ..provenance import provenance


def run_setup(grasp_settings: dict, cage: bool, object_mass: float | None,
              points: np.ndarray, *, vertices: np.ndarray, faces: np.ndarray,
              loops: list[np.ndarray] | None = None,
              validation: float | None = None, procedure: dict | None = None) -> dict:
    """What a folder's hypothesis records depend on (JSON-ready).

    Args:
        grasp_settings: the grasp run's settings (``GraspConfig.to_json()``).
        cage: whether the records hold cage tests; object_mass: the cage test's (kg).
        points: (N, 3) the cloud; vertices (V, 3), faces (F, 3): the object's mesh.
        loops: each planned loop's vertex indices. Records are keyed by loop index, so a
            change of the loop set (a new default filter, say) must not resume: it is
            compared whatever settings the package has gained since.
        validation: the density the benchmark's validations ran with; None: none ran
            (then the key is left out, so folders from before it still resume).
        procedure: Procedure 1's own settings that change the records (its finish and
            scoring); None leaves the key out.
    """
    digest = hashlib.sha1()
    for array in (points, vertices, faces):
        digest.update(np.ascontiguousarray(array).tobytes())
    setup = {"grasp": grasp_settings, "cage": bool(cage), "object_mass": object_mass,
             "object_sha1": digest.hexdigest(), "provenance": provenance()}
    if validation is not None:
        setup["validation_density"] = validation
    if procedure is not None:
        setup["procedure"] = procedure
    if loops is not None:
        loop_digest = hashlib.sha1()
        for vertices_of_loop in loops:
            loop_digest.update(np.ascontiguousarray(vertices_of_loop, dtype=np.int64).tobytes())
            loop_digest.update(b"|")
        setup["loops_sha1"] = loop_digest.hexdigest()
    return json.loads(json.dumps(setup))  # tuples as lists, as read back


def upgrade_setup(setup: dict) -> dict:
    """A stored run set-up in today's form: grasp settings recorded flat (before the
    settings had groups, e.g. ``max_edge`` for ``loops.max_edge``) moved to their groups,
    so that a folder from then is compared setting by setting, and still resumes."""
    if not isinstance(setup.get("grasp"), dict):
        return setup
    return {**setup, "grasp": nested_form(setup["grasp"], GraspConfig, "the stored run set-up")}
