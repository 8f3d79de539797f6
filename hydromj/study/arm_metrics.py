"""What a sweep measures of each run of an arm under its impedance controller (one row of its
table): the task point's path error, the force it met while pressing, contacts made, the
valves' saturation, and the design rule's verdict at the pressing plateau, named with their
units; NaN where a run has nothing to say."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from hydromj.errors import InfeasibleError, ParameterError
from hydromj.sim.arm_run import ArmRun, pose_trace, wrench_trace
from hydromj.sim.recorder import Result
from hydromj.study.rule_columns import judged, unjudged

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


def pressing_plateau(run: ArmRun) -> tuple[float, float] | None:
    """The last interval [s] over which the asked force is at its largest and held (the
    force waypoints' last flat stretch at the peak), within the run; None if none."""
    best = None
    peak = max((np.abs(w[:, 1]).max() for w in run.force_waypoints.values()), default=0.0)
    if peak <= 0.0:
        return None
    times = sorted({t for w in run.force_waypoints.values() for t in w[:, 0]})
    end_of_run = run.ticks * run.period_s
    for start, end in itertools.pairwise(times):
        mid = 0.5 * (start + end)
        values = [np.interp(mid, w[:, 0], w[:, 1]) for w in run.force_waypoints.values()]
        at_ends = [
            (np.interp(start, w[:, 0], w[:, 1]), np.interp(end, w[:, 0], w[:, 1]))
            for w in run.force_waypoints.values()
        ]
        held = all(abs(a - b) < 1e-12 for a, b in at_ends)
        if held and max(abs(v) for v in values) >= peak * (1 - 1e-12) and end <= end_of_run:
            best = (start, end)
    return best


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
    force = np.hypot(result[wrench_trace("x")], result[wrench_trace("z")])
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
    plateau = pressing_plateau(run)
    if plateau is not None:
        start, end = plateau
        window = force[(t >= end - (end - start) / 3) & (t < end)]
        if len(window):
            ripple = float(window.std())
            row["pressing_force_n"] = float(window.mean())
            row["pressing_ripple_n"] = ripple
            row["oscillating"] = bool(ripple > max(RIPPLE_SHARE * window.mean(), 0.1))
    return row


def settled_time_s(run: ArmRun) -> tuple[float, bool]:
    """Where the rule judges an arm's run [s], and whether it presses there: the end of its
    pressing plateau (:func:`pressing_plateau`), else where the run holds still, every path
    behind it (:func:`~hydromj.design.machine_loop.held_time_s`, which refuses a path still
    moving at the run's end with ParameterError)."""
    from hydromj.design.machine_loop import held_time_s

    plateau = pressing_plateau(run)
    return (plateau[1], True) if plateau is not None else (held_time_s(run), False)


def rule_metrics(build) -> dict[str, Any]:
    """The design rule's verdict (:func:`~hydromj.design.arm.arm_loop_verdict`) where a fresh
    run from ``build()`` settles (:func:`settled_time_s`); empty fields where its paths still
    move at its end, ``rule`` "none" where the loop has no settled state there."""
    from hydromj.design.arm import arm_loop_verdict

    with build() as run:
        try:
            settled_s, _ = settled_time_s(run)
        except ParameterError:  # a path still moving at the run's end: nothing held to judge
            return unjudged()
        try:
            verdict = arm_loop_verdict(run, settled_s - run.period_s)
        except InfeasibleError:
            return unjudged() | {"rule": "none"}
    return judged(verdict)
