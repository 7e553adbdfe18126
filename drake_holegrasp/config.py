"""Every default of a grasp run, in one dataclass that the CLI, Procedure 1 and the
grasp diagram all read.

Each number is defined once, next to the code it belongs to (the complex's edge
cut-off in ``topology``, the clearance in ``grasping.planning``, ...); this module
gathers them so that a run is described by one value, recorded with its results.
No Drake import.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields, is_dataclass, replace
from pathlib import Path

from .errors import InputFileError
from .grasping.closing import AutoGraspParams
from .grasping.hypotheses import min_loop_length
from .grasping.planning import DEFAULT_CLEARANCE
from .grasping.start_pose import DEFAULT_STANDOFF
from .grasping.task_map import ControllerParams
from .hand.barrett_sdf import FINGER_THICKNESS
from .objects.sampling import SamplingParams
from .topology import DEFAULT_MAX_EDGE
from .topology.holes import DEFAULT_HOLE_RATIO
from .topology.loop_set import LOOP_OPTIONS
from .topology.loops import DEFAULT_MAX_SEGMENT


class ConfigFileError(InputFileError):
    """A config file that cannot be read, or names a setting that does not exist."""


#: The plant's discrete step (s): two control periods fit in each. ``benchmarks/tuning.py``
#: measures the outcomes and wall time of this step against finer ones.
DEFAULT_TIME_STEP = 0.010
#: Period of the controller (s); the auto-grasp and the TorqueSwitch run at the plant step.
DEFAULT_CONTROL_PERIOD = 0.005
#: How Procedure 1 finishes a hypothesis (procedure1.config.Procedure1Config.finish).
FINISHES = ("best-of", "controller")


@dataclass(frozen=True)
class GraspConfig:
    """The settings of a grasp run, with their defaults.

    Attributes:
        max_edge: the filtered Delaunay complex keeps edges up to this long (m), or a named
            scale resolved per cloud: "spacing" (the default, 2.5 x the median 6th-neighbour
            distance) or "auto" (from persistence).
        max_segment: segment length of the refined loops (m).
        fill_voids: loops of the solid (enclosed voids filled); False: the raw complex.
        min_persistence: drop loops whose death / birth ratio is below this (None: keep).
        holes: ``"holes"`` drops the tears of a sparse surface by the empty-disc test
            (topology.holes); ``"all"`` keeps every class of H1.
        hole_ratio: the empty-disc test's threshold (aperture / local point spacing).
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
        potential_surface: what the controller's collision potential keeps the hand
            from: ``"object"``, the true mesh; ``"view"``, the cloud's filtered Delaunay
            surface (unsigned distance), all a robot has of a single view (the paper's
            Fig. 10). The obstruction test always uses the cloud's surface, and the
            physics always the true object.
        start_mode: ``"paper"``, the paper's start pose per segment; ``"sampled"``, the
            sampled power-grasp baseline's (grasping.sampled_grasps), seeded by ``start_seed``
            and the hypothesis.
        time_step: the plant's discrete step (s).
        control_period: the controller's period (s).
        motor_period: the finger motors' and clutches' (TorqueSwitch) update period (s);
            None: the plant's step.
        max_time: simulated-time limit per hypothesis (s).
        settle_time: simulated time after the last finger closed (s).
        controller: the Jacobian-transpose controller's parameters (gains, weights).
        auto_grasp: the approach and closing settings.
        sampling: how a mesh input was sampled into the cloud (points, noise, seed); None
            for a cloud that was not sampled (a file's, a camera's).
    """

    max_edge: float | str = DEFAULT_MAX_EDGE
    max_segment: float = DEFAULT_MAX_SEGMENT
    fill_voids: bool = True
    min_persistence: float | None = None
    holes: str = "holes"
    hole_ratio: float = DEFAULT_HOLE_RATIO
    finger_thickness: float = FINGER_THICKNESS
    min_loop_length: float = min_loop_length(FINGER_THICKNESS)
    clearance: float = DEFAULT_CLEARANCE
    standoff: float = DEFAULT_STANDOFF
    footprint: tuple[float, float] | None = None
    approach_fallback: bool = False
    potential_surface: str = "object"
    start_mode: str = "paper"
    start_seed: int = 0
    time_step: float = DEFAULT_TIME_STEP
    control_period: float = DEFAULT_CONTROL_PERIOD
    motor_period: float | None = None
    max_time: float = 25.0
    settle_time: float = 0.3
    controller: ControllerParams = field(default_factory=ControllerParams)
    auto_grasp: AutoGraspParams = field(default_factory=AutoGraspParams)
    sampling: SamplingParams | None = field(default_factory=SamplingParams)

    def __post_init__(self):
        if self.start_mode not in ("paper", "sampled"):
            raise ValueError(f"GraspConfig.start_mode must be 'paper' or 'sampled', "
                             f"got {self.start_mode!r}")
        if self.potential_surface not in ("object", "view"):
            raise ValueError(f"GraspConfig.potential_surface must be 'object' or 'view', "
                             f"got {self.potential_surface!r}")

    def to_json(self) -> dict:
        """The settings as JSON-ready nested dicts (recorded beside the results)."""
        return asdict(self)

    def loop_options(self) -> dict:
        """The loop settings, as ``topology.compute_loop_set`` and ``LoopExtractor`` take
        them (keyword arguments)."""
        return {name: getattr(self, name) for name in LOOP_OPTIONS}

    def periods(self, plant_step: float | None = None) -> dict[str, float]:
        """The update periods (s) of the discrete systems, resolved once.

        Args:
            plant_step: the plant's discrete step (None: ``time_step``). The auto-grasp
                and the motors default to it: they act on contacts and motor angles, which
                change only at the plant's step.
        Returns:
            {"controller", "auto_grasp", "motors"}.
        """
        step = self.time_step if plant_step is None else float(plant_step)
        return {"controller": self.control_period,
                "auto_grasp": self.auto_grasp.period or step,
                "motors": self.motor_period or step}


def straight_finish(config: GraspConfig) -> GraspConfig:
    """The approach-and-close finish of a config: no controller iterations (converged at
    once), the open flat hand, and an approach long enough to reach the target from the
    start pose; everything else as ``config``."""
    controller = replace(config.controller, max_iterations=0, preshape_fingers=0.0)
    auto = replace(config.auto_grasp, max_travel=config.standoff + 0.1)
    return replace(config, controller=controller, auto_grasp=auto)



def config_from_dict(doc: dict, cls: type = GraspConfig, where: str = "the config", *,
                     defaults=None):
    """A config dataclass (``cls``, e.g. GraspConfig or Procedure1Config) from nested
    mappings, as ``to_json`` writes them: settings left out keep their defaults, lists
    become tuples, and a setting ``cls`` does not have is refused with the ones it has.

    Args:
        doc: {setting: value}, with a mapping for each nested dataclass (``controller``,
            ``auto_grasp``, ...).
        cls: the dataclass to build.
        where: how to name the source in an error (e.g. the file).
        defaults: a ``cls`` whose values the settings left out keep (None: ``cls()``), as
            ``LoadScenario``'s ``defaults``.
    """
    if not isinstance(doc, dict):
        raise ValueError(f"{where}: expected a mapping of settings, got {type(doc).__name__}")
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(doc) - set(known))
    if unknown:
        raise ValueError(f"{where}: unknown setting(s) {', '.join(unknown)}; "
                         f"{cls.__name__} has: {', '.join(known)}")
    values = {}
    defaults = cls() if defaults is None else defaults
    for name, value in doc.items():
        default = getattr(defaults, name)
        if is_dataclass(default) and value is not None:
            value = config_from_dict(value, type(default), f"{where}: {name}",
                                     defaults=default)
        elif isinstance(value, list):
            value = tuple(value)
        values[name] = value
    return replace(defaults, **values)


def load_config(path, cls: type = GraspConfig, *, scenario_name: str | None = None,
                defaults=None):
    """A config read from a YAML (or JSON) file (see :func:`config_from_dict`), as the
    manipulation course's ``LoadScenario`` reads a scenario; :func:`save_config` writes one.

    Args:
        path: the file: a mapping of settings, or (with ``scenario_name``) a mapping of
            scenario names to mappings of settings.
        cls: the config class to build.
        scenario_name: the scenario of the file to read; None: the file is one config.
        defaults: the config the file's settings apply to (None: ``cls()``).

    Raises:
        ConfigFileError: the file cannot be read, is not YAML, has no scenario of that name
            (the message lists the names there are), or names an unknown setting.
    """
    import yaml

    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ConfigFileError(f"cannot read config file {path}: {exc.strerror or exc}") from None
    except yaml.YAMLError as exc:
        raise ConfigFileError(f"config file {path} is not valid YAML: "
                              f"{str(exc).splitlines()[0]}") from None
    where = str(path)
    if scenario_name is not None:
        if not isinstance(doc, dict) or scenario_name not in doc:
            names = ", ".join(map(str, doc)) if isinstance(doc, dict) and doc else "none"
            raise ConfigFileError(f"config file {path} has no scenario {scenario_name!r}; "
                                  f"its scenarios are: {names}")
        doc, where = doc[scenario_name], f"{path}: scenario {scenario_name}"
    try:
        return config_from_dict(doc or {}, cls, where, defaults=defaults)
    except (TypeError, ValueError) as exc:
        raise ConfigFileError(str(exc)) from None


def save_config(config, path) -> Path:
    """Write a config as YAML (every setting, nested dataclasses as mappings)."""
    import yaml

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(json.loads(json.dumps(asdict(config))), sort_keys=False))
    return path
