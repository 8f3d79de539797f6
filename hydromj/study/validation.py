"""The design rules against the plant: run each point, judge its settled contact from the
traces (the sweep's metrics), and set the rules' verdicts beside it.

    rows = validate({"K_e 300, K_f 20": spec, ...})
    agreement(rows)  # how many points the full-loop rule called as the plant behaved
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from hydromj.study.metrics import run_metrics

if TYPE_CHECKING:  # the spec imports the simulation: no import at run time
    from hydromj.spec import RunSpec


def _row(label: str, spec: RunSpec, result) -> dict[str, Any]:
    from hydromj.sim.full_loop import full_loop_verdict

    row = {"point": label, **run_metrics(spec, result)}
    verdict = full_loop_verdict(spec)
    row["full_loop"] = verdict.state
    row["full_loop_reason"] = verdict.infeasible
    settled = row["settled_torque_nm"]
    row["ripple_fraction"] = (
        row["ripple_nm"] / abs(settled) if settled and math.isfinite(settled) else math.nan
    )
    row["plant_smooth"] = not row["oscillating"] and not row["error"]
    row["agrees"] = (verdict.state == "smooth") == row["plant_smooth"]
    row["impedance"] = {
        "stiffness_nm_rad": spec.impedance.stiffness_nm_rad,
        "damping_nm_s_rad": spec.impedance.damping_nm_s_rad,
        "torque_gain": spec.impedance.torque_gain,
    }
    env = spec.environment
    row["environment"] = {"kind": env.kind, **env.fields()} if env is not None else None
    return row


def validate(points: Mapping[str, RunSpec]) -> list[dict[str, Any]]:
    """One row per point (its label, the sweep's metrics, the full loop's state, the plant's
    verdict and whether the two agree), in order; the traces are not kept."""
    from hydromj.batch import run_batch

    label_of = {id(spec): label for label, spec in points.items()}
    return run_batch(
        list(points.values()),
        each=lambda spec, result: _row(label_of[id(spec)], spec, result),  # traces dropped
    )


def agreement(rows: list[dict[str, Any]]) -> tuple[int, int]:
    """How many rows the full-loop rule called as the plant behaved, of how many."""
    return sum(bool(r["agrees"]) for r in rows), len(rows)
