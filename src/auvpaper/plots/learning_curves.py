"""Fig 8: evaluation-reward return per training episode, a panel per agent (leader, follower;
in a trained formation, every follower of the column).

Each seed's curve is smoothed with a trailing mean over ``window`` episodes; the line is the
mean over seeds and the band its 95 % CI (:func:`auvpaper.eval.stats.band`, seeded;
two-level over expert replicates and their seeds for the methods that learn from an expert).
``per_seed`` adds each seed's smoothed curve as a thin line. Red lines mark every expert
replicate's optimal (solid) and sub-optimal (dotted) return (their ``selection.csv``).
"""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from auvpaper.eval.stats import Bootstrap, band
from auvpaper.eval.summary import final_mean
from auvpaper.plots.style import (
    EXPERT_COLOUR,
    apply_style,
    method_colour,
    method_label,
    save_figure,
)

Y_LIMITS = (-220, 230)  # returns lie in about [-200, 210] (failure penalty -200, experts ~205)


def smoothed(curves: dict[tuple[str, int], pd.DataFrame], window: int, every: int,
             agents: tuple[str, ...]) -> pd.DataFrame:
    """Long table (method, seed, episode, agent, return) of trailing means, every ``every``."""
    parts = []
    for (method, seed), c in curves.items():
        for agent in agents:
            r = c[f"return_{agent}"].rolling(window, min_periods=1).mean()
            keep = (c.episode % every == 0) | (c.episode == c.episode.max())
            parts.append(pd.DataFrame({"method": method, "seed": seed, "agent": agent,
                                       "episode": c.episode[keep], "return": r[keep]}))
    return pd.concat(parts, ignore_index=True)


def seed_matrix(data: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """(episodes, (seeds, episodes) returns) on the episodes every seed reached."""
    wide = data.pivot_table(index="seed", columns="episode", values="return").dropna(axis=1)
    return wide.columns.to_numpy(), wide.to_numpy()


def plot_learning_curves(curves: dict[tuple[str, int], pd.DataFrame],
                         selections: dict[int, pd.DataFrame], methods: list[str],
                         path: str | os.PathLike, window: int = 50, every: int = 10,
                         finals: list[str] | None = None, title: str | None = None,
                         per_seed: bool = False, settings: Bootstrap | None = None,
                         *, agents: tuple[str, ...], replicates=None) -> None:
    """Draw ``methods``' curves, a panel per agent of ``agents`` (``config.agents``);
    ``finals`` are methods shown only by their final return (the mean over seeds of the last
    10 % of training, a dashed line: BC's curve is per epoch). ``replicates(method, seeds)``:
    each run's expert replicate, which the bands' units (None: every
    run independent).

    Long because it draws the figure's panels in one place, panel by panel."""
    apply_style()
    settings = settings or Bootstrap(resamples=2000)
    data = smoothed({k: v for k, v in curves.items() if k[0] in methods}, window, every, agents)
    fig, axes = plt.subplots(1, len(agents), figsize=(6 * len(agents), 4.6), sharex=True)
    for k, (ax, agent) in enumerate(zip(axes, agents, strict=True)):
        col = f"return_{agent}"
        for method in methods:
            sub = data[(data.agent == agent) & (data.method == method)]
            if sub.empty:
                continue
            x, m = seed_matrix(sub)
            seeds = sorted(sub.seed.unique())  # the matrix's rows (pivot_table sorts them)
            groups = replicates(method, seeds) if replicates is not None else None
            mean, low, high = band(m, settings, groups)
            colour = method_colour(method)
            if per_seed:
                for row in m:
                    ax.plot(x, row, color=colour, lw=0.5, alpha=0.35)
            else:
                ax.fill_between(x, low, high, color=colour, alpha=0.2, lw=0)
            ax.plot(x, mean, color=colour, lw=1.8)
        for method in finals or []:
            values = [final_mean(c[col]) for (m, _), c in curves.items() if m == method]
            ax.axhline(np.mean(values), color=method_colour(method), ls="--", lw=1.2)
        for _, sel in sorted(selections.items()):
            for name, ls in (("optimal", "-"), ("suboptimal", ":")):
                value = sel[(sel.selection == name) & (sel.agent == agent)]
                ax.axhline(float(value.mean_return.iloc[0]), color=EXPERT_COLOUR, ls=ls, lw=0.9,
                           alpha=0.8)
        ax.set_title(f"({'abcdefghijklmnop'[k]}) {agent.replace('_', ' ')} AUV")
        ax.set_xlabel("training episode")
        ax.set_ylabel(f"return per episode (trailing mean of {window})")
        ax.set_ylim(*Y_LIMITS)
    n_rep = len(selections)
    handles = [plt.Line2D([], [], color=method_colour(m), lw=2, label=method_label(m))
               for m in methods]
    handles += [plt.Line2D([], [], color=method_colour(m), ls="--",
                           label=f"{method_label(m)} (final return)") for m in finals or []]
    handles += [plt.Line2D([], [], color=EXPERT_COLOUR, ls="-",
                           label=f"expert, optimal ({n_rep} replicate{'s' * (n_rep > 1)})"),
                plt.Line2D([], [], color=EXPERT_COLOUR, ls=":", label="expert, sub-optimal")]
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 4), frameon=False,
               bbox_to_anchor=(0.5, -0.1))
    seeds = sorted({s for (m, s) in curves if m in methods})
    what = "thin lines: each seed" if per_seed else (
        "band: 95 % CI, over expert replicates for MAGAIL, over seeds for "
        "IPPO" if replicates is not None and n_rep > 1 else
        "band: 95 % CI over seeds" + (", given the one expert replicate" if n_rep == 1 else ""))
    fig.suptitle(title or "Evaluation-reward return during training", y=1.04)
    fig.text(0.5, 0.975, f"mean of {len(seeds)} seeds ({what})", ha="center", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
