"""Matplotlib set-up shared by the experiments: headless backend, one place for styles."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

DPI = 110


def new_figure(rows: int = 1, cols: int = 1, *, size=(8.0, 4.5), sharex: bool = True):
    fig, axes = plt.subplots(rows, cols, figsize=size, sharex=sharex, squeeze=False)
    return fig, axes


def save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path
