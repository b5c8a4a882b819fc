"""Vehicle calibration: steady straight speeds and steady turning circles of the action tables,
in the config's vehicle model (``vehicle.model``); and the two models side by side.

Each manoeuvre starts at the steady straight speed of its rotor setting, holds one command for
``calibration.duration_s`` with no current, and averages the last ``calibration.fit_window_s``.
The turning radius is the steady speed over the steady yaw rate, R = U / |r|.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from auvpaper.config import Config
from auvpaper.sim import dynamics as dyn
from auvpaper.sim import six_dof as six


@dataclass(frozen=True)
class StraightRun:
    rotor: float  # rad/s (negative = ahead)
    speed: float  # steady speed, m/s
    time_to_90pct_s: float  # from rest to 90 % of the steady speed


@dataclass(frozen=True)
class TurnRun:
    fin1: float  # commanded Fin1, rad (table convention)
    rudder: float  # model rudder angle = fin1_sign * Fin1, rad (+ turns counter-clockwise)
    rotor: float
    radius_m: float
    speed: float  # steady in-turn speed, m/s
    yaw_rate: float  # steady yaw rate, rad/s (+ counter-clockwise)
    speed_drop_pct: float  # in-turn speed below the straight speed at this rotor
    direction: str  # "left" (counter-clockwise) or "right"


@dataclass(frozen=True)
class Calibration:
    straight: list[StraightRun]
    turns: list[TurnRun]
    trajectories: dict[tuple[float, float], np.ndarray]  # (fin1, rotor) -> (K, 2) x, y

    def to_json(self) -> dict:
        """``speed``: rotor -> m/s; ``turn``: one record per (rudder, rotor)."""
        return {
            "speed": {_rotor_key(s.rotor): s.speed for s in self.straight},
            "turn": [
                {k: v for k, v in asdict(t).items() if k != "fin1"} | {"fin1": t.fin1}
                for t in self.turns
            ],
        }

    def rows(self) -> list[dict]:
        """Flat table rows (one per manoeuvre) for ``results/calibration/vehicle.csv``."""
        out = []
        for s in self.straight:
            out.append({"manoeuvre": "straight", "fin1": 0.0, "rudder": 0.0, "rotor": s.rotor,
                        "speed": s.speed, "radius_m": math.inf, "yaw_rate": 0.0,
                        "speed_drop_pct": 0.0, "direction": "straight",
                        "time_to_90pct_s": s.time_to_90pct_s})
        for t in self.turns:
            out.append({"manoeuvre": "turn", "fin1": t.fin1, "rudder": t.rudder,
                        "rotor": t.rotor, "speed": t.speed, "radius_m": t.radius_m,
                        "yaw_rate": t.yaw_rate, "speed_drop_pct": t.speed_drop_pct,
                        "direction": t.direction, "time_to_90pct_s": math.nan})
        return out


def _rotor_key(rotor: float) -> str:
    return str(int(rotor)) if float(rotor).is_integer() else repr(float(rotor))


def _start(config: Config, speed: float, rotor: float) -> np.ndarray:
    """A manoeuvre's first state in the config's vehicle model (the 6-DOF one at its depth)."""
    if config.vehicle.model == "six_dof":
        return six.initial_state(0, 0, 0, speed, rotor, config.vehicle.six_dof.depth)
    return dyn.initial_state(0, 0, 0, speed, rotor)


def _run(config: Config, s0: np.ndarray, rudder: float, rotor: float) -> np.ndarray:
    """One manoeuvre in the config's vehicle model: its states (its first 8 the planar ones)."""
    sim = config.sim
    steps = int(round(config.calibration.duration_s / sim.dt))
    cmd, rot, integrator = np.array([rudder]), np.array([rotor]), dyn.INTEGRATORS[sim.integrator]
    if config.vehicle.model == "six_dof":
        sp = six.six_dof_params(config.vehicle, sim.dt)
        return six.simulate(s0, cmd, rot, steps, sp, integrator, 0.0, 0.0)
    p = dyn.vehicle_params(config.vehicle, sim.dt)
    return dyn.simulate(s0, cmd, rot, steps, p, integrator, 0.0, 0.0)


def calibrate(config: Config) -> Calibration:
    """Measure every rotor setting and every (Fin1, rotor) turn of the two action tables."""
    sim = config.sim
    p = dyn.vehicle_params(config.vehicle, sim.dt)
    window = max(1, int(round(config.calibration.fit_window_s / sim.dt)))
    actions = list(config.actions.leader) + list(config.actions.follower)
    rotors = sorted({a.rotor for a in actions}, key=abs)
    straight, base_speed = [], {}
    for rotor in rotors:
        traj = _run(config, _start(config, 0.0, 0.0), 0.0, rotor)
        u = traj[:, dyn.IU]
        steady = float(u[-window:].mean())
        reach = np.flatnonzero(u >= 0.9 * steady)
        reached = float(reach[0] * sim.dt) if reach.size else math.nan
        straight.append(StraightRun(rotor, steady, reached))
        base_speed[rotor] = steady
    turns, trajectories = [], {}
    combos = sorted({(a.fin1, a.rotor) for a in actions if a.fin1 != 0.0},
                    key=lambda c: (abs(c[1]), c[0]))
    for fin1, rotor in combos:
        rudder = config.vehicle.rudder.fin1_sign * fin1
        traj = _run(config, _start(config, dyn.steady_speed(p, rotor), rotor), rudder, rotor)
        tail = traj[-window:]
        speed = float(np.hypot(tail[:, dyn.IU], tail[:, dyn.IV]).mean())
        yaw = float(tail[:, dyn.IR].mean())
        turns.append(
            TurnRun(
                fin1=fin1,
                rudder=rudder,
                rotor=rotor,
                radius_m=speed / abs(yaw) if yaw != 0 else math.inf,
                speed=speed,
                yaw_rate=yaw,
                speed_drop_pct=100.0 * (1.0 - speed / base_speed[rotor]),
                direction="left" if yaw > 0 else "right",
            )
        )
        trajectories[(fin1, rotor)] = traj[:, dyn.IX : dyn.IY + 1].copy()
    return Calibration(straight, turns, trajectories)


def write_table(cal: Calibration, path) -> None:
    """Write the calibration rows as CSV (atomically)."""
    import pandas as pd

    from auvpaper.io import write_csv

    write_csv(pd.DataFrame(cal.rows()), path)


# ------------------------------------------------------------------ the 6-DOF model beside it

COMPARE_RUDDERS = (0.25, 0.364, math.pi / 4)  # rad: the tables' two angles and full rudder


def compare_models(config: Config, rotor: float = -300.0) -> tuple[list[dict], dict]:
    """The planar and 6-DOF models (``vehicle.six_dof``) in the same manoeuvres at ``rotor``:
    the straight run and a counter-clockwise turn at each of ``COMPARE_RUDDERS``, each from the
    planar model's steady straight speed for ``calibration.duration_s`` with no current. Rows:
    steady speed and turning radius of both, and for the 6-DOF model the largest depth
    excursion from its autopilot's depth, |roll| and |pitch| over the manoeuvre. Traces:
    rudder -> {"planar": (K, 8) states, "six_dof": (K, 15) states}."""
    sim = config.sim
    p = dyn.vehicle_params(config.vehicle, sim.dt)
    sp = six.six_dof_params(config.vehicle, sim.dt)
    steps = int(round(config.calibration.duration_s / sim.dt))
    window = max(1, int(round(config.calibration.fit_window_s / sim.dt)))
    integrator = dyn.INTEGRATORS[sim.integrator]
    depth = config.vehicle.six_dof.depth
    u0 = dyn.steady_speed(p, rotor)
    rows, traces = [], {}
    for rudder in (0.0, *COMPARE_RUDDERS):
        cmd, rot = np.array([rudder]), np.array([rotor])
        planar = dyn.simulate(dyn.initial_state(0, 0, 0, u0, rotor), cmd, rot, steps, p,
                              integrator, 0.0, 0.0)
        full = six.simulate(six.initial_state(0, 0, 0, u0, rotor, depth), cmd, rot, steps, sp,
                            integrator, 0.0, 0.0)
        row = {"manoeuvre": "straight" if rudder == 0 else "turn", "rudder": rudder,
               "rotor": rotor}
        for name, traj in (("planar", planar), ("six_dof", full)):
            tail = traj[-window:]
            speed = float(np.hypot(tail[:, dyn.IU], tail[:, dyn.IV]).mean())
            yaw = float(tail[:, dyn.IR].mean())
            row[f"speed_{name}"] = speed
            row[f"radius_m_{name}"] = speed / abs(yaw) if rudder != 0 and yaw != 0 else math.inf
        att = six.attitude(full)
        row["depth_excursion_m"] = float(np.abs(att["depth"] - depth).max())
        row["max_roll_deg"] = float(np.degrees(np.abs(att["roll"]).max()))
        row["max_pitch_deg"] = float(np.degrees(np.abs(att["pitch"]).max()))
        rows.append(row)
        traces[rudder] = {"planar": planar, "six_dof": full}
    return rows, traces
