"""``taskqp run dls-comparison``: the DLS strategies of thesis §4.2 on its protocol, Table 4.1.

Kinova Jaco2 7-DOF with the curved wrist of the thesis' arm (robots.arms.jaco2_7dof_curved),
fixed base; end-effector position CLIK, K = I, straight lines with a trapezoidal velocity
profile, Tf = 10 s, Ts = 0.01 s, ||qdot||_max = 0.6283 rad/s (the protocol of
experiments.kinematic.dls_protocol). The thesis gives neither start configuration nor targets beyond
x_d1, x_d2; these are:

- Case 1 (boundary singularity): from CASE1_Q0 to x_d1 = [2.5, 0, 0.4] m, 1.6 m outside the
  workspace: the arm stretches and stays stretched with a large error.
- Case 2 (internal singularity): from CASE2_Q0 (elbow bent, hand folded back 120° by the two
  60° wrist joints in the arm's plane) radially out to CASE2_TARGET_RADIUS from the shoulder,
  inside the 0.91 m reach. The arm first extends in its plane until shoulder, elbow and end
  effector line up (t ~ 4.8 s, 0.72 m from the shoulder, s_min < 0.01): a singularity inside
  the workspace; past it the target is reached by unfolding the wrist.
- IV: the same parameters with ||qdot||_max = 1 rad/s from CASE1_Q0 to x_d1 and to
  x_d2 = [0, 0, 1.5] m (thesis Fig. 4.11).

The metrics (experiments.kinematic.dls_metrics) turn each run into Yes/No; the summary holds the measured
table, the thesis' Table 4.1 beside it and the cells that differ.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import robots
from experiments.kinematic import dls_figures
from experiments.kinematic.dls_metrics import evaluate, excess_error, reach_radius, rms, yes_no
from experiments.kinematic.dls_protocol import BLEND_FRACTION, ClikLog, TrapezoidalLine, run_clik
from taskqp.errors import TaskqpError
from taskqp.solvers.damping.strategies import make_damping
from taskqp.tools.registry import Experiment, Option, RunContext

X_D1 = np.array([2.5, 0.0, 0.4])
X_D2 = np.array([0.0, 0.0, 1.5])
CASE1_Q0 = np.array([0.0, 0.5, 0.0, 1.5, 0.0, 0.0, 0.0])
CASE2_Q0 = np.array([0.0, 0.4, 0.0, -2.0, np.pi / 2, np.pi, 0.0])
#: Case 2 target: on the ray from the shoulder through the start, this far from the shoulder [m].
CASE2_TARGET_RADIUS = 0.85
#: ||qdot||_max [rad/s] of the trajectory-independence runs (thesis Fig. 4.11).
IV_MAX_NORM = 1.0
#: The strategy whose runs are metric II's reference (the sample-by-sample trust-region optimum).
REFERENCE = "deo-walker"

#: Strategy (registry name) -> (label, parameters): the thesis' where it gives them
#: (iterative Baerlocher: 40 iterations, gain 1e-2; Sugihara: w_N = 1e-2), else the defaults.
STRATEGIES: dict[str, tuple[str, dict]] = {
    "none": ("Pseudo-inverse", {}),
    "maciejewski": ("Maciejewski", {}),
    "deo-walker": ("Deo and Walker", {}),
    "caccavale": ("Caccavale", {}),
    "baerlocher": ("Baerlocher", {}),
    "iterative-baerlocher": ("Iter. Baerlocher", {"gain": 1e-2, "iterations": 40}),
    "sugihara": ("Sugihara", {"bias": 1e-2}),
    "per-joint": ("Per-joint limits", {}),
}

#: Thesis Table 4.1: label -> case -> (I, II, III, IV); "-" where the thesis did not evaluate.
THESIS_TABLE_4_1: dict[str, dict[int, tuple[str, str, str, str]]] = {
    "Maciejewski": {1: ("No", "No", "No", "-"), 2: ("Yes", "No", "No", "-")},
    "Deo and Walker": {1: ("No", "Yes", "Yes", "-"), 2: ("Yes", "Yes", "Yes", "-")},
    "Baerlocher": {1: ("Yes", "No", "No", "-"), 2: ("Yes", "No", "No", "-")},
    "Iter. Baerlocher": {1: ("Yes", "Yes", "Yes", "No"), 2: ("Yes", "Yes", "Yes", "No")},
    "Sugihara": {1: ("Yes", "No", "No", "-"), 2: ("Yes", "No", "No", "-")},
}
METRICS = ("I", "II", "III", "IV")


def jaco2() -> robots.UVMS:
    return robots.UVMS.fixed_base(robots.arms.jaco2_7dof_curved())


def selected(option: str) -> list[str]:
    """The strategies named in the comma-separated ``option`` ('all' for every one)."""
    if option.strip() == "all":
        return list(STRATEGIES)
    names = [name.strip() for name in option.split(",") if name.strip()]
    unknown = [name for name in names if name not in STRATEGIES]
    if unknown or not names:
        raise TaskqpError(
            f"--strategies: unknown {unknown or option!r}; choose from all, {', '.join(STRATEGIES)}"
        )
    return names


@dataclass(frozen=True)
class Scenario:
    """One run's setting: start joints, target [m], the norm bound handed to the strategy."""

    q0: np.ndarray
    target: np.ndarray
    max_norm: float

    def as_dict(self) -> dict:
        return {"q0": self.q0, "target": self.target, "max_norm": self.max_norm}


def scenarios(robot: robots.UVMS, centre: np.ndarray, max_norm: float) -> dict[str, Scenario]:
    """Cases 1 and 2 and the two runs of metric IV."""
    x0 = robot.frame_pose(robot.state(q=CASE2_Q0))[0]
    ray = (x0 - centre) / np.linalg.norm(x0 - centre)
    return {
        "case1": Scenario(CASE1_Q0, X_D1, max_norm),
        "case2": Scenario(CASE2_Q0, centre + CASE2_TARGET_RADIUS * ray, max_norm),
        "iv_x_d1": Scenario(CASE1_Q0, X_D1, IV_MAX_NORM),
        "iv_x_d2": Scenario(CASE1_Q0, X_D2, IV_MAX_NORM),
    }


def table_rows(metrics: dict[str, dict], independence: dict[str, bool]) -> list[dict]:
    """The measured table: one row per strategy and case, with IV in both rows."""
    rows = []
    for name, per_case in metrics.items():
        for case, run in per_case.items():
            row = {"algorithm": STRATEGIES[name][0], "strategy": name, "case": case}
            row.update({metric: run[metric] for metric in METRICS[:3]})
            row["IV"] = yes_no(independence[name])
            rows.append(row)
    return rows


def thesis_rows() -> list[dict]:
    return [
        {"algorithm": label, "case": case, **dict(zip(METRICS, values))}
        for label, per_case in THESIS_TABLE_4_1.items()
        for case, values in per_case.items()
    ]


def differences(rows: list[dict]) -> list[dict]:
    """The measured cells that disagree with Table 4.1 (cells the thesis marks '-' skipped)."""
    cells = []
    for row in rows:
        thesis = THESIS_TABLE_4_1.get(row["algorithm"], {}).get(row["case"])
        if thesis is None:
            continue
        for metric, expected in zip(METRICS, thesis):
            if expected != "-" and row[metric] != expected:
                cells.append(
                    {
                        "algorithm": row["algorithm"],
                        "case": row["case"],
                        "metric": metric,
                        "measured": row[metric],
                        "thesis": expected,
                    }
                )
    return cells


def table_text(rows: list[dict]) -> str:
    """Measured | thesis, one line per row, as in Table 4.1."""
    lines = [f"{'algorithm':<18} case  I    II   III  IV   | thesis: I    II   III  IV"]
    for row in rows:
        thesis = THESIS_TABLE_4_1.get(row["algorithm"], {}).get(row["case"])
        measured = "".join(f"{row[m]:<5}" for m in METRICS)
        expected = "".join(f"{v:<5}" for v in thesis) if thesis else "(not in Table 4.1)"
        lines.append(f"{row['algorithm']:<18} {row['case']:<5} {measured}|         {expected}")
    return "\n".join(lines)


def _run(robot: robots.UVMS, scenario: Scenario, name: str, options: dict) -> ClikLog:
    line = TrapezoidalLine(
        robot.frame_pose(robot.state(q=scenario.q0))[0], scenario.target, options["duration"]
    )
    strategy = make_damping(name, **STRATEGIES[name][1])
    return run_clik(
        robot,
        scenario.q0,
        line,
        strategy,
        dt=options["dt"],
        duration=options["duration"],
        gain=options["gain"],
        max_norm=scenario.max_norm,
        max_abs=robot.arm.velocity_limits,
    )


def run(ctx: RunContext) -> dict:
    opts = ctx.options
    names = selected(opts["strategies"])
    robot = jaco2()
    centre = robot.frame_pose(robot.state(q=np.zeros(robot.nv)), "joint2")[0].copy()
    reach = reach_radius(robot, centre)
    limits = robot.arm.velocity_limits
    settings = scenarios(robot, centre, opts["max_norm"])
    total = (len(names) + 1) * len(settings)
    references = {key: _run(robot, scenario, REFERENCE, opts) for key, scenario in settings.items()}
    reference_rms = {key: rms(excess_error(log, centre, reach)) for key, log in references.items()}
    ctx.progress(len(settings), total, "dls-comparison")
    metrics: dict[str, dict] = {}
    independence: dict[str, bool] = {}
    independence_logs: dict[str, tuple[ClikLog, ClikLog]] = {}
    figures = []
    for index, name in enumerate(names, start=1):
        label = STRATEGIES[name][0]
        logs = {
            key: references[key] if name == REFERENCE else _run(robot, s, name, opts)
            for key, s in settings.items()
        }
        measured = {
            key: evaluate(
                log,
                max_norm=settings[key].max_norm,
                max_abs=limits,
                per_joint=name == "per-joint",
                centre=centre,
                reach=reach,
                reference_excess_rms=reference_rms[key],
            )
            for key, log in logs.items()
        }
        metrics[name] = {key: m.as_dict() for key, m in measured.items()}
        independence[name] = all(
            measured[key].chattering_free and measured[key].saturates_exactly
            for key in ("iv_x_d1", "iv_x_d2")
        )
        independence_logs[label] = (logs["iv_x_d1"], logs["iv_x_d2"])
        if opts["figures"]:
            for case in (1, 2):
                path = ctx.out_dir / f"{name}-case{case}.png"
                dls_figures.run_figure(
                    logs[f"case{case}"],
                    path,
                    title=f"{label}, case {case}",
                    max_norm=opts["max_norm"],
                    max_abs=limits,
                )
                figures.append(path.name)
        ctx.progress((index + 1) * len(settings), total, "dls-comparison")
    if opts["figures"]:
        path = ctx.out_dir / "independence.png"
        dls_figures.independence_figure(
            independence_logs, path, max_norm=IV_MAX_NORM, labels=("x_d1", "x_d2")
        )
        figures.append(path.name)

    rows = table_rows(
        {name: {case: metrics[name][f"case{case}"] for case in (1, 2)} for name in names}, independence
    )
    return {
        "robot": {"arm": robot.arm.name, "reach_m": reach, "shoulder_m": centre, "velocity_limits": limits},
        "protocol": {
            "gain_K": opts["gain"],
            "Tf_s": opts["duration"],
            "Ts_s": opts["dt"],
            "blend_fraction": BLEND_FRACTION,
            "scenarios": {key: scenario.as_dict() for key, scenario in settings.items()},
            "reference": REFERENCE,
            "reference_excess_rms_m": reference_rms,
        },
        "parameters": {name: STRATEGIES[name][1] for name in names},
        "metrics": metrics,
        "table": rows,
        "thesis_table_4_1": thesis_rows(),
        "differences": differences(rows),
        "table_text": table_text(rows),
        "figures": figures,
    }


EXPERIMENT = Experiment(
    name="dls-comparison",
    description="Thesis §4.2: the damped-least-squares strategies on the Jaco2 CLIK protocol, Table 4.1 reproduced",
    run=run,
    options=(
        Option("duration", float, 10.0, "trajectory time Tf [s] (also the run's length)"),
        Option("dt", float, 0.01, "sampling time Ts [s]"),
        Option("gain", float, 1.0, "CLIK gain K (K = gain I)"),
        Option("max_norm", float, 0.6283, "||qdot||_max [rad/s] of cases 1 and 2"),
        Option("strategies", str, "all", "comma-separated strategies, or all"),
        Option("figures", bool, True, "write the figures"),
    ),
)
