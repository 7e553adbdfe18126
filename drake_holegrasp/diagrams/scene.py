"""A MultibodyPlant scene: a hand (the Barrett by default), an object, optional floor, Meshcat.

One function builds the plant the way every simulation here needs it, from a
``config.PlantSettings`` applied as Drake's ``MultibodyPlantConfig``: by default discrete SAP
(couplers and PD actuators), hydroelastic-only contact (every hand geometry compliant, the
object rigid-hydroelastic with its real shape).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import trimesh
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from ..config import PlantSettings
from ..hand.assembly import add_hand
from ..hand.plant import Hand
from ..hand.spec import DEFAULT_HAND
from ..objects.in_plant import add_floor, add_mesh_object
from ..objects.mass import DEFAULT_DENSITY
from ..systems.torque_switch import TorqueSwitch


@dataclass
class HandScene:
    """Handles of a built (finalised) scene."""

    builder: DiagramBuilder
    plant: MultibodyPlant
    scene_graph: SceneGraph
    hand: Hand
    object_body: object | None
    meshcat: Meshcat | None
    visualizer: MeshcatVisualizer | None


def make_hand_scene(
    start: RigidTransform | None = None,
    object_mesh: trimesh.Trimesh | None = None,
    *,
    object_pose: RigidTransform | None = None,
    object_welded: bool = True,
    floor_height: float | None = None,
    plant: PlantSettings | None = None,
    meshcat: Meshcat | None = None,
    builder: DiagramBuilder | None = None,
    object_mu: float = 0.6,
    object_density: float = DEFAULT_DENSITY,
    object_gravity: bool = True,
    p_initial=None,
    hand: str = DEFAULT_HAND,
) -> HandScene:
    """Build plant + scene graph with the hand (and an object) in a DiagramBuilder.

    Args:
        start: X_WS of the hand at p = 0.
        object_mesh: a watertight object mesh (object frame), or None.
        object_pose: X_WO.
        object_welded: weld the object (the paper's setting) or leave it free.
        floor_height: add a compliant floor with its top at this height.
        plant: the plant's settings (None: ``PlantSettings()``).
        meshcat: if given, a MeshcatVisualizer (illustration role) is added.
        builder: an existing builder to add to.
        object_mu: the object's friction coefficient; contact friction combines as
            2 mu1 mu2 / (mu1 + mu2), so 0 makes every contact frictionless.
        object_density: kg/m^3, for a free object's mass and inertia.
        object_gravity: whether gravity acts on the object (the cage test applies
            its own loads instead).
        p_initial: (10,) the hand's default p (zeros: a flat, open hand at the start).
        hand: which hand (``hand.spec.HANDS``; the BH8-280 by default).
    """
    builder = builder or DiagramBuilder()
    settings = plant or PlantSettings()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(**asdict(settings)), builder)
    hand = add_hand(plant, start, hand=hand, p_initial=p_initial)
    body = None
    if object_mesh is not None:
        body = add_mesh_object(plant, object_mesh, pose=object_pose, welded=object_welded,
                               density=object_density, mu=object_mu)
        if not object_gravity:
            plant.set_gravity_enabled(body.model_instance(), False)
    if floor_height is not None:
        add_floor(plant, floor_height)
    plant.Finalize()
    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration))
    return HandScene(builder, plant, scene_graph, hand, body, meshcat, visualizer)


def drive_hand(scene: HandScene, motor_command, motor_initial=(0.0, 0.0, 0.0),
               period: float | None = None) -> TorqueSwitch:
    """Drive the hand from a (10,) motor-command output port through its TorqueSwitch.

    Args:
        scene: a scene from :func:`make_hand_scene` (not yet built).
        motor_command: an OutputPort of p commands (base pose, spread, three motors).
        motor_initial: (3,) the finger motors' angles at the start.
        period: the motors' and clutches' update period (s); None: the plant's step (the
            discrete plant reads their command, and they read its state, only then).

    Returns:
        The TorqueSwitch, wired between the port and the plant's desired-state input.
    """
    b, plant = scene.builder, scene.plant
    switch = b.AddSystem(TorqueSwitch(scene.hand, period=period or plant.time_step(),
                                      motor_initial=motor_initial))
    switch.set_name("torque_switch")
    b.Connect(motor_command, switch.GetInputPort("motor_command"))
    b.Connect(plant.get_state_output_port(), switch.GetInputPort("plant_state"))
    b.Connect(switch.GetOutputPort("desired_state"),
              plant.get_desired_state_input_port(scene.hand.instance))
    return switch
