"""What a sweep measures of each run of an arm under its impedance controller (one row of its
table): the task point's path error, the force it met while pressing, contacts made, the
valves' saturation, and the design rule's verdict at the pressing plateau, named with their
units; NaN where a run has nothing to say. The force is the wrist sensor's, or on a machine
without one the pressures' estimate (:meth:`~hydromj.sim.arm_run.ArmRun.felt_wrench_trace`)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hydromj.sim.arm_run import ArmRun, pose_trace
from hydromj.sim.recorder import Result

CONTACT_N = 1.0
"""A force from outside above this [N] counts as contact."""
RIPPLE_SHARE = 0.01
"""A pressing force whose standard deviation exceeds this share of its mean (and 0.1 N)
over the plateau's last third counts as oscillating."""

ARM_METRICS = {
    "max_path_error_m": "largest |x - x_I| or |z - z_I| of the task point [m]",
    "pressing_force_n": "mean |F| from outside over the asked force's plateau, last third [N]",
    "pressing_ripple_n": "the standard deviation of |F| there [N]",
    "oscillating": "the pressing force ripples more than 1 % of itself (and 0.1 N)",
    "contact_onsets": "times the force from outside rose past 1 N",
    "peak_force_n": "largest |F| from outside [N]",
    "saturated_fraction": "share of ticks where some valve ran at its rated current [1]",
    "rule": "the design rule at the plateau: smooth, oscillatory, unstable, none (no settled "
    "contact found) or empty (no plateau)",
    "rule_smooth": "the rule calls the contact smooth (1) or not (0)",
    "rule_stable": "the rule calls the contact stable (1) or not (0)",
    "rule_frequency_hz": "the rule's least damped mode [Hz]",
    "rule_damping_ratio": "its damping ratio [1]",
    "diverged": "the run stopped: a non-finite state, a failed step, a pressure past proof",
    "error": "why the run stopped early (empty when it completed)",
}
"""Each metric's name and meaning (the columns of an arm sweep's table)."""


def arm_metrics(run: ArmRun, result: Result) -> dict[str, Any]:
    """The metrics of one finished (or failed) run; the rule's fields are left for
    :func:`rule_metrics`."""
    row: dict[str, Any] = dict.fromkeys(ARM_METRICS, math.nan)
    row["error"] = result.error or ""
    row["diverged"] = bool(result.error)
    row["rule"] = ""
    row["oscillating"] = None  # judged only at a pressing plateau
    if not result.traces or len(result.traces["time_s"]) == 0:
        return row
    t = result["time_s"]
    path = [np.abs(result[pose_trace(a)] - result[pose_trace(a, "impedance")]).max() for a in "xz"]
    force = np.hypot(result[run.felt_wrench_trace("x")], result[run.felt_wrench_trace("z")])
    touching = force > CONTACT_N
    saturated = [
        np.abs(result[f"valve/{b.member.name}/current_a"]) >= b.valve.rated_current_a * (1 - 1e-12)
        for b in run.plant.spec.branches
    ]
    row |= {
        "max_path_error_m": float(max(path)),
        "contact_onsets": int(np.count_nonzero(touching[1:] & ~touching[:-1]) + touching[0]),
        "peak_force_n": float(force.max()),
        "saturated_fraction": float(np.any(saturated, axis=0).mean()),
    }
    plateau = run.pressing_plateau()
    if plateau is not None:
        start, end = plateau
        window = force[(t >= end - (end - start) / 3) & (t < end)]
        if len(window):
            ripple = float(window.std())
            row["pressing_force_n"] = float(window.mean())
            row["pressing_ripple_n"] = ripple
            row["oscillating"] = bool(ripple > max(RIPPLE_SHARE * window.mean(), 0.1))
    return row
