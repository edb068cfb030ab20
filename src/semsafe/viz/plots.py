"""Plots of evaluation results (matplotlib, imported lazily, Agg backend)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display needed), imported on first use."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_violations(results: list[dict], path: str | Path) -> None:
    """Grouped bars: mean ± std violation rate [%] per (scene, held object) and mode."""
    plt = pyplot()

    modes = list(results[0]["results"])
    labels = [
        "\n".join(textwrap.wrap("{" + ", ".join(r["objects"]) + "}", 16)) + "\n" + r["held"] for r in results
    ]
    x = np.arange(len(results))
    width = 0.8 / len(modes)
    colors = {"none": "#b0b0b0", "geometric": "#e0a040", "semantic": "#3070c0"}
    fig, ax = plt.subplots(figsize=(max(8, 1.6 * len(results)), 4.8))
    for k, mode in enumerate(modes):
        d = [r["results"][mode].as_json() for r in results]
        mean = [100 * v["violation_rate_mean"] for v in d]
        std = [100 * v["violation_rate_std"] for v in d]
        ax.bar(
            x + (k - (len(modes) - 1) / 2) * width,
            mean,
            width,
            yerr=[np.minimum(std, mean), std],  # a rate is never below 0: the lower whisker stops there
            capsize=2,
            label=mode,
            color=colors.get(mode),
        )
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel("violating time steps [%] (mean, ±1 std)")
    ax.set_ylim(bottom=0)
    ax.set_title("Constraint violations under a careless operator")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
