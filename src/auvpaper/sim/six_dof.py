"""Six-degree-of-freedom model of the Sailfish 210 (Fossen's body-frame equations; SPEC §13,
docs/vehicle.md): ``vehicle.model: six_dof``. The planar model (``auvpaper.sim.dynamics``) stays
the study's; this one lets the vehicle roll, pitch and change depth.

Frame: the planar model's, extended to a right-handed one with z up: inertial x, y (left), z up;
body x forward, y to port, z up; ZYX Euler angles (psi about z as the planar heading, theta
about the body y, phi about the body x). The origin is the centre of gravity; the centre of
buoyancy is ``metacentric_height`` above it, where the hull's, fins' and thruster's forces act
(their moments about the CG add -h Y to roll and h X to pitch). With the CG as origin the
rigid-body mass matrix is diagonal, and with the added mass diagonal too the equations are
Kirchhoff's, M nu_dot + C(nu) nu + D(nu) nu + g(eta) = tau, written out per axis in
``accelerations``. The Munk moments of the ideal fluid are kept at ``vehicle.munk_factor`` in
yaw (as the planar model) and in pitch; weight equals buoyancy.

A vehicle's state is the planar 8-vector followed by the vertical and attitude states:

    [x, y, psi, u, v, r, delta, omega, depth, phi, theta, w, p, q, delta_e]

so every reader of the planar state (observations, rewards, terminations) reads the planar
projection unchanged. ``depth`` is positive down (m); ``delta_e`` is the actual elevator angle
(positive: nose up). The elevator is commanded by a depth autopilot (``autopilot``), never by
the policies. The horizontal current enters as in the planar model (it only adds to the
position rate); ``vertical_current`` adds an upward water velocity the same way.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from auvpaper._jit import kernel
from auvpaper.config import VehicleConfig
from auvpaper.sim import dynamics as dyn
from auvpaper.sim.fastmath import atan2

IDEPTH, IPHI, ITHETA, IW, IP, IQ, IELEV = range(8, 15)
STATE_SIZE = 15
ISETPOINT = 15  # the 3-D task's commanded depth (SPEC §14): a 16th state entry
STATE_SIZE_3D = 16
GRAVITY = 9.81  # m/s^2

SixDofParams = namedtuple(
    "SixDofParams",
    [
        "planar",  # the planar model's VehicleParams (surge, sway, yaw, rudder, thruster)
        "m33",  # m + A33, heave inertia, kg
        "m44",  # Ixx + A44, roll inertia, kg m^2
        "m55",  # Iyy + A55, pitch inertia, kg m^2
        "munk_pitch",  # f_M (A33 - A11), kg
        "lin_w",  # (m + A33) / T_heave, kg/s (faded by exp(-fade U))
        "lin_p",  # 2 zeta sqrt(W h m44), kg m^2/s (roll damping, not faded)
        "lin_q",  # (Iyy + A55) / T_pitch, kg m^2/s (faded)
        "righting",  # W h, N m: the restoring moment per sin(angle)
        "height",  # h, m: the centre of buoyancy above the CG
        "elevator",  # count * 1/2 rho A CL_alpha, kg/m
        "elevator_x",  # m
        "depth_ref",  # m
        "vertical_current",  # m/s, up
        "depth_gain",
        "max_pitch",
        "pitch_gain",
        "rate_gain",
        "commanded",  # the 3-D task: the autopilot follows each vehicle's s[ISETPOINT]
    ],
)


def six_dof_params(v: VehicleConfig, dt: float, commanded: bool = False) -> SixDofParams:
    """The 6-DOF coefficients for a physics step ``dt`` from the config (``vehicle`` and
    ``vehicle.six_dof``); ``commanded``: the depth reference is each vehicle's set-point (the
    3-D task), not ``six_dof.depth``."""
    s = v.six_dof
    m44 = s.ixx + s.added_mass.roll
    righting = v.mass * GRAVITY * s.metacentric_height
    return SixDofParams(
        planar=dyn.vehicle_params(v, dt),
        m33=v.mass + s.added_mass.heave,
        m44=m44,
        m55=s.iyy + s.added_mass.pitch,
        munk_pitch=v.munk_factor * (s.added_mass.heave - v.added_mass.surge),
        lin_w=(v.mass + s.added_mass.heave) / s.heave_time_s,
        lin_p=2.0 * s.roll_damping_ratio * math.sqrt(righting * m44),
        lin_q=(s.iyy + s.added_mass.pitch) / s.pitch_time_s,
        righting=righting,
        height=s.metacentric_height,
        elevator=s.elevator.count * 0.5 * v.rho * s.elevator.area * s.elevator.lift_slope,
        elevator_x=s.elevator.x,
        depth_ref=s.depth,
        vertical_current=s.vertical_current,
        depth_gain=s.autopilot.depth_gain,
        max_pitch=s.autopilot.max_pitch,
        pitch_gain=s.autopilot.pitch_gain,
        rate_gain=s.autopilot.rate_gain,
        commanded=bool(commanded),
    )


@kernel
def accelerations(u, v, w, p, q, r, phi, theta, delta, delta_e, omega, sp):
    """(du, dv, dw, dp, dq, dr)/dt of the relative velocity (Kirchhoff's equations with a
    diagonal mass matrix, damping, fins, thruster and the restoring moments)."""
    pp = sp.planar
    speed = math.sqrt(u * u + v * v + w * w)
    fade = math.exp(-pp.fade * speed)
    # hull: surge drag, low-speed linear damping, cross-flow in both planes (strips), body lift
    iy0, iy1 = dyn.crossflow_integrals(v, r, pp.half_length)  # s = v + r x
    iz0, iz1 = dyn.crossflow_integrals(w, -q, pp.half_length)  # s = w - q x
    hull_y = -pp.hull_lift * u * v
    hull_z = -pp.hull_lift * u * w
    x_force = -pp.surge_drag * u * abs(u) - pp.lin_u * fade * u
    y_force = -pp.crossflow * iy0 - pp.lin_v * fade * v + hull_y
    z_force = -pp.crossflow * iz0 - sp.lin_w * fade * w + hull_z
    n_moment = -pp.crossflow * iy1 - pp.lin_r * fade * r + pp.hull_lift_x * hull_y
    m_moment = pp.crossflow * iz1 - sp.lin_q * fade * q - pp.hull_lift_x * hull_z
    # rudders (lift in the body x-y plane) and elevators (x-z plane), each perpendicular to its
    # local inflow, as the planar model's rudders
    wy = v + pp.rudder_x * r
    alpha = min(max(delta + atan2(wy, u), -pp.stall), pp.stall)
    lift_uf = pp.fin * alpha * math.sqrt(u * u + wy * wy)
    fy = -lift_uf * u
    x_force += lift_uf * wy
    y_force += fy
    n_moment += pp.rudder_x * fy
    wz = w - sp.elevator_x * q
    alpha_e = min(max(delta_e + atan2(wz, u), -pp.stall), pp.stall)
    lift_e = sp.elevator * alpha_e * math.sqrt(u * u + wz * wz)
    fz = -lift_e * u
    x_force += lift_e * wz
    z_force += fz
    m_moment -= sp.elevator_x * fz
    # thruster on the axis
    x_force += -pp.thrust_k * omega * abs(omega)
    # the forces act at the centre of buoyancy, h above the CG; restoring moments (W = B)
    ct = math.cos(theta)
    k_moment = -sp.height * y_force - sp.lin_p * p - sp.righting * ct * math.sin(phi)
    m_moment += sp.height * x_force - sp.righting * math.sin(theta)
    # Coriolis and centripetal terms of rigid body and added mass; Munk moments at f_M
    du = (x_force + pp.m22 * v * r - sp.m33 * w * q) / pp.m11
    dv = (y_force + sp.m33 * w * p - pp.m11 * u * r) / pp.m22
    dw = (z_force + pp.m11 * u * q - pp.m22 * v * p) / sp.m33
    dp = (k_moment - (pp.m66 - sp.m55) * q * r - (sp.m33 - pp.m22) * v * w) / sp.m44
    dq = (m_moment - (sp.m44 - pp.m66) * r * p + sp.munk_pitch * w * u) / sp.m55
    dr = (n_moment - (sp.m55 - sp.m44) * p * q - pp.munk * u * v) / pp.m66
    return du, dv, dw, dp, dq, dr


@kernel
def elevator_command(s, sp):
    """The depth autopilot: a pitch reference from the depth error (nose up when too deep,
    capped at ``max_pitch``), then a PD law on pitch; positive = nose up. The reference depth is
    ``six_dof.depth``, or the vehicle's set-point in the 3-D task (``commanded``)."""
    pitch_up = -s[ITHETA]  # theta > 0 is nose down in this frame
    depth_ref = s[ISETPOINT] if sp.commanded else sp.depth_ref
    ref = min(max(sp.depth_gain * (s[IDEPTH] - depth_ref), -sp.max_pitch), sp.max_pitch)
    return sp.pitch_gain * (ref - pitch_up) + sp.rate_gain * s[IQ]


@kernel
def _rates(y, delta, delta_e, omega, cx, cy, sp):
    """d/dt of the motion states y = (x, y, depth, phi, theta, psi, u, v, w, p, q, r), the
    actuators held at the given angles (tuples, not arrays: no allocation in the hot loop)."""
    phi, theta, psi = y[3], y[4], y[5]
    u, v, w, p, q, r = y[6], y[7], y[8], y[9], y[10], y[11]
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sn = math.cos(psi), math.sin(psi)
    du, dv, dw, dp, dq, dr = accelerations(u, v, w, p, q, r, phi, theta, delta, delta_e, omega,
                                           sp)
    return (cp * ct * u + (cp * st * sf - sn * cf) * v + (cp * st * cf + sn * sf) * w + cx,
            sn * ct * u + (sn * st * sf + cp * cf) * v + (sn * st * cf - cp * sf) * w + cy,
            -(-st * u + ct * sf * v + ct * cf * w + sp.vertical_current),  # depth is down
            p + st / ct * (q * sf + r * cf),
            q * cf - r * sf,
            (q * sf + r * cf) / ct,
            du, dv, dw, dp, dq, dr)


@kernel
def _plus(y, h, k):
    """y + h k for 12-tuples."""
    return (y[0] + h * k[0], y[1] + h * k[1], y[2] + h * k[2], y[3] + h * k[3],
            y[4] + h * k[4], y[5] + h * k[5], y[6] + h * k[6], y[7] + h * k[7],
            y[8] + h * k[8], y[9] + h * k[9], y[10] + h * k[10], y[11] + h * k[11])


@kernel
def advance(s, rudder_cmd, rotor_cmd, cx, cy, sp, integrator):
    """Advance one 6-DOF state ``s`` (15,) in place by one physics step: the autopilot's
    elevator command, then the 12 motion states by Euler, midpoint or RK4 (``integrator``, as
    the planar model's codes) with the actuators at their mean over the step (exact first-order
    lags, the planar model's treatment), then the lags. Inlined like every kernel: compiled as a
    separate function (fast-math across a call), a process that compiled it gave other episodes
    than one that loaded it from the cache (CHANGELOG.md, 2026-12-24); the planar loop's code is
    the same either way (its branch is pruned)."""
    pp = sp.planar
    dt = pp.dt
    rudder_cmd = dyn.clamp(rudder_cmd, pp.rudder_limit)
    rotor_cmd = dyn.clamp(rotor_cmd, pp.rotor_limit)
    elev_cmd = dyn.clamp(elevator_command(s, sp), pp.rudder_limit)
    delta = rudder_cmd + (s[dyn.IDELTA] - rudder_cmd) * pp.rudder_mean
    delta_e = elev_cmd + (s[IELEV] - elev_cmd) * pp.rudder_mean
    omega = rotor_cmd + (s[dyn.IOMEGA] - rotor_cmd) * pp.rotor_mean
    y = (s[dyn.IX], s[dyn.IY], s[IDEPTH], s[IPHI], s[ITHETA], s[dyn.IPSI], s[dyn.IU],
         s[dyn.IV], s[IW], s[IP], s[IQ], s[dyn.IR])
    k1 = _rates(y, delta, delta_e, omega, cx, cy, sp)
    if integrator == dyn.EULER:
        y = _plus(y, dt, k1)
    elif integrator == dyn.MIDPOINT:
        y = _plus(y, dt, _rates(_plus(y, 0.5 * dt, k1), delta, delta_e, omega, cx, cy, sp))
    else:
        k2 = _rates(_plus(y, 0.5 * dt, k1), delta, delta_e, omega, cx, cy, sp)
        k3 = _rates(_plus(y, 0.5 * dt, k2), delta, delta_e, omega, cx, cy, sp)
        k4 = _rates(_plus(y, dt, k3), delta, delta_e, omega, cx, cy, sp)
        y = _plus(_plus(_plus(_plus(y, dt / 6.0, k1), dt / 3.0, k2), dt / 3.0, k3), dt / 6.0,
                  k4)
    s[dyn.IX], s[dyn.IY], s[IDEPTH], s[IPHI], s[ITHETA], s[dyn.IPSI] = y[:6]
    s[dyn.IU], s[dyn.IV], s[IW], s[IP], s[IQ], s[dyn.IR] = y[6:]
    s[dyn.IDELTA] = rudder_cmd + (s[dyn.IDELTA] - rudder_cmd) * pp.rudder_decay
    s[IELEV] = elev_cmd + (s[IELEV] - elev_cmd) * pp.rudder_decay
    s[dyn.IOMEGA] = rotor_cmd + (s[dyn.IOMEGA] - rotor_cmd) * pp.rotor_decay


@kernel
def simulate(s0, rudder_cmds, rotor_cmds, hold_steps, sp, integrator, cx, cy):
    """``dynamics.simulate`` for the 6-DOF model: states (K+1, 15) through a command sequence,
    each command held ``hold_steps`` physics steps."""
    n = rudder_cmds.shape[0] * hold_steps
    out = np.empty((n + 1, STATE_SIZE))
    s = s0.copy()
    out[0] = s
    j = 0
    for k in range(rudder_cmds.shape[0]):
        for _ in range(hold_steps):
            advance(s, rudder_cmds[k], rotor_cmds[k], cx, cy, sp, integrator)
            j += 1
            out[j] = s
    return out


def initial_state(x: float, y: float, psi: float, speed: float, rotor: float,
                  depth: float) -> np.ndarray:
    """A level vehicle at (x, y, depth) heading psi, moving ahead at ``speed``."""
    s = np.zeros(STATE_SIZE)
    s[: dyn.STATE_SIZE] = dyn.initial_state(x, y, psi, speed, rotor)
    s[IDEPTH] = depth
    return s


def attitude(states: np.ndarray) -> dict[str, np.ndarray]:
    """Depth (m, down), roll (rad, starboard down) and pitch (rad, nose up) of 6-DOF states
    (..., 15): the conventions of Fossen's NED frame, which traces and demonstrations use."""
    return {"depth": states[..., IDEPTH], "roll": states[..., IPHI],
            "pitch": -states[..., ITHETA]}
