"""Every default of a grasp run, in one dataclass that the CLI, Procedure 1 and the
grasp diagram all read (:mod:`.grasp`); settings named alone or in their groups, and
overridden (:mod:`.nesting`); config files and scenarios (:mod:`.files`). No Drake import.
"""

from ..grasping.closing import AutoGraspParams
from ..grasping.task_map import ControllerParams
from ..objects.sampling import SamplingParams
from ..topology.loop_set import LoopSettings
from .files import MAX_CONFIG_BYTES, ConfigFileError, load_config, save_config
from .grasp import (
    CONTACT_APPROXIMATIONS,
    CONTACT_MODELS,
    DEFAULT_CONTROL_PERIOD,
    DEFAULT_TIME_STEP,
    FINISHES,
    GraspConfig,
    PlanningSettings,
    PlantSettings,
    SceneSettings,
    SimulationSettings,
    check_table,
    straight_finish,
    table_under,
    with_hand,
)
from .nesting import config_from_dict, flat_settings, nested_form, override, setting

#: The groups defined next to their code, importable here with the rest.
__all__ = [
    "AutoGraspParams", "ControllerParams", "LoopSettings", "SamplingParams",
    "CONTACT_APPROXIMATIONS", "CONTACT_MODELS", "DEFAULT_CONTROL_PERIOD", "DEFAULT_TIME_STEP",
    "FINISHES", "MAX_CONFIG_BYTES", "ConfigFileError", "GraspConfig", "PlanningSettings",
    "PlantSettings", "SceneSettings", "SimulationSettings", "check_table", "table_under",
    "with_hand",
    "config_from_dict", "flat_settings", "load_config", "nested_form", "override",
    "save_config", "setting", "straight_finish",
]
