"""Fig 9-13: one evaluation episode per method — time series of g, a, d and x-y trajectories.

Episode rule (documented, the same for every method): episode 0 of the evaluation rollouts
(``evaluation.seed``, so every method faces the same current) of the first seed in
``runs.seeds``; the expert is the optimal expert pair (of the replicate that seed's imitation
run learned from) on the same episode.
"""

from __future__ import annotations

import json
import os
import re

import h5py
import matplotlib.pyplot as plt
import numpy as np

from auvpaper.config import Config
from auvpaper.data.demos import AGENTS, load_demos
from auvpaper.plots.scenarios import TASK_TITLES, draw_world
from auvpaper.plots.style import apply_style, method_colour, method_label, save_figure

EPISODE = 0


def episode_trace(path: str | os.PathLike, episode: int = EPISODE) -> dict[str, np.ndarray]:
    """Per-agent arrays of one episode of an evaluation trace file."""
    load_demos(path)  # validates the file (format, datasets), naming what is wrong
    out = {}
    with h5py.File(path, "r") as f:
        g = f[f"episode_{episode}"]
        fields = json.loads(f.attrs["observation_spaces"])
        for agent in AGENTS:
            obs = g[f"observations/{agent}"][()]
            sectors = [k for k, name in enumerate(fields[agent]["fields"])
                       if re.fullmatch(r"d\d+", name)]  # the paper's fan (not e_z, v_k)
            out[agent] = {"obs": obs, "position": g[f"positions/{agent}"][()],
                          "d": obs[:, sectors].min(axis=1)}
            if "attitudes" in g:  # the 6-DOF model's depth, roll and pitch
                out[agent]["depth"] = g[f"attitudes/{agent}"][:, 0]
        out["success"] = bool(g.attrs["success"])
    return out


def plot_time_series(traces: dict[str, dict], period: float, path: str | os.PathLike,
                     task_title: str) -> None:
    """Leader (a-c) and follower (d-f): g, a, d over time for each method."""
    apply_style()
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.4), sharex=True)
    names = ("distance g (m)", "heading deviation a (rad)", "closest obstacle d (m)")
    for row, agent in enumerate(AGENTS):
        for method, tr in traces.items():
            obs = tr[agent]["obs"]
            t = np.arange(len(obs)) * period
            for col in range(3):
                y = obs[:, col] if col < 2 else tr[agent]["d"]
                axes[row, col].plot(t, y, color=method_colour(method), lw=1.2,
                                    label=method_label(method))
        for col in range(3):
            ax = axes[row, col]
            letter = "abcdef"[3 * row + col]
            ax.set_title(f"({letter}) {agent}: {names[col].split(' (')[0]}")
            ax.set_ylabel(names[col])
            if row == 1:
                ax.set_xlabel("time (s)")
        axes[row, 0].axhline(15.0 if agent == "follower" else 0.0, color="grey", lw=0.8, ls=":")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"{task_title}: one test episode (evaluation episode {EPISODE})", y=1.01)
    fig.tight_layout()
    save_figure(fig, path)


def plot_trajectories(config: Config, panels: list[tuple[str, dict[str, dict]]],
                      path: str | os.PathLike) -> None:
    """x-y paths of leader (solid) and follower (dashed) per method, one panel per task."""
    apply_style()
    fig, axes = plt.subplots(len(panels), 1, figsize=(11, 3.6 * len(panels)), squeeze=False)
    for ax, (task, traces) in zip(axes[:, 0], panels, strict=True):
        draw_world(ax, config, task, legend=False)
        for method, tr in traces.items():
            for agent, ls in (("leader", "-"), ("follower", "--")):
                xy = tr[agent]["position"]
                ax.plot(xy[:, 0], xy[:, 1], color=method_colour(method), ls=ls, lw=1.3,
                        label=f"{method_label(method)} {agent}")
        ax.set_title(TASK_TITLES.get(task, task))
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def read_examples(path: str | os.PathLike) -> list[tuple[dict, dict[str, np.ndarray], bool]]:
    """The example episodes of an examples file (the zero-shot columns', the layouts'): its
    attribute ``examples`` labels episode k (method, seed, task or layout); each as (label,
    positions per agent, success), in file order."""
    out = []
    with h5py.File(path, "r") as f:
        agents = [str(a) for a in f.attrs["agents"]]
        labels = json.loads(f.attrs["examples"])
        for k, label in enumerate(labels):
            g = f[f"episode_{k}"]
            out.append((label, {a: g[f"positions/{a}"][()] for a in agents},
                        bool(g.attrs["success"])))
    return out
