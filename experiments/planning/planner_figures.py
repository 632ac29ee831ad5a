"""Figures of the planner experiments: distances with thresholds (Fig. 5.5-5.7), joints with
limits, the end-effector paths, planning times."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.patches import Circle

from experiments.plotting import new_figure, save
from taskqp.planning import RunResult

_THRESHOLDS = (
    ("lower_physical", "black", "-"),
    ("lower_safety", "tab:red", "--"),
    ("lower_activation", "tab:orange", ":"),
)


def _mark_handovers(ax, result: RunResult) -> None:
    for h in result.handovers:
        ax.axvline(h.t, color="tab:green" if h.kind == "replan" else "tab:gray", alpha=0.35, linewidth=0.8)


def _distance_panel(ax, result: RunResult, tasks: dict, title: str) -> None:
    log = result.log
    thresholds = None
    for label, task in tasks.items():
        ax.plot(log.t, log.values[task.name][:, 0], label=label)
        thresholds = task.thresholds
    if thresholds is not None:
        for key, color, style in _THRESHOLDS:
            ax.axhline(
                getattr(thresholds, key), color=color, linestyle=style, linewidth=1.0, label=key.split("_")[1]
            )
    _mark_handovers(ax, result)
    ax.set_title(title, fontsize=9)
    ax.set_ylabel("distance [m]")
    ax.legend(fontsize=7, ncol=3)


def obstacle_distances(
    result: RunResult, points: tuple[tuple[str, str], ...], path: Path, title: str
) -> Path:
    """One panel per watched point: its clearance from every obstacle, with the thresholds
    (Fig. 5.5 end-effector and wrist, Fig. 5.6a elbow); vertical lines mark hand-overs (green
    re-plans, grey optimisations)."""
    fig, axes = new_figure(len(points), 1, size=(8, 2.8 * len(points) + 0.5))
    for ax, (point, label) in zip(axes[:, 0], points):
        tasks = {name: task for (p, name), task in result.tasks.obstacle.items() if p == point}
        _distance_panel(ax, result, tasks, f"{label} distance from the obstacles")
    axes[-1, 0].set_xlabel("t [s]")
    axes[0, 0].figure.suptitle(title, fontsize=10)
    return save(fig, path)


def joints_and_self_hits(result: RunResult, path: Path) -> Path:
    """Joint positions with their limits (Fig. 5.6b) and the self-hit distances (Fig. 5.7)."""
    tasks, log = result.tasks, result.log
    fig, axes = new_figure(3, 1, size=(8, 8.5))
    for task in tasks.joints:
        line = axes[0, 0].plot(log.t, log.q[:, task.joint], label=f"q{task.joint + 1}")[0]
        th = task.thresholds
        for value in (th.lower_safety, th.upper_safety):
            axes[0, 0].axhline(value, color=line.get_color(), linestyle="--", linewidth=0.8)
        for value in (th.lower_physical, th.upper_physical):
            axes[0, 0].axhline(value, color=line.get_color(), linestyle="-", linewidth=0.6, alpha=0.6)
    axes[0, 0].set_ylabel("joint position [rad]")
    axes[0, 0].set_title("joint limits (dashed safety, solid mechanical)", fontsize=9)
    axes[0, 0].legend(fontsize=7, ncol=3)
    for ax, other, label in ((axes[1, 0], "joint2", "2nd"), (axes[2, 0], "joint3", "3rd")):
        group = {f"{a} - {b}": task for (a, b), task in tasks.self_hit.items() if b == other}
        _distance_panel(
            ax, result, group, f"self-hit: end-effector and wrist distances from the {label} joint"
        )
    axes[-1, 0].set_xlabel("t [s]")
    return save(fig, path)


def paths(result: RunResult, obstacles, path: Path) -> Path:
    """Top (x-y) and side (x-z) views: every trajectory run (initial first), the executed
    end-effector path, and the obstacles where they ended."""
    fig, axes = new_figure(1, 2, size=(11, 4.8), sharex=False)
    executed = result.log.values["ee_position"]
    for ax, (i, j, names) in zip(axes[0], ((0, 1, "xy"), (0, 2, "xz"))):
        for k, trajectory in enumerate(result.trajectories):
            ax.plot(
                trajectory.path[:, i],
                trajectory.path[:, j],
                color="tab:blue" if k == 0 else "tab:gray",
                linewidth=1.4 if k == 0 else 0.7,
                alpha=1.0 if k == 0 else 0.6,
                label="initial plan" if k == 0 else ("re-plans" if k == 1 else None),
            )
        ax.plot(executed[:, i], executed[:, j], color="tab:red", linewidth=1.2, label="executed")
        for obstacle in obstacles:
            size = getattr(obstacle, "radius", None)
            if size is None:
                size = float(np.max(obstacle.half_extents))
            ax.add_patch(_circle(obstacle.centre[[i, j]], size))
            ax.annotate(obstacle.name, obstacle.centre[[i, j]], fontsize=7)
        ax.set_xlabel(f"{names[0]} [m]")
        ax.set_ylabel(f"{names[1]} [m]")
        ax.set_aspect("equal", adjustable="datalim")
    axes[0, 0].legend(fontsize=7)
    return save(fig, path)


def _circle(centre, radius) -> Circle:
    return Circle(centre, radius, color="tab:brown", alpha=0.4)


def planning_times(times_s, path: Path, target_ms: float = 50.0) -> Path:
    """Histogram of global planning times (planning + smoothing + IK-check) with the target."""
    fig, axes = new_figure(1, 1, size=(7, 3.5))
    ms = np.asarray(times_s) * 1e3
    axes[0, 0].hist(ms, bins=min(30, max(5, len(ms) // 2)), color="tab:blue", alpha=0.8)
    axes[0, 0].axvline(np.median(ms), color="black", label=f"median {np.median(ms):.1f} ms")
    axes[0, 0].axvline(target_ms, color="tab:red", linestyle="--", label=f"target {target_ms:.0f} ms")
    axes[0, 0].set_xlabel("global planning time [ms]")
    axes[0, 0].set_ylabel("plans")
    axes[0, 0].legend(fontsize=8)
    return save(fig, path)
