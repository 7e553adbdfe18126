"""Does an object rest where it is put on a table? The object alone, free, on the table under
gravity for a couple of seconds: an object that falls over (a ring standing on its rim) cannot
be picked as it is modelled, though a pick test that starts from the closed grasp, as ours
does, never sees it fall.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass

import numpy as np
import trimesh

from ..objects.mass import DEFAULT_DENSITY

log = logging.getLogger(__name__)

#: At rest: the centre of mass moves less than this (m) and the object turns less (deg).
REST_MOVE, REST_TURN = 0.002, 1.0
#: How long the object is left alone on the table (s).
REST_SECONDS = 2.0


@dataclass(frozen=True)
class RestCheck:
    """What the object did alone on the table.

    Attributes:
        moved: how far its centre of mass moved (m); drop: its height change (m, negative
            down); turned: how far it turned (deg); seconds: for how long.
    """

    moved: float
    drop: float
    turned: float
    seconds: float

    @property
    def rests(self) -> bool:
        return bool(self.moved < REST_MOVE and self.turned < REST_TURN)

    @property
    def warning(self) -> str | None:
        """One line for a user when the object does not rest (None when it does)."""
        if self.rests:
            return None
        return (f"the object does not rest on the table as it is placed: alone there its "
                f"centre moves {100 * self.moved:.1f} cm ({100 * self.drop:+.1f} cm in "
                f"height) and it turns {self.turned:.0f} deg in {self.seconds:g} s; the pick "
                "test starts from the closed grasp and does not see this. Turn it into a pose "
                "it rests in: --object-pose settled (objects.resolve_input(pose=\"settled\"))")

    def to_json(self) -> dict:
        return {**asdict(self), "rests": self.rests}


def warn_unless_at_rest(mesh: trimesh.Trimesh, table: float | None, *,
                        density: float = DEFAULT_DENSITY, label: str | None = None
                        ) -> RestCheck | None:
    """With a table (None: none, nothing done): :func:`rest_on_table`, logged as a warning
    (after ``label``) when the object does not rest, with the turn ``--object-pose settled``
    would give it."""
    if table is None:
        return None
    rest = rest_on_table(mesh, table, density=density)
    if rest.warning:
        said = rest.warning + _settled_words(mesh)
        log.warning("%s", said if label is None else f"{label}: {said}")
    return rest


def _settled_words(mesh: trimesh.Trimesh) -> str:
    """What ``--object-pose settled`` would do to ``mesh``, as the warning's last words."""
    from ..errors import ObjectError
    from ..objects.object_pose import object_pose

    try:
        turn = object_pose("settled", mesh)
    except ObjectError:
        return ""
    if turn.is_identity:  # a resting pose by the hull that the simulation still sees move
        return ", which keeps its pose here: the hull rests, the contact does not quite"
    return f", which would turn it by {turn.how}"


def table_size(mesh: trimesh.Trimesh) -> float:
    """The side (m) of a square table slab under ``mesh`` (its own frame) that holds it: at
    least 2 m, and twice as wide as the object reaches from the origin either way."""
    return max(2.0, 4.0 * float(np.abs(np.asarray(mesh.bounds, float)[:, :2]).max()))


def rest_on_table(mesh: trimesh.Trimesh, table: float, *, seconds: float = REST_SECONDS,
                  density: float = DEFAULT_DENSITY) -> RestCheck:
    """Leave ``mesh`` (its own frame, free) on a table at height ``table`` (m, at or under its
    lowest point) for ``seconds`` under gravity, on a slab wide enough to hold it
    (:func:`table_size`)."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from ..config import PlantSettings
    from ..objects.in_plant import add_floor, add_mesh_object

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        **asdict(PlantSettings(time_step=0.004))), builder)
    body = add_mesh_object(plant, mesh, pose=RigidTransform(), welded=False, density=density)
    add_floor(plant, table, size=table_size(mesh))
    plant.Finalize()
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    com = body.default_com()
    before = plant.EvalBodyPoseInWorld(context, body).multiply(com)
    simulator.AdvanceTo(seconds)
    pose = plant.EvalBodyPoseInWorld(context, body)
    after = pose.multiply(com)
    return RestCheck(float(np.linalg.norm(after - before)), float(after[2] - before[2]),
                     float(np.degrees(pose.rotation().ToAngleAxis().angle())), float(seconds))
