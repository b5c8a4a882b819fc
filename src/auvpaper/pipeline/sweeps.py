"""Robustness sweeps (config ``robustness.sweeps``, SPEC §12): one change at a time to the world.

A sweep names either a numeric config key of the world (``key``: a dotted path under one of
``SWEEPABLE``, e.g. ``current.speed_max``) or a named perturbation (``perturbation``, one of
``PERTURBATIONS``), and the values to evaluate, which must include the nominal one (the value
the config itself gives). ``trained`` is the range of values training saw (default: the
nominal value alone); values outside it are extrapolation.

These functions work on the merged config dict: a sweep's world, whether a value is
extrapolation, its axis label. What a value changes and the checks of every sweep (each value
against its key's schema entry, the perturbed world against the cross-field rules) are in
``auvpaper.config_checks``, which every config build runs; ``auvpaper.config`` does not import
this module, so an edit here reruns the robustness rules only (the rules' ``code`` param).
"""

from __future__ import annotations

from typing import Any

from auvpaper.config import Sweep
from auvpaper.config_checks import changes, is_nominal, nominal_value, replaced

AXIS_LABELS = {"current_speed": "max and initial current speed (m/s)",
               "rudder_effectiveness": "rudder lift slope (x nominal)"}


def axis_label(sweep: Sweep) -> str:
    """What a sweep's values are, for a figure's axis: its config key or perturbation."""
    return sweep.key if sweep.key is not None else AXIS_LABELS[sweep.perturbation]


def perturbed(data: dict[str, Any], sweep: dict[str, Any], value: float) -> dict[str, Any]:
    """The merged config dict of the world at ``value`` of the sweep: the nominal value gives
    ``data`` itself; any other has no sweeps of its own (they are around the nominal world)."""
    if is_nominal(value, nominal_value(data, sweep)):
        return data
    for key, v in changes(data, sweep, value).items():
        data = replaced(data, key, v)
    return replaced(data, "robustness.sweeps", {})


def is_extrapolation(data: dict[str, Any], sweep: dict[str, Any], value: float) -> bool:
    """True when ``value`` lies outside the range training saw (``trained``, else nominal)."""
    nominal = nominal_value(data, sweep)
    lo, hi = sweep.get("trained") or (nominal, nominal)
    return not (lo - 1e-12 <= value <= hi + 1e-12)


