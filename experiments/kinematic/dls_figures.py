"""Figures of the DLS comparison in the style of thesis Fig. 4.6-4.12 (headless)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from experiments.kinematic.dls_protocol import ClikLog
from experiments.plotting import new_figure, save


def run_figure(log: ClikLog, path: Path, *, title: str, max_norm: float, max_abs: np.ndarray) -> Path:
    """(a) joint velocities, (b) their norm against ||qdot||_max, (c) lambda, (d) error norm."""
    fig, axes = new_figure(4, 1, size=(8.0, 9.0))
    (a,), (b,), (c,), (d,) = axes
    for j in range(log.qdot.shape[1]):
        a.plot(log.t, log.qdot[:, j], lw=0.9, label=f"q{j + 1}")
    a.set_ylabel("qdot [rad/s]")
    a.legend(ncol=7, fontsize=7, loc="upper right")
    a.set_title(title)
    b.plot(log.t, log.qdot_norm, label="||qdot||")
    b.axhline(max_norm, color="k", ls="--", lw=0.8, label="||qdot||_max")
    b.plot(
        log.t,
        np.max(np.abs(log.qdot) / max_abs, axis=1) * max_norm,
        lw=0.8,
        alpha=0.7,
        label="max_j |qdot_j|/limit_j x ||qdot||_max",
    )
    b.set_ylabel("norm [rad/s]")
    b.legend(fontsize=7, loc="upper right")
    c.plot(log.t, log.damping)
    c.set_ylabel("lambda")
    d.plot(log.t, log.error_norm * 1e3)
    d.set_ylabel("||x_d - x|| [mm]")
    d.set_xlabel("t [s]")
    return save(fig, path)


def independence_figure(
    runs: dict[str, tuple[ClikLog, ClikLog]], path: Path, *, max_norm: float, labels: tuple[str, str]
) -> Path:
    """Metric IV, as Fig. 4.11: per strategy, ||qdot|| and lambda on the two targets."""
    fig, axes = new_figure(len(runs), 2, size=(10.0, 2.0 + 1.8 * len(runs)))
    for row, (name, pair) in enumerate(runs.items()):
        for log, label in zip(pair, labels):
            axes[row, 0].plot(log.t, log.qdot_norm, label=label)
            axes[row, 1].plot(log.t, log.damping, label=label)
        axes[row, 0].axhline(max_norm, color="k", ls="--", lw=0.8)
        axes[row, 0].set_ylabel(f"{name}\n||qdot|| [rad/s]", fontsize=8)
        axes[row, 1].set_ylabel("lambda")
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title(f"trajectory independence, ||qdot||_max = {max_norm:g} rad/s")
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    return save(fig, path)
