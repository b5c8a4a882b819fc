"""The rules a raw config dict must meet: the JSON schema (``config.schema.yaml``, every bound
lives there), finite numbers everywhere, and the cross-field rules the schema cannot express;
reading YAML, looking up and merging raw dicts. Below ``auvpaper.config`` (which builds the
dataclasses) and ``auvpaper.config_checks`` (the checks across sections), which both use it.
Errors name the file, the key and the bad value.
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from auvpaper.config_sections import PPO_KINDS, ROLE_KINDS, ConfigError, kind_of


def resource_path(name: str) -> Path:
    return Path(str(resources.files("auvpaper") / "resources" / name))


DEFAULT_CONFIG_PATH = resource_path("config.yaml")
SCHEMA_PATH = resource_path("config.schema.yaml")


# libyaml's parser when PyYAML has it (the same documents, about 10x faster: every pipeline job
# and test reads config.yaml and the schema), else PyYAML's own
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _read_yaml(path: Path) -> dict[str, Any]:
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise ConfigError(f"cannot read config file {path}: {exc.strerror}") from None
    try:
        data = yaml.load(text, Loader=_YAML_LOADER)  # noqa: S506 (a safe loader)
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} is not valid YAML: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path} must hold a mapping, got {type(data).__name__}")
    return data


def lookup(data: Mapping[str, Any], path: str) -> Any:
    """The value at dotted ``path`` (``vehicle.rudder.area``) of a raw config dict; KeyError
    naming the first missing part."""
    value: Any = data
    for part in path.split("."):
        if not isinstance(value, Mapping) or part not in value:
            raise KeyError(part)
        value = value[part]
    return value


def deep_merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """Merge ``override`` into a copy of ``base``: mappings merge, everything else replaces."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


@functools.cache
def _schema() -> dict[str, Any]:
    """The config's JSON schema (read once per process; callers do not change it)."""
    return yaml.load(SCHEMA_PATH.read_text(), Loader=_YAML_LOADER)  # noqa: S506 (a safe loader)


def _key(path: Any) -> str:
    parts = [str(p) for p in path]
    return ".".join(parts) if parts else "(top level)"


def _check_finite(value: Any, path: tuple, source: str) -> None:
    """Reject NaN and infinities anywhere (JSON Schema's ``number`` admits them)."""
    if isinstance(value, dict):
        for k, v in value.items():
            _check_finite(v, (*path, k), source)
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            _check_finite(v, (*path, i), source)
    elif isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{source}: config key {_key(path)}: bad value {value!r} "
                          "(not a finite number)")


def _validate(data: Any, schema: dict[str, Any], source: str, path: tuple = ()) -> None:
    _check_finite(data, path, source)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: list(map(str, e.path)))
    if not errors:
        return
    err = errors[0]
    where = (*path, *err.path)
    if err.validator == "additionalProperties":
        extra = sorted(set(err.instance) - set(err.schema.get("properties", {})))
        msg = f"unknown key(s) {', '.join(map(repr, extra))}"
        raise ConfigError(f"{source}: {msg}" + (f" under {_key(where)}" if where else ""))
    raise ConfigError(f"{source}: config key {_key(where)}: bad value {err.instance!r} "
                      f"({err.message})")


def check_value(key: str, value: Any, source: str) -> None:
    """Validate one value against the schema of config key ``key`` (dotted), e.g. an argument
    that overrides that key; the error names ``source`` and the key."""
    schema = _schema()
    sub = schema
    for part in key.split("."):
        sub = sub["properties"][part]
    _validate(value, {**sub, "$defs": schema["$defs"]}, source, tuple(key.split(".")))


def validate_dict(data: dict[str, Any], source: str = "config") -> None:
    """Validate a merged config dict against the schema and the cross-field rules."""
    _validate(data, _schema(), source)
    check_world(data, source)
    check_three_d(data, source)


def check_three_d(d: dict[str, Any], source: str) -> None:
    """The 3-D task's cross-field rules (SPEC §14): the 6-DOF model, depths inside the water
    column, a box's two half sizes and a cylinder's one radius, ``like`` a planar task."""
    t = d.get("three_d")
    if not t:
        return

    def fail(key: str, value: Any, why: str) -> None:
        raise ConfigError(f"{source}: config key three_d.{key}: bad value {value!r} ({why})")

    if t["enabled"] and d["vehicle"]["model"] != "six_dof":
        raise ConfigError(f"{source}: config key three_d.enabled: bad value True (needs "
                          f"vehicle.model six_dof, got {d['vehicle']['model']!r})")
    if t["enabled"] and d["sensors"]["ray_dropout"] > 0:
        raise ConfigError(f"{source}: config key sensors.ray_dropout: bad value "
                          f"{d['sensors']['ray_dropout']!r} (not built for the 3-D task, "
                          "three_d.enabled: the dropout casts the planar fan's rays)")
    bottom = t["bottom"]
    lo, hi = t["set_point"]
    if not (t["surface_min"] < lo < hi < bottom - t["bottom_min"]):
        fail("set_point", [lo, hi], f"must be an ordered range inside surface_min "
             f"{t['surface_min']} .. bottom - bottom_min {bottom - t['bottom_min']}")
    for name, task in t["tasks"].items():
        if not t["surface_min"] < task["route_depth"] < bottom - t["bottom_min"]:
            fail(f"tasks.{name}.route_depth", task["route_depth"], "not inside the water column")
        if task.get("like") is not None and task["like"] not in d["tasks"]:
            fail(f"tasks.{name}.like", task["like"],
                 f"not a key of tasks ({', '.join(d['tasks'])})")
        if name in d["tasks"]:
            fail(f"tasks.{name}", name, "a planar task of that name exists (tasks)")
        ranges = [(f"prisms.{j}", p) for j, p in enumerate(task.get("prisms", []))]
        ranges += [(f"rings.{j}", {"depth": r["open_depth"]}) for j, r in
                   enumerate(task.get("rings", []))]
        for key, prism in ranges:
            if "shape" in prism and len(prism["size"]) != (2 if prism["shape"] == "box" else 1):
                fail(f"tasks.{name}.{key}.size", prism["size"],
                     "a box has [half x, half y], a cylinder [radius]")
            top, low = prism.get("depth") or (0.0, bottom)
            if not top < low <= bottom:
                fail(f"tasks.{name}.{key}", [top, low], f"depths must be ordered top < bottom "
                     f"<= three_d.bottom {bottom}")
        for j, ring in enumerate(task.get("rings", [])):
            bad = [s for s in ring["open_slots"] if s >= ring["slots"]]
            if bad:
                fail(f"tasks.{name}.rings.{j}.open_slots", bad, f"slots are 0..{ring['slots'] - 1}")


def check_world(d: dict[str, Any], source: str) -> None:
    """The cross-field rules of a merged config dict (the schema cannot express them).

    Long because it is a flat list of independent checks of a few lines each over the same
    dict; split, each piece would take the dict, ``source`` and the two helpers again."""
    def fail(key: str, value: Any, why: str) -> None:
        raise ConfigError(f"{source}: config key {key}: bad value {value!r} ({why})")

    def known(section: str) -> str:
        return f"not a key of {section} ({', '.join(d[section])})"

    for key, (lo, hi) in [("world.area.x", d["world"]["area"]["x"]),
                          ("world.area.y", d["world"]["area"]["y"]),
                          ("termination.follower_distance", d["termination"]["follower_distance"])]:
        if not lo < hi:
            fail(key, [lo, hi], "the first bound must be below the second")
    c = d["current"]
    if c["speed_min"] > c["speed_max"]:
        fail("current.speed_min", c["speed_min"], "above current.speed_max")
    a, b = c["initial_speed"]
    if not (c["speed_min"] <= a <= b <= c["speed_max"]):
        fail("current.initial_speed", [a, b],
             "must be an ordered range inside speed_min..speed_max")
    for i, band in enumerate(d["rewards"]["obstacle_bands"]):
        if not band["lower"] < band["upper"]:
            fail(f"rewards.obstacle_bands.{i}", band, "lower must be below upper")
    if d["sensors"]["rays"] % d["sensors"]["sectors"]:
        fail("sensors.rays", d["sensors"]["rays"], "must be a multiple of sensors.sectors")
    for name, task in d["tasks"].items():
        for j, ring in enumerate(task.get("rings", [])):
            bad = [s for s in ring["open_slots"] if s >= ring["slots"]]
            if bad:
                fail(f"tasks.{name}.rings.{j}.open_slots", bad, f"slots are 0..{ring['slots'] - 1}")
        for j, obs in enumerate(task.get("obstacles", [])):
            if obs[2] <= 0:
                fail(f"tasks.{name}.obstacles.{j}", obs, "radius must be positive")
    if d["delay_sweep"]["method"] not in d["methods"]:
        fail("delay_sweep.method", d["delay_sweep"]["method"], "not a key of methods")
    three_d = d.get("three_d") or {}

    def is_task(task: str) -> bool:
        return task in d["tasks"] or bool(three_d.get("enabled") and task in three_d["tasks"])

    tasks_known = "not a key of tasks" + (" or three_d.tasks" if three_d.get("enabled") else
                                          " (a 3-D task needs three_d.enabled)")
    for task in d["evaluation"]["tasks"]:
        if not is_task(task):
            fail("evaluation.tasks", task, tasks_known)
    if not is_task(d["training"]["task"]):
        fail("training.task", d["training"]["task"], tasks_known)
    for paper, task in d["claims"]["tasks"].items():  # a task not evaluated: its parts open
        if not is_task(task):
            fail(f"claims.tasks.{paper}", task, tasks_known)
    if d["claims"]["tasks"]["original"] != d["training"]["task"]:
        fail("claims.tasks.original", d["claims"]["tasks"]["original"],
             f"the paper's original task is the one trained on: training.task "
             f"{d['training']['task']!r}")
    for name, method in d["methods"].items():
        kind = method["kind"]
        for key in kind_of(kind).needs:  # a plug-in asks for what it needs itself
            if key not in method:
                fail(f"methods.{name}", method, f"a {kind} method needs '{key}'")
        if "ppo" in method and method["ppo"] not in d["ppo"]:
            fail(f"methods.{name}.ppo", method["ppo"], known("ppo"))
        init = method.get("init")
        if init is not None:
            if kind not in PPO_KINDS:
                fail(f"methods.{name}.init", init, f"a {kind} method cannot start from another "
                     f"method's policy ({', '.join(PPO_KINDS)} can)")
            if init == name or init not in d["methods"]:
                fail(f"methods.{name}.init", init, "not another key of methods")
            if d["methods"][init].get("init") is not None:
                fail(f"methods.{name}.init", init, "a method that itself starts from another "
                     "(one level only)")
    for role, method in d["roles"].items():
        if method is None:  # an optional role nobody plays
            continue
        if method not in d["methods"]:
            fail(f"roles.{role}", method, known("methods"))
        kind = d["methods"][method]["kind"]
        if kind not in ROLE_KINDS[role]:
            fail(f"roles.{role}", method, f"a method of kind {kind}; the role needs "
                 f"{' or '.join(ROLE_KINDS[role])}")
    if d["experts"]["ppo"] not in d["ppo"]:
        fail("experts.ppo", d["experts"]["ppo"], known("ppo"))
    if d["world"]["x_goal"] <= d["world"]["start"]["leader"][0]:
        fail("world.x_goal", d["world"]["x_goal"], "must lie ahead of the leader's start")
