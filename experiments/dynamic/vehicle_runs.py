"""Shared pieces of the ch. 3 experiments: error metrics, comparison sentences, figures."""

from __future__ import annotations

import numpy as np

from taskqp.control import ClosedLoopLog
from taskqp.tools.registry import Option

#: the sea current of §3.3.1 and §3.4.1 [m/s], inertial NED
THESIS_CURRENT = (0.2, 0.2, 0.0)
BACKEND_OPTION = Option(
    "backend", str, "compiled", "compiled (C, cached) | vm (CasADi virtual machine) | numpy"
)
TIME_SCALE_OPTION = Option(
    "time_scale",
    float,
    1.0,
    "multiplies every phase duration (1.0 = the embedded defaults that reproduce the thesis' "
    "scenario; e.g. 0.05 for a smoke run)",
)


def error_norms(traj: ClosedLoopLog) -> tuple[np.ndarray, np.ndarray]:
    """||e_position|| [m] and ||eps~|| (quaternion error, ~ half the angle [rad]) per step."""
    return np.linalg.norm(traj.error[:, :3], axis=1), np.linalg.norm(traj.error[:, 3:], axis=1)


def error_metrics(traj: ClosedLoopLog) -> dict:
    """RMS and peak of the position and orientation error norms of a run."""
    p, o = error_norms(traj)
    return {
        "position_rms_m": float(np.sqrt(np.mean(p**2))),
        "position_max_m": float(p.max()),
        "position_final_m": float(p[-1]),
        "orientation_rms": float(np.sqrt(np.mean(o**2))),
        "orientation_max": float(o.max()),
    }


def better(metric: str, values: dict[str, float], unit: str = "", floor: float = 0.0) -> str:
    """One line: which run has the lower ``metric`` and by how much (ratio and difference);
    a tie when both are at or below ``floor`` (numerically zero)."""
    ranked = sorted(values.items(), key=lambda item: item[1])
    (best, low), (second, high) = ranked[0], ranked[1]
    if high <= floor:
        return f"{metric}: {best} and {second} tie (both <= {floor:g}{unit}: zero error)"
    ratio = "inf" if low <= 0.0 else f"{high / low:.3g}x"
    lower = 100 * (1 - low / high)
    return (
        f"{metric}: {best} better than {second} ({low:.4g} vs {high:.4g}{unit}; {ratio}, {lower:.1f}% lower)"
    )


def parameter_dict(names, theta: np.ndarray) -> dict[str, float]:
    return {name: float(value) for name, value in zip(names, theta)}


def plot_error_norms(ax_position, ax_orientation, runs: dict[str, ClosedLoopLog], title: str) -> None:
    for label, traj in runs.items():
        p, o = error_norms(traj)
        ax_position.plot(traj.t[1:], p, label=label)
        ax_orientation.plot(traj.t[1:], o, label=label)
    ax_position.set_ylabel("||position error|| [m]")
    ax_orientation.set_ylabel("||quaternion error||")
    ax_orientation.set_xlabel("t [s]")
    ax_position.set_title(title)
    ax_position.legend()


def plot_parameters(ax, traj: ClosedLoopLog, names, indices, title: str) -> None:
    for i in indices:
        ax.plot(traj.t, traj.law_state[:, i], label=names[i])
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.legend(ncol=3, fontsize="small")


def plot_path(
    ax,
    runs: dict[str, ClosedLoopLog],
    reference_xy: np.ndarray,
    reference_label: str,
    reference_style: str,
    title: str,
) -> None:
    """Top view, north up: x (North) against y (East) of each run beside the reference points."""
    ax.plot(reference_xy[:, 1], reference_xy[:, 0], reference_style, label=reference_label)
    for label, traj in runs.items():
        ax.plot(traj.position[:, 1], traj.position[:, 0], label=label)
    ax.set_xlabel("y (East) [m]")
    ax.set_ylabel("x (North) [m]")
    ax.set_title(title)
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize="small")
