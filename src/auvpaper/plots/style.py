"""Shared figure style and atomic saving."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from auvpaper.io import atomic_path  # noqa: E402

LEADER_COLOUR = "#1f4e9c"
FOLLOWER_COLOUR = "#d1495b"
OBSTACLE_COLOUR = "#555555"
EXPERT_COLOUR = "#c0392b"

# The one label and colour of each method in every figure and table (config ``methods`` keys;
# "expert" is the selected expert pair). A method not listed is drawn under its own name.
METHOD_STYLES = {
    "magail_optimal": ("MAGAIL, optimal demos", "#1f77b4"),
    "magail_suboptimal": ("MAGAIL, sub-optimal demos", "#2ca02c"),
    "magail_uniform": ("MAGAIL, optimal demos, uniform sampling", "#9467bd"),
    "ippo": ("IPPO", "#ff7f0e"),
    "ippo_tuned": ("IPPO, experts' PPO settings", "#8c564b"),
    "bc": ("BC", "#7f7f7f"),
    "mappo": ("MAPPO", "#bcbd22"),  # beyond the paper's methods (methods/more_methods.yaml)
    "magail_bc_init": ("MAGAIL, optimal demos, from BC", "#17becf"),
    "expert": ("expert", EXPERT_COLOUR),
}
_SPARE_COLOURS = ("#17becf", "#bcbd22", "#e377c2", "#393b79", "#637939")


def method_label(method: str) -> str:
    return METHOD_STYLES.get(method, (method, None))[0]


def method_colour(method: str) -> str:
    """The method's colour; unlisted methods get a spare colour fixed by their name."""
    if method in METHOD_STYLES:
        return METHOD_STYLES[method][1]
    return _SPARE_COLOURS[sum(map(ord, method)) % len(_SPARE_COLOURS)]


def apply_style() -> None:
    """seaborn's paper theme; seaborn (and the scipy.stats it loads, ~0.6 s of CPU) is imported
    here, by the jobs that draw, not by the table jobs that take the methods' labels."""
    import seaborn as sns

    sns.set_theme(context="paper", style="whitegrid", font_scale=1.1)
    plt.rcParams.update({"figure.dpi": 110, "savefig.dpi": 150, "svg.hashsalt": "auvpaper"})


def save_figure(fig: plt.Figure, path: str | os.PathLike) -> Path:
    """Save atomically (PNG, PDF or SVG by suffix) with fixed metadata, then close the figure."""
    target = Path(path)
    metadata = {"Creator": "auvpaper"} if target.suffix in (".png", ".svg") else {
        "Creator": "auvpaper", "CreationDate": None}
    with atomic_path(target) as tmp:
        fig.savefig(tmp, bbox_inches="tight", metadata=metadata)
    plt.close(fig)
    return target
