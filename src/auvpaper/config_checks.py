"""The checks of a study's config that span its sections: the robustness sweeps (config
``robustness.sweeps``) and the generated layouts' geometry (config ``layouts``).

``auvpaper.config.from_dict`` runs them on every study's config, so a config is checked whole
however it is loaded (the workflow, the command line, PettingZoo, a variant). A world only
(``study=False``: an environment of one's own, a robustness world, a mechanism level, a column
of followers) is checked by the schema and the cross-field rules (``check_world``), not against
studies it does not run. What the checks need of the sweeps' meaning (the nominal value, the
keys a value changes) and of the layouts' geometry (an opening's width, the channel a vehicle
needs) is here, where both the checks and the code that uses it (``auvpaper.pipeline.sweeps``,
``auvpaper.sim.layouts``) read it: an edit of the layout generator or of the sweeps' overlays
reruns their own rules only, an edit here every rule.
"""

from __future__ import annotations

import math
from typing import Any

from auvpaper.config_schema import check_value, check_world, lookup
from auvpaper.config_sections import Config, ConfigError, LayoutFamily

RESERVED = ("nominal", "summary", "worlds")  # names of the pipeline's other robustness files
SWEEPABLE = ("sim", "vehicle", "current", "sensors", "world")  # the sections of the world
FIXED = ("sensors.sectors",)  # the policies' input size: a trained policy cannot take another
PERTURBATIONS = {
    "current_speed": "current.speed_max = v (m/s), current.initial_speed scaled by v / nominal "
                     "speed_max: 0 is still water",
    "rudder_effectiveness": "vehicle.rudder.lift_slope x v: the rudder's lift per angle",
}

def replaced(data: dict[str, Any], key: str, value: Any) -> dict[str, Any]:
    """A copy of ``data`` with ``key`` set to ``value`` (only the mappings on its path copied)."""
    head, _, rest = key.partition(".")
    out = dict(data)
    out[head] = replaced(data[head], rest, value) if rest else value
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


def check_sweeps(config: Config) -> Config:
    """Refuse a sweep of an unknown or non-numeric key, or whose values are not increasing
    numbers, miss the nominal value or make an invalid world; the error names the sweep and the
    config's source. Returns ``config``."""
    data, source = config.merged, config.source
    sweeps = data["robustness"]["sweeps"]
    for name, sweep in sweeps.items():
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
                world = replaced(world, key, v)
            check_world(world, f"{where} at value {value!r}")
    return config


def template_ring(config: Config, family: LayoutFamily):
    return config.tasks[family.task].rings[0]


def opening_width(config: Config, family: str, value: float) -> float | None:
    """The free width (m) of the narrowest opening on the route beyond the failure distance on
    both sides (wall: the gap; dense closure: each opening of the ring), or None for the
    families without one; a channel needs ``vehicle.length + layouts.margin``."""
    clear = 2 * config.termination.obstacle_min
    if family == "wall":
        return value - clear
    if family == "dense_closure":
        fam = config.layouts.families[family]
        ring = template_ring(config, fam)
        chord = 2 * value * math.sin((fam.open_per_side + 1) * math.pi / ring.slots)
        return chord - 2 * ring.cylinder_radius - clear
    return None


def channel_width(config: Config) -> float:
    """The width (m) a passable layout's channel has beyond the failure distance."""
    return config.vehicle.length + config.layouts.margin


def check_layouts(config: Config) -> Config:
    """Refuse a layouts section that cannot give passable layouts of what it says: values not
    increasing, a route region outside the area or not ahead of the starts, walls with holes
    a vehicle passes, openings narrower than the channel, a dense-closure template task without
    a ring. The error names the config key and the config's source. Returns ``config``."""
    lay, source = config.layouts, config.source
    w, t = config.world, config.termination
    channel = channel_width(config)

    def fail(key: str, value, why: str) -> None:
        raise ConfigError(f"{source}: config key layouts.{key}: bad value {value!r} ({why})")

    x0, x1 = lay.region_x
    if not (w.start.leader[0] < x0 < x1 <= w.x_goal):
        fail("region_x", list(lay.region_x), "must be an increasing range between the leader's "
             f"start x {w.start.leader[0]} and world.x_goal {w.x_goal}")
    if not lay.corridor < min(-w.area.y[0], w.area.y[1], t.leader_route_max):
        fail("corridor", lay.corridor, "must lie inside the task area and "
             "termination.leader_route_max")
    if lay.wall_spacing - 2 * lay.cylinder_radius >= 2 * t.obstacle_min + channel:
        fail("wall_spacing", lay.wall_spacing, "leaves holes in a wall wide enough to pass")
    for name, fam in lay.families.items():
        key = f"families.{name}.values"
        values = list(fam.values)
        if any(b <= a for a, b in zip(values, values[1:], strict=False)):
            fail(key, values, "must increase")
        if name == "forest":
            lo, hi = fam.radius
            if not 0 < lo <= hi:
                fail(f"families.{name}.radius", list(fam.radius), "need 0 < low <= high")
            if values[0] < 0:
                fail(key, values, "a density is not negative")
        if name == "slalom" and values[-1] + t.obstacle_min + channel / 2 > lay.corridor:
            fail(key, values, f"a wall reaching {values[-1]} m past the route leaves no "
                 f"channel {channel} m wide inside layouts.corridor {lay.corridor}")
        if name == "wall" and fam.shift > lay.corridor:
            fail(f"families.{name}.shift", fam.shift, "beyond layouts.corridor")
        if name == "dense_closure":
            task = config.tasks.get(fam.task)
            if task is None or not task.rings:
                fail(f"families.{name}.task", fam.task, "not a task with a ring: "
                     f"{', '.join(n for n, v in config.tasks.items() if v.rings)}")
            ring = task.rings[0]
            if ring.slots % 2 or not fam.open_per_side < ring.slots // 2:
                fail(f"families.{name}.open_per_side", fam.open_per_side, "needs an even "
                     f"number of slots and fewer than half of them ({ring.slots}) open")
            if values[0] <= ring.cylinder_radius:
                fail(key, values, "a ring's radius must exceed its cylinders'")
        if name in ("wall", "dense_closure"):
            narrowest = opening_width(config, name, values[0])
            if narrowest < channel:
                fail(key, values, f"level {values[0]} leaves an opening {narrowest:.2f} m wide "
                     f"beyond the failure distance, below vehicle.length + layouts.margin "
                     f"= {channel} m")
    return config


def check_study(config: Config) -> Config:
    """Every check above on a study's config (``from_dict``); returns ``config``. The error
    says how to load a world only, which these checks do not concern."""
    try:
        return check_layouts(check_sweeps(config))
    except ConfigError as exc:
        raise ConfigError(f"{exc} [a check of the study's sweeps and layouts; for a world only, "
                          "e.g. an environment of your own, load with study=False]") from None
