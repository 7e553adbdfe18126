"""Every default of a grasp run, in one dataclass that the CLI, Procedure 1 and the
grasp diagram all read.

Each number is defined once, next to the code it belongs to (the complex's edge
cut-off in ``topology``, the clearance in ``grasping.planning``, ...); this module
gathers them so that a run is described by one value, recorded with its results.
No Drake import.
"""

from __future__ import annotations

import copy
import functools
import json
import reprlib
from dataclasses import asdict, dataclass, field, fields, is_dataclass, replace
from pathlib import Path

from .errors import InputFileError, SettingError, check_setting
from .grasping.closing import AutoGraspParams
from .grasping.hypotheses import min_loop_length
from .grasping.planning import DEFAULT_CLEARANCE
from .grasping.start_pose import DEFAULT_STANDOFF
from .grasping.task_map import ControllerParams
from .hand.barrett_sdf import FINGER_THICKNESS
from .objects.sampling import SamplingParams
from .topology.loop_set import LoopSettings


class ConfigFileError(InputFileError):
    """A config file that cannot be read, or names a setting that does not exist."""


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
    :func:`flat_settings`)."""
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

    finger_thickness: float = FINGER_THICKNESS
    min_loop_length: float = min_loop_length(FINGER_THICKNESS)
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
class GraspConfig:
    """The settings of a grasp run, with their defaults, in groups.

    Any setting of a group may also be named alone, where it is unique (``max_edge`` for
    ``loops.max_edge``): :func:`override` and config files accept both forms.

    Attributes:
        loops: how the loops are computed (``topology.LoopSettings``).
        planning: which loops and segments are tried, and from where.
        plant: the MultibodyPlant's settings (``MultibodyPlantConfig`` names).
        simulation: the grasp diagram's periods, time limits and collision surface.
        controller: the Jacobian-transpose controller's parameters (gains, weights).
        auto_grasp: the approach and closing settings.
        sampling: how a mesh input was sampled into the cloud (points, noise, seed); None
            for a cloud that was not sampled (a file's, a camera's).
    """

    loops: LoopSettings = _group(LoopSettings)
    planning: PlanningSettings = _group(PlanningSettings)
    plant: PlantSettings = _group(PlantSettings)
    simulation: SimulationSettings = _group(SimulationSettings)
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



@functools.cache
def flat_settings(cls: type) -> dict[str, tuple[str, ...]]:
    """Every setting of a config class that may be named alone, with its path: the fields
    of its groups (recursively), e.g. ``{"max_edge": ("loops", "max_edge"), ...}`` for
    GraspConfig. A name two groups share would be ambiguous, so the classes have none."""
    paths: dict[str, tuple[str, ...]] = {}
    own = {f.name for f in fields(cls)}
    for f in fields(cls):
        if not f.metadata.get("group"):
            continue
        group = f.default_factory
        inner = {g.name: (g.name,) for g in fields(group)} | flat_settings(group)
        for name, path in inner.items():
            if name in paths or name in own:
                raise TypeError(f"{cls.__name__}: the setting name {name} is in two groups")
            paths[name] = (f.name, *path)
    return paths


def nested_form(doc: dict, cls: type, where: str = "the config") -> dict:
    """``doc`` with each setting named alone (``max_edge``) moved to its group
    (``{"loops": {"max_edge": ...}}``), for ``cls``; only what ``doc`` sets, no defaults.
    Configs and run set-ups written before the groups (flat) read this way.

    Raises:
        ValueError: a setting is set twice, alone and in its group.
    """
    if not isinstance(doc, dict):
        return doc
    own = {f.name: f for f in fields(cls)}
    paths = flat_settings(cls)
    alone = {name: value for name, value in doc.items() if name not in own and name in paths}
    out = copy.deepcopy({name: value for name, value in doc.items() if name not in alone})
    for name, value in alone.items():
        path, node = paths[name], out
        for key in path[:-1]:
            node = node.setdefault(key, {})
            if not isinstance(node, dict):  # a group given as something else: refused later
                break
        else:
            if path[-1] in node:
                raise ValueError(f"{where}: {name} is set twice, as {name} and as "
                                 f"{'.'.join(path)}; keep one")
            node[path[-1]] = value
    for name, f in own.items():
        if f.metadata.get("group") and isinstance(out.get(name), dict):
            out[name] = nested_form(out[name], f.default_factory, f"{where}: {name}")
    return out


def override(config, **settings):
    """A copy of ``config`` with ``settings`` changed, each named alone where unique
    (``override(Procedure1Config(), max_hypotheses=3, max_time=9.0)``) or as a whole group
    or nested dataclass (``controller=ControllerParams(...)``).

    Raises:
        TypeError: a name that is not a setting of ``config`` (the message lists them).
    """
    cls = type(config)
    own = {f.name for f in fields(cls)}
    paths = flat_settings(cls)
    unknown = sorted(set(settings) - own - set(paths))
    if unknown:
        raise TypeError(f"{cls.__name__} has no setting {', '.join(unknown)}; its settings "
                        f"are: {', '.join(sorted(own | set(paths)))}")
    changes = _Changes()
    for name, value in settings.items():
        path, node = (name,) if name in own else paths[name], changes
        for key in path[:-1]:
            node = node.setdefault(key, _Changes())
            if not isinstance(node, _Changes):
                raise TypeError(f"{name} is set twice: alone and in {key}; keep one")
        if path[-1] in node:
            raise TypeError(f"{name} is set twice: as a whole and through its settings; "
                            "keep one")
        node[path[-1]] = value
    return _apply(config, changes)


def setting(config, name: str):
    """The value of one setting of ``config``, named alone where unique (``max_edge``) or
    by its own field."""
    path = ((name,) if name in {f.name for f in fields(type(config))}
            else flat_settings(type(config))[name])
    for key in path:
        config = getattr(config, key)
    return config


class _Changes(dict):
    """The changes to one (nested) config, by field; a _Changes value changes a group."""


def _apply(config, changes: _Changes):
    # each level is rebuilt once, so checks across settings see every change together
    return replace(config, **{name: _apply(getattr(config, name), change)
                              if isinstance(change, _Changes) else change
                              for name, change in changes.items()})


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
    doc = nested_form(doc, cls, where)
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(doc) - set(known))
    if unknown:
        raise ValueError(f"{where}: unknown setting(s) {', '.join(unknown)}; "
                         f"{cls.__name__} has: {', '.join(known)}"
                         + (f" (and, alone, {', '.join(flat_settings(cls))})"
                            if flat_settings(cls) else ""))
    values = {}
    defaults = cls() if defaults is None else defaults
    for name, value in doc.items():
        default = getattr(defaults, name)
        if value is None and is_dataclass(default) and "None" not in str(known[name].type):
            raise SettingError(f"{where}: {name} must be a mapping of settings, got null")
        if is_dataclass(default) and value is not None:
            value = config_from_dict(value, type(default), f"{where}: {name}",
                                     defaults=default)
        elif isinstance(value, list):
            value = tuple(value)
        values[name] = value
    try:
        return replace(defaults, **values)
    except ValueError as exc:  # a setting's own check: say where it was set
        raise SettingError(f"{where}: {exc}") from None


#: A config file is a few lines; anything much larger is not one.
MAX_CONFIG_BYTES = 1_000_000


def _strict_loader():
    """A safe YAML loader that refuses duplicate keys and aliases (``*name``): a config
    needs neither, and an alias bomb would expand without end."""
    import yaml

    class StrictLoader(yaml.SafeLoader):
        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                mark = self.peek_event().start_mark
                raise ConfigFileError(f"an alias (*name) at line {mark.line + 1}: write the "
                                      "value out, config files do not use aliases")
            return super().compose_node(parent, index)

        def construct_mapping(self, node, deep=False):
            keys = [self.construct_object(k, deep=deep) for k, _ in node.value]
            twice = sorted({str(k) for k in keys if keys.count(k) > 1})
            if twice:
                raise ConfigFileError(f"{', '.join(twice)} set twice in one mapping (line "
                                      f"{node.start_mark.line + 1}); keep one")
            return super().construct_mapping(node, deep=deep)

    return StrictLoader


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
    if path.exists() and not path.is_file():
        raise ConfigFileError(f"config file {path} is not a regular file")
    try:
        if path.stat().st_size > MAX_CONFIG_BYTES:
            raise ConfigFileError(f"config file {path} is over {MAX_CONFIG_BYTES // 1000} kB; "
                                  "a config is a few lines of settings")
        doc = yaml.load(path.read_text(), Loader=_strict_loader())
    except ConfigFileError as exc:
        raise ConfigFileError(f"config file {path}: {exc}") from None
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
