"""Robustness sweeps (config ``robustness.sweeps``, SPEC §12): one change at a time to the world.

A sweep names either a numeric config key of the world (``key``: a dotted path under one of
``SWEEPABLE``, e.g. ``current.speed_max``) or a named perturbation (``perturbation``, one of
``PERTURBATIONS``), and the values to evaluate, which must include the nominal one (the value
the config itself gives). ``trained`` is the range of values training saw (default: the
nominal value alone); values outside it are extrapolation.

These functions work on the merged config dict. ``check_sweeps`` checks every sweep: each value
against its key's schema entry and the perturbed world against the cross-field rules, with an
error naming the sweep. The workflow calls it when it reads the config (robustness.smk) and the
robustness evaluation before it runs; ``auvpaper.config`` does not import this module, so an
edit here reruns the robustness rules only (the rules' ``code`` param), not every rule.
"""

from __future__ import annotations

import math
from typing import Any

from auvpaper.config import Config, ConfigError, Sweep, check_value, check_world, lookup

RESERVED = ("nominal", "summary", "worlds")  # names of the pipeline's other robustness files
SWEEPABLE = ("sim", "vehicle", "current", "sensors", "world")  # the sections of the world
FIXED = ("sensors.sectors",)  # the policies' input size: a trained policy cannot take another
PERTURBATIONS = {
    "current_speed": "current.speed_max = v (m/s), current.initial_speed scaled by v / nominal "
                     "speed_max: 0 is still water",
    "rudder_effectiveness": "vehicle.rudder.lift_slope x v: the rudder's lift per angle",
}

AXIS_LABELS = {"current_speed": "max and initial current speed (m/s)",
               "rudder_effectiveness": "rudder lift slope (x nominal)"}


def axis_label(sweep: Sweep) -> str:
    """What a sweep's values are, for a figure's axis: its config key or perturbation."""
    return sweep.key if sweep.key is not None else AXIS_LABELS[sweep.perturbation]


def _replaced(data: dict[str, Any], key: str, value: Any) -> dict[str, Any]:
    """A copy of ``data`` with ``key`` set to ``value`` (only the mappings on its path copied)."""
    head, _, rest = key.partition(".")
    out = dict(data)
    out[head] = _replaced(data[head], rest, value) if rest else value
    return out


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def nominal_value(data: dict[str, Any], sweep: dict[str, Any]) -> float:
    """The value of the sweep's parameter in the unperturbed world."""
    if "perturbation" in sweep:
        p = sweep["perturbation"]
        return float(data["current"]["speed_max"]) if p == "current_speed" else 1.0
    return float(lookup(data, sweep["key"]))


def is_nominal(value: float, nominal: float) -> bool:
    """The one test of "this value is the nominal one" (floating-point noise aside)."""
    return math.isclose(value, nominal, rel_tol=1e-12, abs_tol=1e-12)


def changes(data: dict[str, Any], sweep: dict[str, Any], value: float) -> dict[str, Any]:
    """The config keys (dotted) and values that put the world at ``value`` of the sweep."""
    p = sweep.get("perturbation")
    if p == "current_speed":
        nominal = data["current"]["speed_max"]
        scale = value / nominal if nominal > 0 else 0.0  # 1.0 exactly at the nominal value
        lo, hi = data["current"]["initial_speed"]
        return {"current.speed_max": value, "current.initial_speed": [lo * scale, hi * scale]}
    if p == "rudder_effectiveness":
        return {"vehicle.rudder.lift_slope": data["vehicle"]["rudder"]["lift_slope"] * value}
    return {sweep["key"]: value}


def perturbed(data: dict[str, Any], sweep: dict[str, Any], value: float) -> dict[str, Any]:
    """The merged config dict of the world at ``value`` of the sweep: the nominal value gives
    ``data`` itself; any other has no sweeps of its own (they are around the nominal world)."""
    if is_nominal(value, nominal_value(data, sweep)):
        return data
    for key, v in changes(data, sweep, value).items():
        data = _replaced(data, key, v)
    return _replaced(data, "robustness.sweeps", {})


def is_extrapolation(data: dict[str, Any], sweep: dict[str, Any], value: float) -> bool:
    """True when ``value`` lies outside the range training saw (``trained``, else nominal)."""
    nominal = nominal_value(data, sweep)
    lo, hi = sweep.get("trained") or (nominal, nominal)
    return not (lo - 1e-12 <= value <= hi + 1e-12)


def check_sweeps(config: Config, only: str | None = None) -> Config:
    """Refuse a sweep of an unknown or non-numeric key, or whose values are not increasing
    numbers, miss the nominal value or make an invalid world; the error names the sweep and the
    config's source. With ``only``, that sweep alone (a job of one world reads no other).
    Returns ``config``."""
    data, source = config.merged, config.source
    sweeps = data["robustness"]["sweeps"]
    for name, sweep in (sweeps.items() if only is None else [(only, sweeps[only])]):
        where = f"{source}: config key robustness.sweeps.{name}"

        def fail(why: str, where: str = where) -> None:
            raise ConfigError(f"{where}: {why}")

        if name in RESERVED:
            fail(f"the name {name!r} is reserved ({', '.join(RESERVED)}): rename the sweep")
        if ("key" in sweep) == ("perturbation" in sweep):
            fail("give exactly one of 'key' (a config key) and 'perturbation' "
                 f"({', '.join(PERTURBATIONS)})")
        if "key" in sweep:
            key = sweep["key"]
            try:
                current = lookup(data, key)
            except KeyError:
                fail(f"unknown config key {key!r}")
            if key.split(".")[0] not in SWEEPABLE:
                fail(f"key {key!r} is not in a section of the world ({', '.join(SWEEPABLE)})")
            if key in FIXED:
                fail(f"key {key!r} sets what the trained policies take in; it cannot be swept")
            if not _is_number(current):
                fail(f"key {key!r} holds {current!r}, not a number")
        values = sweep["values"]
        bad = [v for v in values if not _is_number(v) or not math.isfinite(v)]
        if bad:
            fail(f"values {bad!r} are not finite numbers")
        if any(b <= a for a, b in zip(values, values[1:], strict=False)):
            fail(f"values {values!r} must increase")
        nominal = nominal_value(data, sweep)
        if not any(is_nominal(v, nominal) for v in values):
            fail(f"values {values!r} do not include the nominal value {nominal!r}")
        trained = sweep.get("trained")
        if trained is not None and not trained[0] <= nominal <= trained[1]:
            fail(f"trained range {trained!r} does not hold the nominal value {nominal!r}")
        for value in values:
            world = data
            for key, v in changes(data, sweep, value).items():
                check_value(key, v, f"{where} at value {value!r}")
                world = _replaced(world, key, v)
            check_world(world, f"{where} at value {value!r}")
    return config
