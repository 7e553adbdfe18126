"""Settings as nested groups: a setting named alone where it is unique (``max_edge`` for
``loops.max_edge``), copies with settings changed, and configs built from mappings (as
files and stored run set-ups give them). Works on any config dataclass whose group fields
are marked (``GraspConfig``, ``Procedure1Config``)."""

from __future__ import annotations

import copy
import functools
from dataclasses import fields, is_dataclass, replace

from ..errors import SettingError
from .grasp import GraspConfig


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

    Example:
        >>> from drake_holegrasp.procedure1 import Procedure1Config
        >>> override(Procedure1Config(), search_budget=30.0).search.search_budget
        30.0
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
