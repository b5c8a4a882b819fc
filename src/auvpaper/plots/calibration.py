"""Vehicle calibration figure: steady speed per rotor setting and the steady turning circles."""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np

from auvpaper.plots.style import apply_style, save_figure
from auvpaper.sim import dynamics as dyn
from auvpaper.sim import six_dof as six
from auvpaper.sim.calibration import Calibration

MAX_SPEED = 2.57  # m/s, 5 kn (paper §2.3)


def plot_calibration(cal: Calibration, path: str | os.PathLike) -> None:
    apply_style()
    fig, (ax_speed, ax_turn) = plt.subplots(
        1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [1, 1.5]}
    )
    rotors = np.array([abs(s.rotor) for s in cal.straight])
    speeds = np.array([s.speed for s in cal.straight])
    ax_speed.plot(rotors, speeds, "o-", color="#1f4e9c", label="straight, steady")
    for rudder in sorted({abs(t.rudder) for t in cal.turns}):
        turn = sorted((t for t in cal.turns if abs(t.rudder) == rudder and t.rudder > 0),
                      key=lambda t: abs(t.rotor))
        ax_speed.plot([abs(t.rotor) for t in turn], [t.speed for t in turn], "s--",
                      label=f"in turn, |rudder| {rudder:.3f} rad")
    for r, u in zip(rotors, speeds, strict=True):
        ax_speed.annotate(f"{u:.2f}", (r, u), textcoords="offset points", xytext=(-8, 8))
    ax_speed.axhline(MAX_SPEED, color="grey", lw=1, ls=":", label="max speed 5 kn")
    ax_speed.set_xlabel("rotor speed |ω| (rad/s, ahead)")
    ax_speed.set_ylabel("speed through the water (m/s)")
    ax_speed.set_ylim(0, 2.8)
    ax_speed.set_title("(a) steady speed")
    ax_speed.legend(loc="lower right", fontsize=8)

    styles = {250.0: ":", 300.0: "-", 350.0: "--"}
    colours = {}
    palette = ["#2a9d8f", "#e76f51"]
    for t in cal.turns:
        key = abs(t.rudder)
        colours.setdefault(key, palette[len(colours) % len(palette)])
        xy = cal.trajectories[(t.fin1, t.rotor)]
        label = f"|rudder| {key:.3f} rad, rotor {abs(t.rotor):.0f}: R = {t.radius_m:.1f} m"
        ax_turn.plot(xy[:, 0], xy[:, 1], color=colours[key], ls=styles.get(abs(t.rotor), "-"),
                     lw=1.2, label=label if t.direction == "left" else None)
    ax_turn.plot(0, 0, "k>", ms=8, ls="none", label="start at (0, 0), heading +x")
    ax_turn.set_aspect("equal")
    ax_turn.set_xlabel("x (m)")
    ax_turn.set_ylabel("y (m)")
    ax_turn.set_title("(b) steady turning circles (no current)\n"
                      "upper: turn left (Fin1 < 0), counter-clockwise; lower: turn right",
                      fontsize=10)
    ax_turn.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8)
    fig.suptitle("Sailfish 210 planar model: calibration of the action tables", y=1.04)
    save_figure(fig, path)


def plot_model_comparison(rows: list[dict], traces: dict, dt: float,
                          path: str | os.PathLike) -> None:
    """Turn circles of the planar and 6-DOF models, and the 6-DOF model's depth, roll and
    pitch in each manoeuvre (``sim.calibration.compare_models``)."""
    apply_style()
    fig = plt.figure(figsize=(12, 6.4))
    grid = fig.add_gridspec(3, 2, width_ratios=[1.0, 1.0])
    ax_turn = fig.add_subplot(grid[:, 0])
    axes = [fig.add_subplot(grid[k, 1]) for k in range(3)]
    colours = ["#555555", "#2a9d8f", "#e76f51", "#1f4e9c"]
    by_rudder = {r["rudder"]: r for r in rows}
    for colour, (rudder, tr) in zip(colours, traces.items(), strict=False):
        row = by_rudder[rudder]
        label = ("straight" if rudder == 0 else
                 f"rudder {rudder:.3f} rad: R {row['radius_m_planar']:.2f} m planar, "
                 f"{row['radius_m_six_dof']:.2f} m 6-DOF")
        ax_turn.plot(tr["planar"][:, dyn.IX], tr["planar"][:, dyn.IY], color=colour, lw=2.4,
                     alpha=0.35, label=label)
        ax_turn.plot(tr["six_dof"][:, dyn.IX], tr["six_dof"][:, dyn.IY], color=colour, lw=1.0,
                     ls="--")
        att = six.attitude(tr["six_dof"])
        t = np.arange(len(att["depth"])) * dt
        for ax, key, scale in zip(axes, ("depth", "roll", "pitch"), (1.0, 180 / np.pi,
                                                                     180 / np.pi), strict=True):
            ax.plot(t, att[key] * scale, color=colour, lw=1.1)
    ax_turn.plot([], [], color="k", lw=2.4, alpha=0.35, label="planar (3-DOF)")
    ax_turn.plot([], [], color="k", lw=1.0, ls="--", label="6-DOF")
    ax_turn.set_xlim(-12, 40)
    ax_turn.set_ylim(-3, 40)
    ax_turn.set_aspect("equal")
    ax_turn.set_xlabel("x (m)")
    ax_turn.set_ylabel("y (m)")
    ax_turn.set_title("(a) turns at rotor -300 rad/s (counter-clockwise), no current",
                      fontsize=10)
    ax_turn.legend(loc="upper left", fontsize=8)
    for ax, label in zip(axes, ("depth (m, down)", "roll (deg, starboard down)",
                                "pitch (deg, nose up)"), strict=True):
        ax.set_ylabel(label, fontsize=9)
    axes[0].invert_yaxis()
    axes[0].set_title("(b) the 6-DOF model under its depth autopilot", fontsize=10)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle("Sailfish 210: planar and 6-DOF models in the same manoeuvres", y=1.0)
    save_figure(fig, path)
