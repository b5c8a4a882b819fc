"""Shared figure style and atomic saving."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import seaborn as sns  # noqa: E402

from auvpaper.io import atomic_path  # noqa: E402

LEADER_COLOUR = "#1f4e9c"
FOLLOWER_COLOUR = "#d1495b"
OBSTACLE_COLOUR = "#555555"


def apply_style() -> None:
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
