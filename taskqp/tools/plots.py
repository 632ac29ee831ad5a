"""Figures of a simulation log: task values with their thresholds and activation shading (Fig. 4.21)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from taskqp.simulation import SimulationLog

_THRESHOLD_STYLE = {
    "physical": {"color": "black", "linestyle": "-", "linewidth": 1.2},
    "safety": {"color": "tab:red", "linestyle": "--", "linewidth": 1.0},
    "activation": {"color": "tab:orange", "linestyle": ":", "linewidth": 1.0},
}


def plot_set_based(
    log: SimulationLog, names: Sequence[str], path: str | Path, *, title: str = "", units: str = ""
) -> Path:
    """One panel per set-based task: its value, its thresholds, and shading where it was active (Fig. 4.21).

    Args:
        log: the simulation log.
        names: the set-based tasks to draw.
        path: the PNG file to write.
        title: the figure's title.
        units: the values' unit, for the axis labels.

    Returns:
        The written path.
    """
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 2.2 * len(names) + 0.6), sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], names):
        ax.plot(log.t, log.values[name][:, 0], color="tab:blue", label=name)
        labelled = set()
        for key, value in log.thresholds.get(name, {}).items():
            kind = key.split("_")[1]
            ax.axhline(value, label=None if kind in labelled else kind, **_THRESHOLD_STYLE[kind])
            labelled.add(kind)
        active = log.active.get(name)
        if active is not None and np.any(active):
            ax.fill_between(
                log.t,
                0,
                1,
                where=active != 0,
                transform=ax.get_xaxis_transform(),
                color="tab:green",
                alpha=0.15,
                label="active",
            )
        ax.set_ylabel(f"{name}{f' [{units}]' if units else ''}", fontsize=8)
        ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("t [s]")
    if title:
        axes[0, 0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
