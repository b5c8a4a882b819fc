"""The verdict matrix as a figure: claims x studies, a verdict colour and hatch per cell (readable
in black and white too) with the claim's key estimate written in it."""

from __future__ import annotations

import os
import textwrap

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.patches import Patch, Rectangle

from auvpaper.plots.style import apply_style, save_figure

# verdict -> (face colour, hatch): distinct in colour and in grey
VERDICT_STYLE = {
    "supported": ("#4daf4a", ""),
    "not supported": ("#e41a1c", "///"),
    "inconclusive": ("#dddddd", ".."),
    "not applicable": ("#ffffff", "xx"),
    "": ("#ffffff", ""),
}


def plot_matrix(matrix: pd.DataFrame, studies: list[str], path: str | os.PathLike) -> None:
    apply_style()
    rows, cols = len(matrix), len(studies)
    fig, ax = plt.subplots(figsize=(2.3 * cols + 1.6, 0.62 * rows + 1.4))
    for i, (_, r) in enumerate(matrix.iterrows()):
        for j, study in enumerate(studies):
            colour, hatch = VERDICT_STYLE.get(r[f"{study}_verdict"], VERDICT_STYLE[""])
            ax.add_patch(Rectangle((j, i), 1, 1, facecolor=colour, hatch=hatch,
                                   edgecolor="white", linewidth=2, alpha=0.85))
            estimate = str(r[f"{study}_estimate"]).split(": ")[-1]
            ax.text(j + 0.5, i + 0.5, textwrap.fill(estimate, 22), ha="center", va="center",
                    fontsize=7, bbox={"facecolor": "white", "alpha": 0.8, "pad": 1,
                                      "edgecolor": "none"})
        ax.text(cols + 0.08, i + 0.5, "robust" if r.robust else "", va="center", fontsize=8,
                fontweight="bold")
    ax.set_xlim(0, cols + 0.7)
    ax.set_ylim(rows, 0)
    ax.set_xticks([j + 0.5 for j in range(cols)], studies, rotation=20, ha="right")
    ax.set_yticks([i + 0.5 for i in range(rows)], list(matrix.claim))
    ax.grid(False)
    for side in ("top", "right", "bottom", "left"):
        ax.spines[side].set_visible(False)
    handles = [Patch(facecolor=c, hatch=h, label=v, edgecolor="grey")
               for v, (c, h) in VERDICT_STYLE.items() if v]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.45, -0.12), ncol=3,
              frameon=False)
    ax.set_title("Claims in every study (colour: the verdict, over all of a claim's parts; "
                 "text: its first part, with its 95 % CI)")
    save_figure(fig, path)
