"""Fig 8: evaluation-reward return per training episode, leader and follower panels.

Each seed's curve is smoothed with a trailing mean over ``window`` episodes; the line is the
mean over seeds and the band its 95 % bootstrap confidence interval (seaborn, fixed bootstrap
seed). Red lines mark the optimal and sub-optimal experts' returns (``selection.csv``).
"""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import pandas as pd
import seaborn as sns

from auvpaper.plots.style import apply_style, save_figure

LABELS = {
    "magail_optimal": "MAGAIL Optimal",
    "magail_suboptimal": "MAGAIL Suboptimal",
    "ippo": "IPPO",
    "magail_uniform": "MAGAIL Optimal, uniform sampling",
    "ippo_tuned": "IPPO, experts' PPO settings",
    "bc": "BC",
}
COLOURS = {
    "magail_optimal": "#1f77b4", "magail_suboptimal": "#2ca02c", "ippo": "#ff7f0e",
    "magail_uniform": "#9467bd", "ippo_tuned": "#8c564b", "bc": "#7f7f7f",
}
AGENT_COLUMNS = (("leader", "return_leader"), ("follower", "return_follower"))


def smoothed(curves: dict[tuple[str, int], pd.DataFrame], window: int, every: int) -> pd.DataFrame:
    """Long table (method, seed, episode, agent, return) of trailing means, every ``every``."""
    parts = []
    for (method, seed), c in curves.items():
        for agent, col in AGENT_COLUMNS:
            r = c[col].rolling(window, min_periods=1).mean()
            keep = (c.episode % every == 0) | (c.episode == c.episode.max())
            parts.append(pd.DataFrame({"method": method, "seed": seed, "agent": agent,
                                       "episode": c.episode[keep], "return": r[keep]}))
    return pd.concat(parts, ignore_index=True)


def plot_learning_curves(curves: dict[tuple[str, int], pd.DataFrame], selection: pd.DataFrame,
                         methods: list[str], path: str | os.PathLike, window: int = 50,
                         every: int = 10, lines: dict[str, pd.DataFrame] | None = None,
                         title: str | None = None) -> None:
    """Draw the methods' curves (and, from ``lines``, methods shown by their final return)."""
    apply_style()
    data = smoothed({k: v for k, v in curves.items() if k[0] in methods}, window, every)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4), sharex=True)
    for ax, (agent, col) in zip(axes, AGENT_COLUMNS, strict=True):
        sub = data[data.agent == agent]
        sns.lineplot(data=sub, x="episode", y="return", hue="method", hue_order=methods,
                     palette=COLOURS, errorbar=("ci", 95), n_boot=1000, seed=0, ax=ax,
                     legend=False)
        for method, frame in (lines or {}).items():
            ax.axhline(frame[col].mean(), color=COLOURS.get(method, "k"), ls="--", lw=1.2)
        for name, ls in (("optimal", "-"), ("suboptimal", ":")):
            value = selection[(selection.selection == name) & (selection.agent == agent)]
            ax.axhline(float(value.mean_return.iloc[0]), color="#c0392b", ls=ls, lw=1.3)
        ax.set_title(f"({'a' if agent == 'leader' else 'b'}) {agent} AUV")
        ax.set_xlabel("training episode")
        ax.set_ylabel(f"return per episode (trailing mean of {window})")
        ax.set_ylim(-220, 230)
    handles = [plt.Line2D([], [], color=COLOURS[m], lw=2, label=LABELS.get(m, m)) for m in methods]
    handles += [plt.Line2D([], [], color=COLOURS.get(m, "k"), ls="--",
                           label=f"{LABELS.get(m, m)} (final return)") for m in (lines or {})]
    handles += [plt.Line2D([], [], color="#c0392b", ls="-", label="expert, optimal"),
                plt.Line2D([], [], color="#c0392b", ls=":", label="expert, sub-optimal")]
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 4), frameon=False,
               bbox_to_anchor=(0.5, -0.08))
    seeds = sorted({s for (_, s) in curves})
    fig.suptitle(title or f"Evaluation-reward return during training (mean of seeds {seeds}, "
                 "95 % CI)", y=1.02)
    fig.tight_layout()
    save_figure(fig, path)
