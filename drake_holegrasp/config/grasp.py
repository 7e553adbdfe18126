"""The settings of a grasp run in groups, with their defaults: loops, planning, plant,
simulation, controller, auto-grasp and sampling.

Each number is defined once, next to the code it belongs to (the complex's edge
cut-off in ``topology``, the clearance in ``grasping.planning``, ...); this module
gathers them so that a run is described by one value, recorded with its results.
No Drake import.
"""

from __future__ import annotations

import reprlib
from dataclasses import asdict, dataclass, field, replace

from ..errors import SettingError, check_setting
from ..grasping.closing import AutoGraspParams
from ..grasping.hypotheses import min_loop_length
from ..grasping.planning import DEFAULT_CLEARANCE
from ..grasping.start_pose import DEFAULT_STANDOFF
from ..grasping.task_map import ControllerParams
from ..hand.spec import DEFAULT_HAND, hand_spec
from ..objects.sampling import SamplingParams
from ..topology.loop_set import LoopSettings

#: The plant's discrete step (s): two control periods fit in each. ``benchmarks/tuning.py``
#: measures the outcomes and wall time of this step against finer ones.
DEFAULT_TIME_STEP = 0.010
#: Period of the controller (s); the auto-grasp and the TorqueSwitch run at the plant step.
DEFAULT_CONTROL_PERIOD = 0.005
#: How Procedure 1 finishes a hypothesis (procedure1.config.Procedure1Config.finish).
FINISHES = ("best-of", "controller")
#: Drake's names (MultibodyPlantConfig) of the contact models and discrete approximations.
CONTACT_MODELS = ("hydroelastic", "point", "hydroelastic_with_fallback")
CONTACT_APPROXIMATIONS = ("sap", "tamsi", "similar", "lagged")


def _short(value) -> str:
    """A value for a message, cut to one short line (without expanding a huge one)."""
    return reprlib.repr(value)


def _group(cls):
    """A field holding a group of settings: its settings may also be named flat (see
    :func:`~drake_holegrasp.config.nesting.flat_settings`)."""
    return field(default_factory=cls, metadata={"group": True})


@dataclass(frozen=True)
class PlanningSettings:
    """Which loops and segments are tried, and from where (Procedure 1's planning).

    Attributes:
        finger_thickness: the hand's finger thickness (m): a hole must be wider.
        min_loop_length: loops shorter than this cannot be grasped (m): pi times two
            finger thicknesses.
        clearance: the approach is obstructed by cloud points closer than this to the
            palm's path (m).
        standoff: start distance from the palm centre to the segment midpoint (m).
        footprint: None for the paper's single-line obstruction test, else the hand's
            half-widths (along V2, along T) for four more offset lines (m).
        approach_fallback: where the paper's approach to a segment is obstructed, take
            the freest unobstructed one turned a quarter turn either way, or reversed, in
            the segment's plane (``grasping.planning.FALLBACK_APPROACHES``); False: the
            paper's alone (the segment is rejected).
        approach_search: the same turned approaches, but only for a loop whose every
            paper approach is obstructed (the default: no loop with a finger-sized hole is
            left untried for want of the paper's one direction, and a loop with a free
            approach keeps the paper's plan exactly); the loop's record says so. A folder
            run before the search existed resumes with it and gets exactly a fresh run's
            records: the search only adds tasks to loops that had none.
        start_mode: ``"paper"``, the paper's start pose per segment; ``"sampled"``, the
            sampled power-grasp baseline's (grasping.sampled_grasps), seeded by ``start_seed``
            and the hypothesis.
    """

    finger_thickness: float = hand_spec(DEFAULT_HAND).finger_thickness
    min_loop_length: float = min_loop_length(hand_spec(DEFAULT_HAND).finger_thickness)
    clearance: float = DEFAULT_CLEARANCE
    standoff: float = DEFAULT_STANDOFF
    footprint: tuple[float, float] | None = None
    approach_fallback: bool = False
    approach_search: bool = True
    start_mode: str = "paper"
    start_seed: int = 0

    def __post_init__(self):
        for name in ("finger_thickness", "standoff"):
            check_setting(name, getattr(self, name), minimum=0, above=True)
        for name in ("min_loop_length", "clearance"):
            check_setting(name, getattr(self, name), minimum=0)
        if self.footprint is not None:
            if not isinstance(self.footprint, (tuple, list)) or len(self.footprint) != 2:
                raise SettingError(f"footprint must be two half-widths (m) or null, got "
                                   f"{_short(self.footprint)}")
            for value in self.footprint:
                check_setting("footprint", value, minimum=0, above=True)
        for name in ("approach_fallback", "approach_search"):
            check_setting(name, getattr(self, name), flag=True)
        check_setting("start_seed", self.start_seed, minimum=0, integer=True)
        if self.start_mode not in ("paper", "sampled"):
            raise ValueError(f"start_mode must be 'paper' or 'sampled', got {self.start_mode!r}")


@dataclass(frozen=True)
class PlantSettings:
    """The MultibodyPlant's settings, named as Drake's ``MultibodyPlantConfig`` names them
    (``diagrams.scene`` applies them through one); its other settings keep Drake's defaults.

    Attributes:
        time_step: the plant's discrete step (s).
        contact_model: ``"hydroelastic"`` (every hand geometry compliant, the object
            rigid-hydroelastic with its real shape), or another of Drake's names.
        discrete_contact_approximation: ``"sap"`` (couplers and PD actuators need it).
    """

    time_step: float = DEFAULT_TIME_STEP
    contact_model: str = "hydroelastic"
    discrete_contact_approximation: str = "sap"

    def __post_init__(self):
        # checked here: Drake would stop on them with an assertion deep in the plant
        check_setting("time_step", self.time_step, minimum=0, above=True)
        if self.contact_model not in CONTACT_MODELS:
            raise SettingError(f"contact_model must be one of {', '.join(CONTACT_MODELS)}, "
                               f"got {self.contact_model!r}")
        if self.discrete_contact_approximation not in CONTACT_APPROXIMATIONS:
            raise SettingError("discrete_contact_approximation must be one of "
                               f"{', '.join(CONTACT_APPROXIMATIONS)}, "
                               f"got {self.discrete_contact_approximation!r}")


@dataclass(frozen=True)
class SimulationSettings:
    """How long and how often the grasp diagram runs, and what its controller avoids.

    Attributes:
        control_period: the controller's period (s).
        motor_period: the finger motors' and clutches' (TorqueSwitch) update period (s);
            None: the plant's step.
        max_time: simulated-time limit per hypothesis (s).
        settle_time: simulated time after the last finger closed (s).
        potential_surface: what the controller's collision potential keeps the hand
            from: ``"object"``, the true mesh; ``"view"``, the cloud's filtered Delaunay
            surface (unsigned distance), all a robot has of a single view (the paper's
            Fig. 10). The obstruction test always uses the cloud's surface, and the
            physics always the true object.
    """

    control_period: float = DEFAULT_CONTROL_PERIOD
    motor_period: float | None = None
    max_time: float = 25.0
    settle_time: float = 0.3
    potential_surface: str = "object"

    def __post_init__(self):
        check_setting("control_period", self.control_period, minimum=0, above=True)
        check_setting("motor_period", self.motor_period, minimum=0, above=True, optional=True)
        check_setting("max_time", self.max_time, minimum=0, above=True)
        check_setting("settle_time", self.settle_time, minimum=0)
        if self.potential_surface not in ("object", "view"):
            raise ValueError(f"potential_surface must be 'object' or 'view', "
                             f"got {self.potential_surface!r}")


@dataclass(frozen=True)
class SceneSettings:
    """The world the object is grasped in.

    Attributes:
        table: the height (m, along the object frame's z) of a horizontal table top the
            object rests on, or None: the object floats, as the paper's does. Start poses
            with the hand below it are rejected and the grasp simulation has it (the physics
            tests do not yet). ``--table`` alone puts it under the object's lowest point
            (:func:`table_under`); a table above that point would cut the object and is
            refused where the object is known.
        hand: the hand that grasps (``hand.spec.HANDS``): ``"bh8_280"``, the Barrett
            BH8-280, or ``"shadow"``, the human-sized Shadow hand. :func:`with_hand` sets it
            with the planning's hand-size rule.
    """

    table: float | None = None
    hand: str = DEFAULT_HAND

    def __post_init__(self):
        check_setting("table", self.table, optional=True)
        hand_spec(self.hand)  # an unknown name lists the hands


def with_hand(config: GraspConfig, hand: str) -> GraspConfig:
    """The config with another hand, and the planning's finger thickness, shortest loop and
    standoff and the controller's finger pre-shape following it where they were the old
    hand's (a value set apart stays)."""
    old, new = hand_spec(config.scene.hand), hand_spec(hand)
    planning = config.planning
    if planning.standoff == old.standoff:
        planning = replace(planning, standoff=new.standoff)
    if planning.finger_thickness == old.finger_thickness:
        planning = replace(planning, finger_thickness=new.finger_thickness)
    if config.planning.min_loop_length == min_loop_length(old.finger_thickness):
        planning = replace(planning, min_loop_length=min_loop_length(new.finger_thickness))
    controller = config.controller
    if controller.preshape_fingers == old.preshape_fingers:
        controller = replace(controller, preshape_fingers=new.preshape_fingers)
    return replace(config, scene=replace(config.scene, hand=new.name), planning=planning,
                   controller=controller)


def table_under(vertices) -> float:
    """The height of a table top under an object's lowest point: (V, 3) its mesh's vertices."""
    import numpy as np

    return float(np.asarray(vertices, float)[:, 2].min())


def check_table(table: float | None, vertices) -> None:
    """Refuse a table above the lowest point of the object (``vertices`` (V, 3), its contact
    mesh's): it would cut the object."""
    if table is None:
        return
    lowest = table_under(vertices)
    if table > lowest + 1e-6:
        raise SettingError(f"table at {table:.4g} m is above the object's lowest point "
                           f"({lowest:.4g} m): it would cut the object; put it at or below "
                           "that (--table alone puts it there)")


@dataclass(frozen=True)
class GraspConfig:
    """The settings of a grasp run, with their defaults, in groups.

    Any setting of a group may also be named alone, where it is unique (``max_edge`` for
    ``loops.max_edge``): :func:`~drake_holegrasp.config.nesting.override` and config files
    accept both forms.

    Attributes:
        loops: how the loops are computed (``topology.LoopSettings``).
        planning: which loops and segments are tried, and from where.
        plant: the MultibodyPlant's settings (``MultibodyPlantConfig`` names).
        simulation: the grasp diagram's periods, time limits and collision surface.
        scene: the world the object is in (its table).
        controller: the Jacobian-transpose controller's parameters (gains, weights).
        auto_grasp: the approach and closing settings.
        sampling: how a mesh input was sampled into the cloud (points, noise, seed); None
            for a cloud that was not sampled (a file's, a camera's).
    """

    loops: LoopSettings = _group(LoopSettings)
    planning: PlanningSettings = _group(PlanningSettings)
    plant: PlantSettings = _group(PlantSettings)
    simulation: SimulationSettings = _group(SimulationSettings)
    scene: SceneSettings = _group(SceneSettings)
    controller: ControllerParams = field(default_factory=ControllerParams)
    auto_grasp: AutoGraspParams = field(default_factory=AutoGraspParams)
    sampling: SamplingParams | None = field(default_factory=SamplingParams)

    def to_json(self) -> dict:
        """The settings as JSON-ready nested dicts (recorded beside the results)."""
        return asdict(self)

    def periods(self, plant_step: float | None = None) -> dict[str, float]:
        """The update periods (s) of the discrete systems, resolved once.

        Args:
            plant_step: the plant's discrete step (None: ``plant.time_step``). The
                auto-grasp and the motors default to it: they act on contacts and motor
                angles, which change only at the plant's step.
        Returns:
            {"controller", "auto_grasp", "motors"}.
        """
        step = self.plant.time_step if plant_step is None else float(plant_step)
        return {"controller": self.simulation.control_period,
                "auto_grasp": self.auto_grasp.period or step,
                "motors": self.simulation.motor_period or step}


def straight_finish(config: GraspConfig) -> GraspConfig:
    """The approach-and-close finish of a config: no controller iterations (converged at
    once), the open flat hand, and an approach long enough to reach the target from the
    start pose; everything else as ``config``."""
    controller = replace(config.controller, max_iterations=0, preshape_fingers=0.0)
    auto = replace(config.auto_grasp, max_travel=config.planning.standoff + 0.1)
    return replace(config, controller=controller, auto_grasp=auto)
