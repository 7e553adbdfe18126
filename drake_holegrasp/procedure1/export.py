"""A run's grasps for a robot: ``grasps.json`` and ``grasps.yaml``, every simulated grasp in
rank order with its palm poses in the object's frame, joint angles by name, pre-grasp and
approach (:mod:`drake_holegrasp.hand.grasp_export`), and what the tests found; read back with
:func:`read_grasps`, which refuses a file for another hand or another object."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import trimesh

from ..errors import InputFileError
from ..evaluation.ranking import ranked
from ..evaluation.records import HypothesisRecord
from ..objects.cache import array_digest, write_atomically
from ..provenance import provenance
from .config import Procedure1Config
from .finishes import record_config

GRASPS_JSON, GRASPS_YAML = "grasps.json", "grasps.yaml"
OBJECT_FRAME = ("the input file's frame after --units and --scale (m); X_WO places it in "
                "the world the grasps were simulated in (z up, the table horizontal there): "
                "the identity unless --object-pose turned the object about the file's origin")


def mesh_digest(mesh: trimesh.Trimesh) -> str:
    """The digest of the contact mesh a grasp was simulated on (vertices and faces)."""
    return array_digest(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64),
                        length=40)


def object_doc(name: str, mesh: trimesh.Trimesh) -> dict:
    """What an exported grasp says of its object: its name, frame and mesh digest (which
    :func:`read_grasps` checks)."""
    return {"name": name, "frame": OBJECT_FRAME, "mesh_digest": mesh_digest(mesh)}


def grasp_quality(record: HypothesisRecord) -> dict:
    """What the record says of how well the grasp holds."""
    out = {"kind": record.kind or "cage", "max_linking": record.max_linking,
           "escape_load_g": record.load_g, "finish": record.finish}
    if record.grip is not None:
        out["epsilon"] = record.grip["epsilon"]
    if record.cage is not None:
        out["caged_without_friction"] = record.caged_without_friction
        out["caged_with_friction"] = record.caged_with_friction
    if record.pick_check is not None:
        out["picked_in_check"] = record.pick_check.held  # the run's own pick test
    if record.validation:
        out["held"] = {name: result.held for name, result in record.validation.items()}
    return out


def closing_doc(config) -> dict:
    """How a grasp's fingers closed (its GraspConfig's auto-grasp): one by one or together,
    and whether the palm followed the fingertips along its normal as they closed (a top-down
    grip on a table): then its final pose is not reached by a straight approach with the
    fingers open, and a robot replays its approach's waypoints instead."""
    auto = config.auto_grasp
    return {"fingers": "together" if auto.close_together else "one by one",
            "palm_follows_tips": bool(auto.level_tips)}


def grasps_document(records: list[HypothesisRecord], config: Procedure1Config,
                    mesh: trimesh.Trimesh, *, label: str = "",
                    X_WO: np.ndarray | None = None) -> dict:
    """The ranked simulated grasps of a run, exported (see the module): ``mesh`` as
    simulated (in the world), ``X_WO`` (4, 4) the pose there of the frame the grasps are
    given in (None: the identity)."""
    from pydrake.math import RigidTransform

    from ..hand.grasp_export import GRASP_FORMAT, export_grasp, hand_model

    X = np.eye(4) if X_WO is None else np.asarray(X_WO, float)
    grasps = []
    for rank, r in enumerate(ranked([r for r in records if r.simulated]), 1):
        grasp_config = record_config(r, config.grasp, mesh)
        exported = export_grasp(r, p_start=grasp_config.controller.initial_state(),
                                hand=config.grasp.scene.hand, X_WO=RigidTransform(X))
        del exported["hand"]  # one hand for every grasp: said once, at the top
        grasps.append({"rank": rank, "key": r.key, "loop": r.loop, "segment": r.segment,
                       "quality": grasp_quality(r), "closing": closing_doc(grasp_config),
                       **exported})
    return {"format": GRASP_FORMAT, "hand": hand_model(config.grasp.scene.hand),
            "object": object_doc(label, mesh),
            "X_WO": X.tolist(),
            "table": (None if config.grasp.scene.table is None else
                      {"height": config.grasp.scene.table, "normal": [0.0, 0.0, 1.0],
                       "frame": "world"}),
            "grasps": grasps, "provenance": provenance()}


def write_grasps(out: Path, records: list[HypothesisRecord], config: Procedure1Config,
                 mesh: trimesh.Trimesh, *, label: str = "",
                 X_WO: np.ndarray | None = None) -> Path:
    """Write ``grasps.json`` and ``grasps.yaml`` in ``out`` (atomically); returns the JSON's
    path."""
    import yaml

    doc = grasps_document(records, config, mesh, label=label, X_WO=X_WO)
    write_atomically(out / GRASPS_YAML,
                     yaml.safe_dump(doc, sort_keys=False, default_flow_style=None))
    return write_atomically(out / GRASPS_JSON, json.dumps(doc, indent=1, allow_nan=False))


def read_grasps(path: str | Path, mesh: trimesh.Trimesh | None = None) -> list[dict]:
    """The grasps of a ``grasps.json`` (or ``.yaml``), each with the file's ``hand`` (for
    :func:`~drake_holegrasp.hand.grasp_export.held_state`).

    Args:
        mesh: the object as loaded now, as simulated (turned as ``--object-pose`` did) or in
            its file's frame (turned here by the file's ``X_WO``); its digest must be the
            file's.

    Raises:
        InputFileError: unreadable, another format or hand, or (``mesh``) another object.
    """
    import yaml

    from ..hand.grasp_export import GRASP_FORMAT, hand_of

    path = Path(path)
    try:
        text = path.read_text()
        doc = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    except (OSError, ValueError, yaml.YAMLError) as exc:
        raise InputFileError(f"{path}: not a readable grasp file ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != GRASP_FORMAT:
        raise InputFileError(f"{path}: not a {GRASP_FORMAT} grasp file")
    hand_of(doc, f"{path}: its grasps")  # a hand of this package's, or refused
    if mesh is not None and (doc.get("object") or {}).get("mesh_digest") not in _digests(
            mesh, doc):
        raise InputFileError(f"{path}: its grasps are for another object (mesh digest "
                             f"{(doc.get('object') or {}).get('mesh_digest')}, this one's "
                             f"{mesh_digest(mesh)}): load the object with the same file, "
                             "--units, --scale, --object-pose and sampling")
    return [{**g, "hand": doc["hand"]} for g in doc.get("grasps") or []]


def _digests(mesh: trimesh.Trimesh, doc: dict) -> tuple[str, str]:
    """The digests ``mesh`` may match: as it is, and turned by the document's ``X_WO`` (the
    file's mesh, turned as the run turned it: the same operation, the same bits)."""
    try:
        X_WO = np.asarray(doc.get("X_WO", np.eye(4)), float).reshape(4, 4)
    except ValueError:
        X_WO = np.eye(4)
    return mesh_digest(mesh), mesh_digest(mesh.copy().apply_transform(X_WO))
