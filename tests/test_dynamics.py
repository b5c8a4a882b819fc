"""SPEC §3 sanity targets of the vehicle model, each as a test."""

import math

import numpy as np
import pytest

from auvpaper.sim import dynamics as dyn
from auvpaper.sim.calibration import calibrate


@pytest.fixture(scope="module")
def cal(config):
    return calibrate(config)


@pytest.fixture(scope="module")
def params(config):
    return dyn.vehicle_params(config.vehicle, config.sim.dt)


def test_steady_straight_speeds(cal):
    speed = {s.rotor: s.speed for s in cal.straight}
    assert 1.4 <= speed[-300.0] <= 1.6
    assert speed[-250.0] < speed[-300.0] < speed[-350.0] < 2.57
    for rotor in (-250.0, -350.0):  # roughly in proportion to the rotor speed
        assert speed[rotor] / speed[-300.0] == pytest.approx(rotor / -300.0, rel=0.05)


def test_simulated_speed_matches_the_steady_state_root(cal, params):
    for s in cal.straight:
        assert s.speed == pytest.approx(dyn.steady_speed(params, s.rotor), rel=1e-3)


def test_max_rotor_gives_the_papers_max_speed(params):
    assert dyn.steady_speed(params, -params.rotor_limit) == pytest.approx(2.57, abs=0.02)


def test_turning_radii(cal):
    by = {(abs(t.rudder), t.rotor): t for t in cal.turns}
    for rotor in (-250.0, -300.0, -350.0):
        assert 5.0 <= by[(0.364, rotor)].radius_m <= 9.0
        assert by[(0.25, rotor)].radius_m > by[(0.364, rotor)].radius_m
    for rudder in (0.25, 0.364):
        radii = [t.radius_m for t in cal.turns if abs(t.rudder) == rudder]
        assert max(radii) / min(radii) < 1.10  # barely depends on the rotor speed


def test_turn_left_is_counter_clockwise(cal):
    for t in cal.turns:
        assert (t.direction == "left") == (t.fin1 < 0)
        assert math.copysign(1, t.yaw_rate) == (1 if t.fin1 < 0 else -1)


def test_speed_falls_in_a_turn(cal):
    for t in cal.turns:
        assert 10.0 <= t.speed_drop_pct <= 25.0


def test_yaw_kick_dies_out(params):
    s0 = dyn.initial_state(0, 0, 0, dyn.steady_speed(params, -300), -300)
    s0[dyn.IR] = 0.1
    traj = dyn.simulate(s0, np.array([0.0]), np.array([-300.0]), 600, params, dyn.EULER, 0.0, 0.0)
    assert abs(traj[-1, dyn.IR]) < 1e-3  # after 30 s
    assert abs(traj[-1, dyn.IV]) < 1e-3


def _zigzag_commands(params, rudder, rotor, periods, hold):
    """Commands of a zig-zag manoeuvre (IMO style): full rudder until the heading passes
    +-20 degrees, then the other way; decided at control-period boundaries on the reference run."""
    s = dyn.initial_state(0, 0, 0, dyn.steady_speed(params, rotor), rotor)
    cmds, side = [], 1.0
    for _ in range(periods):
        if side * s[dyn.IPSI] > math.radians(20):
            side = -side
        cmds.append(side * rudder)
        s = dyn.simulate(s, np.array([cmds[-1]]), np.array([rotor]), hold, params, dyn.RK4,
                         0.0, 0.0)[-1]
    return np.array(cmds)


@pytest.mark.parametrize("manoeuvre", ["turning_circle", "zigzag"])
def test_integrator_matches_fine_rk4_within_5cm_after_60s(config, manoeuvre):
    """The configured integrator at its step against RK4 at a 10x finer step, 60 s of the two
    standard manoeuvres at rudder 0.364, in a current. (With a random command every control
    period the gap is larger: see docs/environment.md, "The simulator".)"""
    coarse = dyn.vehicle_params(config.vehicle, config.sim.dt)
    fine = dyn.vehicle_params(config.vehicle, config.sim.dt / 10)
    periods = int(round(60.0 / config.sim.control_period_s))
    if manoeuvre == "turning_circle":
        rudder = np.full(periods, 0.364)
    else:
        rudder = _zigzag_commands(fine, 0.364, -300.0, periods, 10 * config.sim.substeps)
    rotor = np.full(periods, -300.0)
    s0 = dyn.initial_state(0, 0, 0, dyn.steady_speed(coarse, -300), -300)
    integrator = dyn.INTEGRATORS[config.sim.integrator]
    a = dyn.simulate(s0, rudder, rotor, config.sim.substeps, coarse, integrator, 0.1, -0.05)
    b = dyn.simulate(s0, rudder, rotor, 10 * config.sim.substeps, fine, dyn.RK4, 0.1, -0.05)
    gap = np.hypot(a[-1, dyn.IX] - b[-1, dyn.IX], a[-1, dyn.IY] - b[-1, dyn.IY])
    assert gap < 0.05, f"{gap:.3f} m apart after 60 s"
    if manoeuvre == "zigzag":
        assert np.ptp(b[:, dyn.IPSI]) > math.radians(35)  # the manoeuvre did zig and zag


@pytest.mark.parametrize("v, r", [(0.1, 0.2), (-0.3, 0.05), (0.0, 0.3), (0.2, 0.0), (-0.05, -0.4),
                                  (0.0, 0.0), (0.23, -0.2)])
def test_crossflow_closed_form_equals_quadrature(v, r):
    h = 1.15
    x = np.linspace(-h, h, 200001)
    s = v + r * x
    i0, i1 = dyn.crossflow_integrals(v, r, h)
    assert i0 == pytest.approx(np.trapezoid(s * np.abs(s), x), abs=1e-9)
    assert i1 == pytest.approx(np.trapezoid(x * s * np.abs(s), x), abs=1e-9)


def test_current_drifts_the_vehicle(params):
    s0 = dyn.initial_state(0, 0, 0, 0.0, 0.0)
    traj = dyn.simulate(s0, np.array([0.0]), np.array([0.0]), 200, params, dyn.EULER, 0.0, 0.2)
    assert traj[-1, dyn.IY] == pytest.approx(0.2 * 200 * params.dt)
    assert traj[-1, dyn.IX] == pytest.approx(0.0)
