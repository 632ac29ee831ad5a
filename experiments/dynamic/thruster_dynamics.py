"""§3.3.1, "AUV simulations with Thruster Dynamics inclusion" (Fig. 3.15-3.18, Eq. 3.30-3.33, 3.46).

A small trapezoidal move along x, then station keeping, under the adaptive law (3.18) in four
conditions: ideal (static thrusters), real (Yoerger propeller dynamics with the degradation of
Eq. 3.25, no current), real with the current [0.2, 0.2, 0] m/s, and the latter with a 50%
overestimate of K_inf_hat (Fig. 3.18). K_eq = B K K_inf_hat^-1 B^+ (3.32) is evaluated at the
last sample, with K_i = T_i / v_i, beside the two matrices the thesis prints; its zero pattern is
checked against Eq. (3.46) for the BlueROV2 Heavy geometry and for the planar layout of Fig. 2.5.

Stand-ins: the thesis uses the open-frame vehicle of its ref. [17] and Yoerger's experimentally
determined thruster parameters, neither published there; here the BlueROV2 Heavy with a Yoerger
model sized to its T200 thrusters (``robots.t200``; k2 = -0.5 s/m illustrative). k1 of Eq. (3.25)
is 0.5015 (``robots.vehicle.robust.THESIS_K1``): the designer's K_inf_hat = C_t beta / alpha omits
k1, and the vertical thrusters see no axial inflow, so at steady state K_eq's heave/roll/pitch
diagonal is k1 exactly; the thesis prints 0.5015 there (with k1 = 1 it was 1, and F_z was not
distorted at all).
"""

from __future__ import annotations

import numpy as np

import robots
from experiments.dynamic.vehicle_runs import (
    BACKEND_OPTION,
    THESIS_CURRENT,
    TIME_SCALE_OPTION,
    better,
    error_metrics,
    parameter_dict,
    plot_error_norms,
)
from experiments.plotting import new_figure, save
from robots.actuation.thrusters import effective_gains, equivalent_gain_matrix
from robots.vehicle.robust import THESIS_K1
from taskqp.control import ClosedLoop
from taskqp.control.references import PoseSegment, pose_references
from taskqp.control.tuning import adaptive_law
from taskqp.tools.registry import Experiment, Option, RunContext

DT = 0.01
#: Eq. (3.46): True where K_eq has a structural zero for the thesis' 8-thruster allocation
ZERO_PATTERN_3_46 = np.array(
    [
        [0, 0, 1, 1, 1, 0],
        [0, 0, 1, 1, 1, 0],
        [1, 1, 0, 0, 0, 1],
        [1, 1, 0, 0, 0, 1],
        [1, 1, 0, 0, 0, 1],
        [0, 0, 1, 1, 1, 0],
    ],
    dtype=bool,
)
#: the two K_eq the thesis prints (last sample, real condition without / with current)
THESIS_K_EQ = {
    "real": [
        [-0.0755, 0, 0, 0, 0, 0],
        [0, -0.0755, 0, 0, 0, 0.0002],
        [0, 0, 0.5015, 0, 0, 0],
        [0, 0, 0, 0.5015, 0, 0],
        [0, 0, 0, 0, 0.5015, 0],
        [0, 0, 0, 0, 0, -0.0755],
    ],
    "real + current": [
        [0.4756, -0.0068, 0, 0, 0, 0.0269],
        [-0.0068, 0.4756, 0, 0, 0, -0.0269],
        [0, 0, 0.5015, 0, 0, 0],
        [0, 0, 0, 0.5015, 0, 0],
        [0, 0, 0, 0, 0.5015, 0],
        [0.0067, -0.0067, 0, 0, 0, 0.4756],
    ],
}


def k_eq_at_last_sample(loop: ClosedLoop, traj, current: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """K_eq of Eq. (3.32) at the last sample, K_i = T_i / v_i from the propeller state there,
    and the voltages v_i [V] of that sample."""
    act = loop.actuators
    x = traj.x[-2, : loop.n_plant]
    v, _ = act.command(traj.tau_c[-1])
    nu_r = loop.plant.relative_twist(x, current)
    gains = effective_gains(act.thruster, x[13:], v, act.axial_speeds(nu_r))
    return equivalent_gain_matrix(act.layout.tcm, gains, act.k_inf_hat, act.allocator.pseudo_inverse), v


def run(ctx: RunContext) -> dict:
    scale, backend = ctx.options["time_scale"], ctx.options["backend"]
    vehicle = robots.bluerov2_heavy()
    thruster = robots.t200(k1=THESIS_K1, k2=-0.5)
    law = adaptive_law(vehicle, bandwidth=1.0)
    names = law.parameter_names
    refs = pose_references(
        [
            PoseSegment(5.0 * scale),
            PoseSegment(10.0 * scale, position=(ctx.options["distance"], 0.0, 0.0)),
            PoseSegment(45.0 * scale),
        ],
        DT,
    )
    still, sea = np.zeros(3), np.array(THESIS_CURRENT)
    layout = robots.bluerov2_heavy_layout()
    conditions = {
        "ideal": (robots.IdealThrusters(layout, thruster.max_thrust), still),
        "real": (robots.ThrusterDynamics(layout, thruster), still),
        "real + current": (robots.ThrusterDynamics(layout, thruster), sea),
        "real + current, K_inf_hat x1.5": (
            robots.ThrusterDynamics(layout, thruster, k_inf_hat=1.5 * thruster.steady_state_gain),
            sea,
        ),
        "real + current, planar layout": (
            robots.ThrusterDynamics(robots.bluerov2_heavy_layout(horizontal_height=0.0), thruster),
            sea,
        ),
    }
    runs, k_eq, voltages = {}, {}, {}
    for i, (label, (actuators, current)) in enumerate(conditions.items()):
        loop = ClosedLoop(vehicle, law, actuators, DT)
        runs[label] = loop.simulate(loop.initial_state(), refs, current, backend=backend)
        if isinstance(actuators, robots.ThrusterDynamics):
            k_eq[label], voltages[label] = k_eq_at_last_sample(loop, runs[label], current)
        ctx.progress(i + 1, len(conditions), "thruster-dynamics")

    main = {k: runs[k] for k in ("ideal", "real", "real + current")}
    fig, axes = new_figure(3, 1, size=(8, 8))
    plot_error_norms(axes[0, 0], axes[1, 0], main, "Pose error norms (Fig. 3.15)")
    for label, traj in main.items():
        axes[2, 0].plot(traj.t[1:], np.linalg.norm(traj.tau_v[:, :3], axis=1), label=label)
    axes[2, 0].set_ylabel("||tau_v force|| [N] (Fig. 3.16)")
    axes[2, 0].legend()
    save(fig, ctx.out_dir / "errors_and_forces.png")
    fig, axes = new_figure(2, 1, size=(8, 6))
    for label, traj in main.items():
        for j, color in zip((3, 4, 5), ("C0", "C1", "C2")):
            axes[0, 0].plot(
                traj.t,
                traj.law_state[:, j],
                color=color,
                linestyle={"ideal": ":", "real": "--", "real + current": "-"}[label],
                label=f"{names[j]} {label}",
            )
    axes[0, 0].set_title("Linear parameters F [N] (Fig. 3.17)")
    axes[0, 0].legend(ncol=3, fontsize="x-small")
    for label, style in (("real + current", "-"), ("real + current, K_inf_hat x1.5", "--")):
        for j, color in zip((3, 4, 5), ("C0", "C1", "C2")):
            axes[1, 0].plot(
                runs[label].t,
                runs[label].law_state[:, j],
                color=color,
                linestyle=style,
                label=f"{names[j]} {label}",
            )
    axes[1, 0].set_title("Exact vs 50% overestimated K_inf_hat (Fig. 3.18)")
    axes[1, 0].legend(ncol=2, fontsize="x-small")
    save(fig, ctx.out_dir / "parameters.png")

    metrics = {label: error_metrics(traj) for label, traj in runs.items()}
    theta = {label: runs[label].law_state[-1] for label in runs}
    exact, over = theta["real + current"][3:6], theta["real + current, K_inf_hat x1.5"][3:6]
    ratio = [float(b / a) if abs(a) > 1e-9 else None for a, b in zip(exact, over)]
    last_quarter = {
        label: float(np.linalg.norm(traj.error[-traj.error.shape[0] // 4 :, :3], axis=1).max())
        for label, traj in runs.items()
    }
    pattern = {label: float(np.abs(K[ZERO_PATTERN_3_46]).max()) for label, K in k_eq.items()}
    return {
        "vehicle": repr(vehicle),
        "thruster": repr(thruster) + f"; K_inf = {thruster.steady_state_gain:.4g} N/V",
        "stand_in": (
            "The open-frame vehicle of the thesis' ref. [17] and Yoerger's measured thruster "
            "parameters are not published: BlueROV2 Heavy with a T200-sized Yoerger model stands in; "
            "k1, k2 of Eq. 3.25 are illustrative. K_eq values therefore differ from the thesis' "
            "printed ones; the structure is what compares."
        ),
        "backend": runs["ideal"].backend,
        "metrics": metrics,
        "better": [
            better("position RMS", {k: metrics[k]["position_rms_m"] for k in ("ideal", "real")}, " m"),
            better(
                "position RMS", {k: metrics[k]["position_rms_m"] for k in ("real", "real + current")}, " m"
            ),
            better(
                "position max", {k: metrics[k]["position_max_m"] for k in ("ideal", "real + current")}, " m"
            ),
        ],
        "final_error_m": {label: m["position_final_m"] for label, m in metrics.items()},
        "max_error_last_quarter_m": last_quarter,
        "steady_state_note": (
            "With the current the errors settle to zero. In still water ('real') the horizontal "
            "thrusters work around n = 0, where Yoerger's n|n| model has no linear damping (its time "
            "constant grows without bound), and the loop keeps hunting in a limit cycle of a few cm "
            "instead of settling: the thesis reports a null steady-state error there."
        ),
        "final_parameters": {label: parameter_dict(names, th) for label, th in theta.items()},
        "K_eq_last_sample": {label: K.round(4) for label, K in k_eq.items()},
        "K_eq_thesis": THESIS_K_EQ,
        "K_eq_diagonal_beside_thesis": {
            label: {"taskqp": np.diag(k_eq[label]).round(4), "thesis": np.diag(THESIS_K_EQ[label])}
            for label in THESIS_K_EQ
            if label in k_eq
        },
        "k1": THESIS_K1,
        "voltages_last_sample_V": {label: v.round(4) for label, v in voltages.items()},
        "K_eq_note": (
            "Without current the last sample's horizontal voltages are ~0 (station keeping in still "
            "water needs almost no horizontal thrust) and Yoerger's propellers are slowest near n = "
            "0, so K_i = T_i / v_i there is a ratio of small, unsettled numbers: diagonal terms far "
            "from 1, even negative, as the thesis' -0.0755. With the current the horizontal "
            "thrusters carry the drag and K_eq is near I, with off-diagonal (x, y) <-> yaw terms "
            "from the thrust degradation."
        ),
        "K_eq_zero_pattern_3_46": {
            "max_abs_where_3_46_has_zeros": pattern,
            "note": (
                "Eq. (3.46) holds exactly for the planar layout of Fig. 2.5; the BlueROV2 Heavy's "
                "horizontal thrusters sit 0.085 m below the origin, so they also produce roll/pitch "
                "moments and K_eq couples (x, y, yaw) with (roll, pitch)."
            ),
        },
        "K_inf_overestimate_50pct": {
            "F_ratio_overestimated_over_exact": ratio,
            "note": (
                "With K_inf_hat 1.5 K_inf the thrusters deliver 2/3 of tau_c at steady state (K_eq ~ "
                "0.67 I), so the identified forces grow by ~1.5 to compensate: the parameters lose their "
                "physical meaning (§3.3.1)."
            ),
        },
    }


EXPERIMENT = Experiment(
    name="thruster-dynamics",
    description=(
        "§3.3.1 with thruster dynamics: ideal / Yoerger / Yoerger + current, K_eq (3.32) vs the "
        "thesis, zero pattern (3.46), K_inf x1.5 (Fig. 3.15-3.18)"
    ),
    run=run,
    options=(
        TIME_SCALE_OPTION,
        Option("distance", float, 1.0, "length of the move along x [m]"),
        BACKEND_OPTION,
    ),
)
