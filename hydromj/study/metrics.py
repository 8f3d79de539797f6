"""What a sweep measures of each run (one row of its table), and the design rules' verdicts
at the same point. Every metric is named with its unit; NaN (or None) where it does not
apply (no contact, a failed run)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from hydromj.control.design import design_contact, settled_contact_torque
from hydromj.design.settled import judge_settled
from hydromj.errors import HydromjError
from hydromj.paper.metrics import contact
from hydromj.sim.recorder import Result

if TYPE_CHECKING:  # the spec imports the simulation: no import at run time
    from hydromj.spec import RunSpec

SETTLED_S = 1.0
"""The settled part of a run: its last second (its last third, if shorter than 3 s)."""

METRICS = {
    "contact_losses": "times the tip left the environment after first touching it [1]",
    "oscillating": "settled ripple over 1 % of the settled torque, or contact lost there",
    "ripple_nm": "half the peak-to-peak of the torque on the environment about its trend "
    "(a straight line fitted), settled part [N·m]",
    "ripple_frequency_hz": "strongest frequency of that torque, settled part [Hz]",
    "saturated_fraction": "share of ticks whose unsaturated current passed the limit [1]",
    "peak_torque_nm": "largest torque on the environment, -τ_e [N·m]",
    "settled_torque_nm": "mean torque on the environment, settled part [N·m]",
    "settled_torque_error": "(settled - eq. 19's analytic settled torque) / analytic [1]",
    "max_tracking_error_rad": "largest |θ − θ_I| (θ_d for the PD servo) [rad]",
    "settled_tracking_error_rad": "mean |θ − θ_I| over the settled part [rad]",
    "diverged": "the run stopped on a non-finite or non-physical state (or past proof pressure)",
    "error": "why the run stopped early (empty when it completed)",
    "eq18_holds": "eq. 18: the desired impedance meets the contact without overshoot",
    "full_loop_state": "the full-loop rule's verdict: smooth, quiet (held still by the play "
    "and friction), oscillatory, unstable or infeasible (the plant cannot hold the point at "
    "rest)",
    "full_loop_settles": "the rule's contact comes to rest: smooth or quiet",
    "full_loop_reason": "why a point is infeasible, or why it was not judged (empty otherwise)",
    "full_loop_stable": "the linearised full loop's poles all inside the unit circle",
    "full_loop_spectral_radius": "the largest |z| of its poles at the tick [1]",
    "full_loop_smooth": "stable, every oscillatory mode damped at least 0.1",
    "full_loop_damping_ratio": "damping of the full loop's least damped mode [1]",
    "full_loop_frequency_hz": "frequency of that mode [Hz]",
    "full_loop_settling_time_s": "time to 2 % on the linearised loop's slowest pole [s]",
    "full_loop_kicked_rad_s": "the largest kick of the settled contact's link speed [rad/s]",
    "full_loop_rings_from_rad_s": "the least kick after which it rang (NaN: none) [rad/s]",
    "full_loop_ripple_nm": "the kicked contact's torque ripple, its last second [N·m]",
    "full_loop_ripple_current_a": "the valve current's ripple there [A]",
    "full_loop_ripple_frequency_hz": "the kicked contact's strongest frequency [Hz]",
    "full_loop_friction_margin": "a quiet contact's least share of the joints' friction [1]",
}
"""Each metric's name and meaning (the columns of ``results.parquet`` after the swept
fields and the run's key)."""


def _settled(result: Result) -> slice:
    ticks = len(result["time_s"])
    duration = result["time_s"][-1] - result["time_s"][0] if ticks > 1 else 0.0
    window = min(SETTLED_S, duration / 3.0)
    rate = (ticks - 1) / duration if duration > 0 else 1.0
    return slice(max(0, ticks - max(1, round(window * rate))), ticks)


def trace_metrics(result: Result, reference: str, current_limit_a: float) -> dict[str, Any]:
    """The metrics measured on the traces alone (contact losses and peak as
    :func:`hydromj.paper.metrics.contact` counts them)."""
    if result.ticks == 0 or not result.traces:
        return {k: math.nan for k in METRICS if k not in ("diverged", "error")} | {
            "contact_losses": 0,
            "oscillating": None,
        }
    touch = contact(result)
    settled = _settled(result)
    error = np.abs(np.asarray(result["theta_rad"]) - np.asarray(result[reference]))
    name = "current_unsaturated_a" if "current_unsaturated_a" in result else "current_a"
    row: dict[str, Any] = {
        "contact_losses": touch["bounces"],
        "oscillating": None,
        "ripple_nm": math.nan,
        "ripple_frequency_hz": 0.0,
        "saturated_fraction": float(np.mean(np.abs(result[name]) > current_limit_a)),
        "peak_torque_nm": touch["peak_torque_nm"],
        "settled_torque_nm": math.nan,
        "max_tracking_error_rad": float(error.max()),
        "settled_tracking_error_rad": float(error[settled].mean()),
    }
    if touch["first_contact_s"] is None:
        return row
    period = float(np.median(np.diff(result["time_s"]))) if result.ticks > 1 else 1.0
    judged = judge_settled(-np.asarray(result["contact_torque_nm"])[settled], period)
    row |= {
        "oscillating": judged.oscillating,
        "ripple_nm": judged.ripple_nm,
        "ripple_frequency_hz": judged.frequency_hz,
        "settled_torque_nm": judged.mean_nm,
    }
    return row


def run_metrics(spec: RunSpec, result: Result) -> dict[str, Any]:
    """One row: the trace metrics, the analytic settled torque's error, and eq. 18's and
    the full-loop rule's verdicts at this point (impedance controller in contact)."""
    impedance = spec.controller == "impedance"
    reference = "theta_imp_rad" if impedance else "theta_des_rad"
    limit = spec.feedback.current_limit_a if impedance else spec.pd.current_limit_a
    row = trace_metrics(result, reference, limit)
    row["diverged"] = bool(result.error is not None and "diverged" in result.error)
    row["error"] = result.error or ""
    row |= {
        "settled_torque_error": math.nan,
        "eq18_holds": None,
        "full_loop_state": "",
        "full_loop_settles": None,
        "full_loop_reason": "",
        "full_loop_stable": None,
        "full_loop_spectral_radius": math.nan,
        "full_loop_smooth": None,
        "full_loop_damping_ratio": math.nan,
        "full_loop_frequency_hz": math.nan,
        "full_loop_settling_time_s": math.nan,
        "full_loop_kicked_rad_s": math.nan,
        "full_loop_rings_from_rad_s": math.nan,
        "full_loop_ripple_nm": math.nan,
        "full_loop_ripple_current_a": math.nan,
        "full_loop_ripple_frequency_hz": math.nan,
        "full_loop_friction_margin": math.nan,
    }
    env = spec.environment
    if not impedance or env is None or env.face_body is None:
        return row
    stiffness = env.stiffness_felt_nm_rad()
    end = spec.run.duration_s
    analytic = settled_contact_torque(
        spec.impedance,
        stiffness,
        env.contact_angle_rad,
        spec.trajectory(end).angle_rad,
        spec.desired_torque(end).torque_nm,
    )
    if analytic > 0 and math.isfinite(row["settled_torque_nm"]):
        row["settled_torque_error"] = (row["settled_torque_nm"] - analytic) / analytic
    row["eq18_holds"] = bool(design_contact(spec.impedance, stiffness, stiffness).non_oscillatory)
    from hydromj.design.judge import full_loop_verdict

    try:  # a point with no contact is a verdict too (infeasible, its reason)
        verdict = full_loop_verdict(spec)
    except HydromjError as exc:  # said in the row, never dropped without a word
        return row | {"full_loop_reason": f"not judged: {exc}"}
    return row | {
        "full_loop_state": verdict.state,
        "full_loop_settles": verdict.settles,
        "full_loop_reason": verdict.infeasible or verdict.kick_error,
        "full_loop_stable": verdict.stable,
        "full_loop_spectral_radius": verdict.spectral_radius,
        "full_loop_smooth": verdict.smooth,
        "full_loop_damping_ratio": verdict.damping_ratio,
        "full_loop_frequency_hz": verdict.frequency_hz,
        "full_loop_settling_time_s": verdict.settling_time_s,
        "full_loop_kicked_rad_s": verdict.kicked_rad_s,
        "full_loop_rings_from_rad_s": verdict.rings_from_rad_s,
        "full_loop_ripple_nm": verdict.ripple_nm,
        "full_loop_ripple_current_a": verdict.ripple_current_a,
        "full_loop_ripple_frequency_hz": verdict.ripple_frequency_hz,
        "full_loop_friction_margin": verdict.friction_margin,
    }
