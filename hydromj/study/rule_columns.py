"""The design rule's columns in a sweep's row, the same for every machine judged by its tick
(:mod:`hydromj.design.machine_loop`, :mod:`hydromj.design.machine_kick`): the verdict, and
its numbers."""

from __future__ import annotations

import math
from typing import Any

RULE_NUMBERS = ("rule_smooth", "rule_stable", "rule_frequency_hz", "rule_damping_ratio")


def unjudged() -> dict[str, Any]:
    """The columns of a point the rule did not judge: an empty verdict, no numbers."""
    return {"rule": ""} | dict.fromkeys(RULE_NUMBERS, math.nan)


def judged(verdict: Any) -> dict[str, Any]:
    """The columns of a verdict (a machine's or an arm's: its state, whether smooth and
    stable, its least damped mode [Hz] and that mode's damping ratio)."""
    return {
        "rule": verdict.state,
        "rule_smooth": float(verdict.smooth),
        "rule_stable": float(verdict.stable),
        "rule_frequency_hz": verdict.frequency_hz,
        "rule_damping_ratio": verdict.damping_ratio,
    }


def rule_metrics(build) -> dict[str, Any]:
    """The rule's columns for fresh runs from ``build()`` (a circuit's, an arm's), judged
    where :func:`~hydromj.design.machine_loop.judged_time_s` says, as ``hydromj design``
    judges them (:func:`~hydromj.design.machine_kick.contact_verdict`: the currents checked,
    a vane's settled contact kicked); ``rule`` "none" where the loop has no held state there
    (or a valve saturates in it), empty where its setpoints still move at its end."""
    from hydromj.design.machine_kick import contact_verdict
    from hydromj.design.machine_loop import judged_time_s
    from hydromj.errors import InfeasibleError, ParameterError

    with build() as run:
        try:
            settle_s, _ = judged_time_s(run)
        except ParameterError:  # its setpoints move until its end: no held state to judge
            return unjudged()
    try:
        verdict = contact_verdict(build, settle_s)
    except InfeasibleError:
        return unjudged() | {"rule": "none"}
    return judged(verdict)
