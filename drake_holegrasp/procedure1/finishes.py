"""The grasp config each simulated hypothesis ran with, in one place: the run's controller
or its approach-and-close (the finish), a grasp-search variant's other pre-shape spread, and
the force-closure grip's open hand. The workers build diagrams from it, and the recordings
and the exported grasps replay it."""

from __future__ import annotations

from dataclasses import replace

import trimesh

from ..config import GraspConfig, straight_finish
from ..evaluation.records import HypothesisRecord
from .grip import grip_config, grip_preshape

#: The paper's controller finish (the other, "straight", is approach-and-close).
CONTROLLER = "controller"


def finish_config(grasp: GraspConfig, finish: str, spread: float | None = None) -> GraspConfig:
    """The run's grasp config ``grasp`` for a finish ("controller" or "straight"), the
    hand's pre-shape spread set to ``spread`` (rad) when one is given."""
    config = grasp if finish == CONTROLLER else straight_finish(grasp)
    if spread is None:
        return config
    return replace(config, controller=replace(config.controller, preshape_spread=float(spread)))


def record_config(record: HypothesisRecord, grasp: GraspConfig,
                  mesh: trimesh.Trimesh | None = None) -> GraspConfig:
    """The grasp config ``record``'s grasp ran with, in a run whose config is ``grasp``
    (``mesh``: the object's, which a top-down grip's approach on a table depends on)."""
    if record.is_grip:
        return grip_config(grasp, *grip_preshape(record.grip), mesh=mesh)
    return finish_config(grasp, record.finish or CONTROLLER, record.preshape_spread)
