"""Load, merge and validate the YAML configuration into frozen dataclasses.

The default configuration is the repository's ``config.yaml``; a user file is deep-merged over it
(the same rule Snakemake applies to ``--configfile``), then the result is validated against
``workflow/schemas/config.schema.yaml`` (every bound lives there) and the cross-field rules
(``auvpaper.config_schema``), and a study's config by the checks across its sections
(``auvpaper.config_checks``).
Errors name the file, the key and the bad value; non-finite numbers are rejected everywhere.

The dataclasses mirror the YAML one to one: ``vehicle.thruster.k_t`` is
``config.vehicle.thruster.k_t``. One generic builder (``_build``) fills them from their type
hints: lists become tuples, mappings become nested dataclasses, and a ``dict[str, X]`` section of
named entries (``tasks``, ``ppo``, ``methods``) becomes a ``Named`` mapping whose entries get
their key as ``name`` when the dataclass has such a field. An overlay removes such an entry by
setting it to null (``methods: {ippo_tuned: null}``; ``drop_removed``).
"""

from __future__ import annotations

import copy
import functools
import types
import typing
from collections.abc import Callable
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

from auvpaper.config_checks import check_study
from auvpaper.config_schema import (  # noqa: F401 (re-exported: the raw dict's rules)
    DEFAULT_CONFIG_PATH,
    SCHEMA_PATH,
    _read_yaml,
    check_value,
    check_world,
    deep_merge,
    lookup,
    resource_path,
    validate_dict,
)
from auvpaper.config_sections import *  # noqa: F403 (every section dataclass, re-exported)
from auvpaper.config_sections import Config, Named

# The sections that define the environment (vehicle, world, tasks, rewards, what the policies
# see): a job that rolls it out reads them, a world of another study changes only them.
ENVIRONMENT_SECTIONS = ("sim", "vehicle", "current", "sensors", "world", "formation", "tasks",
                        "actions", "rewards", "termination", "tracking_error",
                        "observation_scale", "three_d")


# --------------------------------------------------------------------------- building


def _convert(tp: Any, value: Any, key: str, where: str) -> Any:
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):  # X | None, or int | str (a word: "auto")
        if str in args and isinstance(value, str):
            return value
        inner = next(a for a in args if a is not type(None))
        return None if value is None else _convert(inner, value, key, where)
    if is_dataclass(tp):
        return _build(tp, value, key, where)
    if origin is tuple:
        types_ = [args[0]] * len(value) if args[-1] is Ellipsis else args
        return tuple(_convert(t, v, f"{key}.{i}", where)
                     for i, (t, v) in enumerate(zip(types_, value, strict=True)))
    if origin is dict:
        return Named({name: _build(args[1], v, f"{key}.{name}", where, name=name)
                      for name, v in value.items()}, key, where)
    if tp in (float, int):
        return tp(value)
    return value


def _build(cls: type, data: dict[str, Any], key: str, where: str, name: str | None = None,
           **extra: Any):
    """Fill dataclass ``cls`` from the mapping ``data`` (config key ``key``), field by field."""
    hints = typing.get_type_hints(cls)
    values = {f.name: _convert(hints[f.name], data[f.name], f"{key}.{f.name}".lstrip("."),
                               where)
              for f in fields(cls) if f.name in data}
    if name is not None and "name" in hints and "name" not in data:
        values["name"] = name
    return cls(**values, **extra)


@functools.cache
def named_sections(cls: type = Config, prefix: tuple[str, ...] = ()) -> tuple[tuple[str, ...], ...]:
    """The key paths of the sections of named entries (``dict[str, X]`` fields: ``methods``,
    ``mechanism.retrained``, ``robustness.sweeps``, ...), from the dataclasses' type hints (read
    once per process: ``from_dict`` asks on every config it builds)."""
    paths: list[tuple[str, ...]] = []
    for name, tp in typing.get_type_hints(cls).items():
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if typing.get_origin(tp) is dict:
            if is_dataclass(typing.get_args(tp)[1]):  # not ``merged``, the raw dict
                paths.append((*prefix, name))
        elif is_dataclass(tp) or (len(args) == 1 and is_dataclass(args[0])):
            paths.extend(named_sections(tp if is_dataclass(tp) else args[0], (*prefix, name)))
    return tuple(paths)


def drop_removed(data: dict[str, Any]) -> dict[str, Any]:
    """Remove, in place, the named entries an overlay set to null (``methods: {bc: null}``
    merged over config.yaml, by Snakemake's ``--configfile`` or ``deep_merge``), so that a
    variant or a reduced config can leave out a method, a sweep or a level; ``data``."""
    for path in named_sections():
        section = data
        for key in path:
            section = section.get(key) if isinstance(section, dict) else None
        if isinstance(section, dict):
            for name in [k for k, v in section.items() if v is None]:
                del section[name]
    return data


# --------------------------------------------------------------------------- loading


def load_config(path: str | Path | None = None, overrides: dict[str, Any] | None = None,
                study: bool = True) -> Config:
    """Load the default config, merge the file at ``path`` and ``overrides`` over it, validate
    (``from_dict``; ``study=False`` for a world only, e.g. an environment of one's own)."""
    data = _read_yaml(DEFAULT_CONFIG_PATH)
    source = str(DEFAULT_CONFIG_PATH.name)
    if path is not None:
        data = deep_merge(data, _read_yaml(Path(path)))
        source = str(path)
    if overrides:
        data = deep_merge(data, overrides)
    return from_dict(data, source=source, study=study)


def with_followers(config: Config, followers: int | None,
                   source: str = "followers argument") -> Config:
    """``config`` with ``formation.followers = followers``, checked like that key (the error
    names ``source``); ``config`` itself for None or its own number. The environment views take
    the column's length as an argument through this."""
    if followers is None or followers == config.formation.followers:
        return config
    check_value("formation.followers", followers, source)
    return from_dict(deep_merge(config.merged, {"formation": {"followers": int(followers)}}),
                     source=config.source, study=False)


def with_three_d(config: Config, three_d: bool | None, task: str | None = None) -> Config:
    """``config`` with the 3-D task on (``three_d.enabled`` and ``vehicle.model: six_dof``) for
    True, or for None when ``task`` is one of ``three_d.tasks`` (a 3-D task needs it); the
    environment views take ``three_d`` as an argument through this."""
    if three_d is None:
        three_d = task in config.three_d.tasks or None
    if not three_d or config.three_d.enabled:
        return config
    return from_dict(deep_merge(config.merged, {"vehicle": {"model": "six_dof"},
                                                "three_d": {"enabled": True}}),
                     source=config.source, study=False)


def with_model(config: Config, model: str | None, source: str = "model argument") -> Config:
    """``config`` with ``vehicle.model = model`` (checked like that key, the error naming
    ``source``); ``config`` itself for None or its own model."""
    if model is None or model == config.vehicle.model:
        return config
    check_value("vehicle.model", model, source)
    return from_dict(deep_merge(config.merged, {"vehicle": {"model": model}}),
                     source=config.source, study=False)


# Called on every Config ``from_dict`` builds, in order (auvpaper.pipeline.reads: a job's configs
# record what it reads of them); empty outside such a job.
BUILD_HOOKS: list[Callable[[Config], Config]] = []


def from_dict(data: dict[str, Any], source: str = "config", study: bool = True) -> Config:
    """Validate an already-merged config dict (e.g. Snakemake's ``config``) and build a Config:
    the schema, the cross-field rules and, for a ``study``'s config, the checks across its
    sections (``auvpaper.config_checks``: the robustness sweeps, the layout families). A world
    only (``study=False``: an environment of one's own, a robustness world, a mechanism level,
    a column of followers) skips the last: it runs no sweep or layout."""
    data = drop_removed(copy.deepcopy(dict(data)))
    validate_dict(data, source)
    config = _build(Config, data, "", source, source=source, merged=data)
    if study:
        check_study(config)
    for hook in BUILD_HOOKS:
        config = hook(config)
    return config
