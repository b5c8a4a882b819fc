"""Vehicle calibration figure: steady speed per rotor setting and the steady turning circles."""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np

from auvpaper.plots.style import apply_style, save_figure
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
