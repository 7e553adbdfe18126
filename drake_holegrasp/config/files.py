"""Config files: YAML (or JSON) read strictly, with named scenarios, as the manipulation
course's ``LoadScenario`` reads them; and written back."""

from __future__ import annotations

import json
import re
from dataclasses import asdict
from pathlib import Path

from ..errors import InputFileError
from .grasp import GraspConfig
from .nesting import config_from_dict


class ConfigFileError(InputFileError):
    """A config file that cannot be read, or names a setting that does not exist."""


#: A config file is a few lines; anything much larger is not one.
MAX_CONFIG_BYTES = 1_000_000


def strict_yaml_loader():
    """A safe YAML loader that refuses duplicate keys and aliases (``*name``): a config
    needs neither, and an alias bomb would expand without end. Numbers as YAML 1.2 reads
    them (``5e-2`` is a number)."""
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

    # YAML 1.2's numbers: 1.1 (PyYAML's) reads 5e-2 and 1e3, without a dot, as text.
    StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(
        r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"), list("-+0123456789."))
    return StrictLoader


def load_config(path, cls: type = GraspConfig, *, scenario_name: str | None = None,
                defaults=None):
    """A config read from a YAML (or JSON) file (see
    :func:`~drake_holegrasp.config.nesting.config_from_dict`), as the manipulation course's
    ``LoadScenario`` reads a scenario; :func:`save_config` writes one.

    Args:
        path: the file: a mapping of settings, or (with ``scenario_name``) a mapping of
            scenario names to mappings of settings.
        cls: the config class to build.
        scenario_name: the scenario of the file to read; None: the file is one config.
        defaults: the config the file's settings apply to (None: ``cls()``).

    Raises:
        ConfigFileError: the file cannot be read, is not YAML, has no scenario of that name
            (the message lists the names there are), or names an unknown setting.

    Example:
        >>> import tempfile
        >>> from pathlib import Path
        >>> from drake_holegrasp.procedure1 import Procedure1Config
        >>> path = Path(tempfile.mkdtemp()) / "run.yaml"
        >>> _ = path.write_text("search:\\n  search_budget: 30.0\\n")
        >>> load_config(path, Procedure1Config).search.search_budget
        30.0
    """
    import yaml

    path = Path(path)
    if path.exists() and not path.is_file():
        raise ConfigFileError(f"config file {path} is not a regular file")
    try:
        if path.stat().st_size > MAX_CONFIG_BYTES:
            raise ConfigFileError(f"config file {path} is over {MAX_CONFIG_BYTES // 1000} kB; "
                                  "a config is a few lines of settings")
        doc = yaml.load(path.read_text(), Loader=strict_yaml_loader())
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
