"""Planar 3-DOF manoeuvring model of the Sailfish 210 (Fossen form; SPEC §3, dynamics.md §6).

Frame: inertial x-y with y to the left and heading psi counter-clockwise from +x; body axes x
forward, y to port, yaw rate r counter-clockwise. (The sheet's NED equations are mirror-symmetric,
so they hold unchanged in this frame.) A vehicle's state is the 8-vector

    [x, y, psi, u, v, r, delta, omega]

with (u, v, r) the velocity relative to the water, delta the actual rudder angle (positive turns
counter-clockwise) and omega the actual rotor speed (negative = ahead). The current (cx, cy) is
horizontal, irrotational and slowly varying, so the relative-velocity equations are the calm-water
ones and the current only adds to the position rate (Fossen 2021 §10.3).

All functions are numba kernels on scalars so the batched environment can fuse them.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from auvpaper._jit import kernel
from auvpaper.config import VehicleConfig
from auvpaper.sim.fastmath import atan2

IX, IY, IPSI, IU, IV, IR, IDELTA, IOMEGA = range(8)
STATE_SIZE = 8
EULER, MIDPOINT, RK4 = 0, 1, 2
INTEGRATORS = {"euler": EULER, "midpoint": MIDPOINT, "rk4": RK4}

VehicleParams = namedtuple(
    "VehicleParams",
    [
        "m11",  # m + A11, surge inertia, kg
        "m22",  # m + A22, sway inertia, kg
        "m66",  # Iz + A66, yaw inertia, kg m^2
        "munk",  # f_M (A22 - A11), kg
        "surge_drag",  # -X_u|u|, kg/m
        "lin_u",  # (m + A11) / T_surge, kg/s (faded by exp(-fade U))
        "lin_v",  # (m + A22) / T_sway, kg/s
        "lin_r",  # (Iz + A66) / T_yaw, kg m^2/s
        "fade",  # 1/(m/s)
        "crossflow",  # 1/2 rho D Cd_c, kg/m^2
        "half_length",  # L / 2, m
        "hull_lift",  # 1/2 rho D^2 c_ydbeta, kg/m
        "hull_lift_x",  # m
        "fin",  # count * 1/2 rho A CL_alpha, kg/m (lift = fin * alpha * U_f^2)
        "rudder_x",  # m
        "stall",  # rad
        "rudder_limit",  # rad
        "rudder_tau",  # s
        "thrust_k",  # N/(rad/s)^2
        "rotor_tau",  # s
        "rotor_limit",  # rad/s
        "dt",  # physics step, s
        "rudder_decay",  # exp(-dt / rudder_tau): exact first-order lag over one step
        "rotor_decay",  # exp(-dt / rotor_tau)
        "rudder_mean",  # mean over one step of the lag's remaining gap: tau/dt (1 - decay)
        "rotor_mean",
    ],
)


def vehicle_params(v: VehicleConfig, dt: float) -> VehicleParams:
    """Derive the model coefficients (sheet §6.2) for a physics step ``dt`` from the config."""
    return VehicleParams(
        m11=v.mass + v.added_mass.surge,
        m22=v.mass + v.added_mass.sway,
        m66=v.izz + v.added_mass.yaw,
        munk=v.munk_factor * (v.added_mass.sway - v.added_mass.surge),
        surge_drag=v.surge_drag,
        lin_u=(v.mass + v.added_mass.surge) / v.low_speed_damping.surge_time_s,
        lin_v=(v.mass + v.added_mass.sway) / v.low_speed_damping.sway_time_s,
        lin_r=(v.izz + v.added_mass.yaw) / v.low_speed_damping.yaw_time_s,
        fade=v.low_speed_damping.fade,
        crossflow=0.5 * v.rho * v.diameter * v.crossflow_cd,
        half_length=0.5 * v.length,
        hull_lift=0.5 * v.rho * v.diameter**2 * v.hull_lift.coefficient,
        hull_lift_x=v.hull_lift.x,
        fin=v.rudder.count * 0.5 * v.rho * v.rudder.area * v.rudder.lift_slope,
        rudder_x=v.rudder.x,
        stall=v.rudder.stall_angle,
        rudder_limit=v.rudder.limit,
        rudder_tau=v.rudder.time_constant_s,
        thrust_k=v.thruster.k_t,
        rotor_tau=v.thruster.time_constant_s,
        rotor_limit=v.thruster.max_rotor,
        dt=dt,
        rudder_decay=math.exp(-dt / v.rudder.time_constant_s),
        rotor_decay=math.exp(-dt / v.thruster.time_constant_s),
        rudder_mean=v.rudder.time_constant_s / dt * (1 - math.exp(-dt / v.rudder.time_constant_s)),
        rotor_mean=(v.thruster.time_constant_s / dt
                    * (1 - math.exp(-dt / v.thruster.time_constant_s))),
    )


@kernel
def crossflow_integrals(v: float, r: float, h: float) -> tuple[float, float]:
    """Closed-form strip integrals over the hull x in [-h, h] with s = v + r x:

        I0 = int s|s| dx,  I1 = int x s|s| dx.

    The cross-flow force is Y = -k I0 and its moment N = -k I1 (sheet §6.2: strip theory in the
    limit of infinitely many strips). Where s keeps one sign, s|s| = sign * s^2 integrates to
    sign (2 v^2 h + 2 r^2 h^3 / 3) and sign (4 v r h^3 / 3); where s changes sign at
    x0 = -v/r inside the hull, the integral splits there, which gives the second pair.
    """
    h2 = h * h
    sign_v = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)
    whole0 = sign_v * (2.0 * v * v * h + 2.0 * r * r * h2 * h / 3.0)
    whole1 = sign_v * (4.0 * v * r * h2 * h / 3.0)
    sign_tail = 1.0 if r < 0.0 else -1.0  # sign of s at x = -h when s changes sign
    q = v / r if r != 0.0 else 0.0  # = -x0
    split0 = sign_tail * (-2.0 * v * v * q / 3.0 - 2.0 * v * r * h2)
    split1 = sign_tail * (v * v * q * q / 6.0 - v * v * h2 - 0.5 * r * r * h2 * h2)
    # both forms are computed and one selected: the sign change is unpredictable in the hot loop
    one_sign = abs(v) >= abs(r) * h
    return (whole0 if one_sign else split0), (whole1 if one_sign else split1)


@kernel
def accelerations(u, v, r, delta, omega, p):
    """(du/dt, dv/dt, dr/dt) of the relative velocity: M nu_dot + C(nu) nu + D(nu) nu = tau."""
    speed = math.sqrt(u * u + v * v)
    fade = math.exp(-p.fade * speed)
    # hull: surge drag, low-speed linear damping, cross-flow (strips), body lift
    i0, i1 = crossflow_integrals(v, r, p.half_length)
    hull_y = -p.hull_lift * u * v
    x_force = -p.surge_drag * u * abs(u) - p.lin_u * fade * u
    y_force = -p.crossflow * i0 - p.lin_v * fade * v + hull_y
    n_moment = -p.crossflow * i1 - p.lin_r * fade * r + p.hull_lift_x * hull_y
    # rudders: lift perpendicular to the local inflow (u, v + x_r r) at the tail
    wy = v + p.rudder_x * r
    uf2 = u * u + wy * wy
    alpha = min(max(delta + atan2(wy, u), -p.stall), p.stall)
    # lift L = fin alpha U_f^2 along (wy, -u) / U_f, so the components carry one U_f
    lift_uf = p.fin * alpha * math.sqrt(uf2)
    fy = -lift_uf * u
    x_force += lift_uf * wy
    y_force += fy
    n_moment += p.rudder_x * fy
    # thruster: negative rotor speed pushes ahead
    x_force += -p.thrust_k * omega * abs(omega)
    # rigid-body + added-mass Coriolis terms and the (partial) Munk moment
    du = (x_force + p.m22 * v * r) / p.m11
    dv = (y_force - p.m11 * u * r) / p.m22
    dr = (n_moment - p.munk * u * v) / p.m66
    return du, dv, dr


@kernel
def clamp(value, limit):
    if value > limit:
        return limit
    if value < -limit:
        return -limit
    return value


@kernel
def _derivative(s, rudder_cmd, rotor_cmd, cx, cy, p, out):
    du, dv, dr = accelerations(s[IU], s[IV], s[IR], s[IDELTA], s[IOMEGA], p)
    c, sn = math.cos(s[IPSI]), math.sin(s[IPSI])
    out[IX] = s[IU] * c - s[IV] * sn + cx
    out[IY] = s[IU] * sn + s[IV] * c + cy
    out[IPSI] = s[IR]
    out[IU] = du
    out[IV] = dv
    out[IR] = dr
    out[IDELTA] = (rudder_cmd - s[IDELTA]) / p.rudder_tau
    out[IOMEGA] = (rotor_cmd - s[IOMEGA]) / p.rotor_tau


@kernel
def _advance_rk4(s, rudder_cmd, rotor_cmd, cx, cy, p):
    """Classical RK4 over the whole 8-state (actuator lags included); the reference integrator.
    Inlined like every kernel: compiled separately with fast-math, a process that compiled it
    stepped other episodes than one that loaded it from the cache (CHANGELOG.md, 2026-12-24)."""
    dt = p.dt
    k1 = np.empty(STATE_SIZE)
    k2 = np.empty(STATE_SIZE)
    k3 = np.empty(STATE_SIZE)
    k4 = np.empty(STATE_SIZE)
    tmp = np.empty(STATE_SIZE)
    _derivative(s, rudder_cmd, rotor_cmd, cx, cy, p, k1)
    for j in range(STATE_SIZE):
        tmp[j] = s[j] + 0.5 * dt * k1[j]
    _derivative(tmp, rudder_cmd, rotor_cmd, cx, cy, p, k2)
    for j in range(STATE_SIZE):
        tmp[j] = s[j] + 0.5 * dt * k2[j]
    _derivative(tmp, rudder_cmd, rotor_cmd, cx, cy, p, k3)
    for j in range(STATE_SIZE):
        tmp[j] = s[j] + dt * k3[j]
    _derivative(tmp, rudder_cmd, rotor_cmd, cx, cy, p, k4)
    for j in range(STATE_SIZE):
        s[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


@kernel
def advance(s, rudder_cmd, rotor_cmd, cx, cy, p, integrator):
    """Advance one vehicle state ``s`` (8,) in place by one physics step ``p.dt``.

    ``rudder_cmd`` is the commanded rudder angle (rad, + turns counter-clockwise) and
    ``rotor_cmd`` the commanded rotor speed; both are clipped to their limits.
    """
    rudder_cmd = clamp(rudder_cmd, p.rudder_limit)
    rotor_cmd = clamp(rotor_cmd, p.rotor_limit)
    dt = p.dt
    if integrator != RK4:
        # actuators: exact first-order lags; the forces see their mean over the step
        delta = rudder_cmd + (s[IDELTA] - rudder_cmd) * p.rudder_mean
        omega = rotor_cmd + (s[IOMEGA] - rotor_cmd) * p.rotor_mean
        u0, v0, r0 = s[IU], s[IV], s[IR]
        du, dv, dr = accelerations(u0, v0, r0, delta, omega, p)
        if integrator == MIDPOINT:
            um, vm = u0 + 0.5 * dt * du, v0 + 0.5 * dt * dv
            du, dv, dr = accelerations(um, vm, r0 + 0.5 * dt * dr, delta, omega, p)
        u = u0 + dt * du
        v = v0 + dt * dv
        r = r0 + dt * dr
        if integrator == EULER:
            um, vm = u, v
        yaw = 0.5 * (r0 + r)
        psi_mid = s[IPSI] + 0.5 * dt * yaw
        c, sn = math.cos(psi_mid), math.sin(psi_mid)
        s[IX] += dt * (um * c - vm * sn + cx)
        s[IY] += dt * (um * sn + vm * c + cy)
        s[IPSI] += dt * yaw
        s[IU] = u
        s[IV] = v
        s[IR] = r
        s[IDELTA] = rudder_cmd + (s[IDELTA] - rudder_cmd) * p.rudder_decay
        s[IOMEGA] = rotor_cmd + (s[IOMEGA] - rotor_cmd) * p.rotor_decay
    else:
        _advance_rk4(s, rudder_cmd, rotor_cmd, cx, cy, p)


@kernel
def simulate(s0, rudder_cmds, rotor_cmds, hold_steps, p, integrator, cx, cy):
    """Run one vehicle from ``s0`` through a command sequence; return the states (K+1, 8).

    Command k is held for ``hold_steps`` physics steps of ``p.dt``; row j of the result is the
    state after j physics steps. Used by calibration and tests (the environment fuses its own
    loop).
    """
    n = rudder_cmds.shape[0] * hold_steps
    out = np.empty((n + 1, STATE_SIZE))
    s = s0.copy()
    out[0] = s
    j = 0
    for k in range(rudder_cmds.shape[0]):
        for _ in range(hold_steps):
            advance(s, rudder_cmds[k], rotor_cmds[k], cx, cy, p, integrator)
            j += 1
            out[j] = s
    return out


def steady_speed(p: VehicleParams, rotor: float) -> float:
    """Steady straight surge speed (m/s) at a rotor speed: the root of X(u) = 0 with v = r = 0."""
    thrust = -p.thrust_k * rotor * abs(rotor)
    if thrust <= 0.0:
        return 0.0
    lo, hi = 0.0, 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        force = thrust - p.surge_drag * mid * mid - p.lin_u * math.exp(-p.fade * mid) * mid
        lo, hi = (mid, hi) if force > 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def initial_state(x: float, y: float, psi: float, speed: float, rotor: float) -> np.ndarray:
    """A vehicle at (x, y) heading psi moving ahead at ``speed``, rudder 0, rotor at ``rotor``."""
    s = np.zeros(STATE_SIZE)
    s[IX], s[IY], s[IPSI], s[IU], s[IOMEGA] = x, y, psi, speed, rotor
    return s
