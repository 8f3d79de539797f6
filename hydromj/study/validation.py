"""The design rules against the plant: run each point, judge its settled contact from the
traces (the sweep's metrics), and set the rules' verdicts beside it.

    rows = validate({"K_e 300, K_f 20": spec, ...})
    agreement(rows)  # how many points the full-loop rule called as the plant behaved
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from hydromj.control.design import predicted_contact
from hydromj.study.metrics import run_metrics

if TYPE_CHECKING:  # the spec imports the simulation: no import at run time
    from hydromj.spec import RunSpec


def _row(label: str, spec: RunSpec, result) -> dict[str, Any]:
    from hydromj.design.full_loop import hand_built_verdict

    row = {"point": label, **run_metrics(spec, result)}  # the rule's verdict among them
    settled = row["settled_torque_nm"]
    row["ripple_fraction"] = (
        row["ripple_nm"] / abs(settled) if settled and math.isfinite(settled) else math.nan
    )
    row["plant"] = plant_state(row, spec, result)
    row["plant_smooth"] = row["plant"] == "smooth"
    row["full_loop"] = row["full_loop_state"]
    row["full_loop_agrees"] = agrees(row["full_loop"], row["plant"])
    row["linear"] = linear_state(row)
    row["linear_agrees"] = agrees(row["linear"], row["plant"])
    hand = hand_built_verdict(spec)
    row |= {
        "hand_built": hand.state,
        "hand_built_reason": hand.infeasible,
        "hand_built_frequency_hz": hand.frequency_hz,
        "hand_built_damping_ratio": hand.damping_ratio,
        "hand_built_agrees": agrees(hand.state, row["plant"]),
    }
    row["agrees"] = row["full_loop_agrees"]
    env = spec.environment
    if env is not None and env.face_body is not None:
        predicted = predicted_contact(
            spec.impedance,
            env.stiffness_felt_nm_rad(),
            env.contact_angle_rad,
            spec.trajectory,
            spec.desired_torque,
            spec.run.duration_s,
        )
        row["predicted_peak_torque_nm"] = predicted["peak_torque_nm"]
        row["peak_torque_error"] = (
            row["peak_torque_nm"] / predicted["peak_torque_nm"] - 1
            if predicted["peak_torque_nm"] > 0
            else math.nan
        )
    row["impedance"] = {
        "stiffness_nm_rad": spec.impedance.stiffness_nm_rad,
        "damping_nm_s_rad": spec.impedance.damping_nm_s_rad,
        "torque_gain": spec.impedance.torque_gain,
    }
    env = spec.environment
    row["environment"] = {"kind": env.kind, **env.fields()} if env is not None else None
    return row


def linear_state(row: dict[str, Any]) -> str:
    """The verdict of the rule's linear loop alone at a metrics row (its kick set aside);
    empty where the rule did not judge the point."""
    from hydromj.design.full_loop import linear_state as loop_state

    state = row["full_loop_state"]
    if state == "":
        return ""
    return loop_state(state == "infeasible", row["full_loop_smooth"], row["full_loop_stable"])


def wall_point(
    base: RunSpec,
    stiffness_nm_rad: float,
    torque_gain: float,
    damping_nm_s_rad: float | None = None,
    angle_rad: float = 0.15,
) -> RunSpec:
    """``base`` against a wall of ``stiffness_nm_rad`` at ``angle_rad`` with the impedance's
    ``torque_gain`` (and ``damping_nm_s_rad``, None: the base's): a point of the rule's
    tables and tests."""
    changes = {
        "environment.stiffness_nm_rad": stiffness_nm_rad,
        "environment.angle_rad": angle_rad,
        "impedance.torque_gain": torque_gain,
    }
    if damping_nm_s_rad is not None:
        changes["impedance.damping_nm_s_rad"] = damping_nm_s_rad
    return base.with_changes(changes)


MOVING = ("swaying_pole",)
"""Environments that move on their own: their torque ripples with their motion, so the
plant counts as smooth there when it keeps contact (the rule judges the loop's own modes)."""


def plant_state(row: dict[str, Any], spec: RunSpec, result) -> str:
    """The plant's verdict at a point, from its traces: ``oscillating`` (the settled contact
    ripples over 1 % or loses contact; for a moving environment: loses contact at all after
    the first touch, its torque ripples with its motion), ``no contact``, ``saturated``
    (settled, the current at its limit over the settled part), else ``smooth``."""
    if row["error"]:
        return "oscillating"
    if not math.isfinite(row["settled_torque_nm"]) or row["peak_torque_nm"] <= 0:
        return "no contact"
    env = spec.environment
    moving = env is not None and env.kind in MOVING
    if (row["contact_losses"] > 0) if moving else row["oscillating"]:
        return "oscillating"
    limit = (
        spec.feedback.current_limit_a if spec.controller == "impedance" else spec.pd.current_limit_a
    )
    tail = np.abs(result["current_unsaturated_a"][-SETTLED_TICKS:])
    return "saturated" if np.all(tail > limit) else "smooth"


SETTLED_TICKS = 100
"""The last ticks whose current decides whether a settled plant holds at its limit."""

AGREEING = {
    "smooth": ("smooth",),
    "quiet": ("smooth",),
    "oscillatory": ("oscillating",),
    "unstable": ("oscillating",),
    "infeasible": ("saturated", "no contact"),
}
"""The plant's states that agree with each of the rule's verdicts."""


def agrees(rule_state: str, plant: str) -> bool:
    """Whether the rule called the plant right."""
    return plant in AGREEING.get(rule_state, ())


def validate(points: Mapping[str, RunSpec]) -> list[dict[str, Any]]:
    """One row per point (its label, the sweep's metrics, the full loop's state, the plant's
    verdict and whether the two agree), in order; the traces are not kept."""
    from hydromj.batch import run_batch

    label_of = {id(spec): label for label, spec in points.items()}
    return run_batch(
        list(points.values()),
        each=lambda spec, result: _row(label_of[id(spec)], spec, result),  # traces dropped
    )


def agreement(rows: list[dict[str, Any]], rule: str = "full_loop") -> tuple[int, int]:
    """How many rows a rule (``full_loop``: the loop linearised in MuJoCo with its settled
    contact kicked; ``linear``: that linear loop alone; ``hand_built``: the hand-built
    plant) called as the plant behaved, of how many."""
    return sum(bool(r[f"{rule}_agrees"]) for r in rows), len(rows)
