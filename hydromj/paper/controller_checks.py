"""The controller's claims in the README, measured on the plant: eq. 18 against the §5.2
contact over B_d, and the contact-robust variant's range, its §5.2 result and its cut-off
(written by ``scripts/controller_table.py`` into ``docs/controller.json``)."""

from __future__ import annotations

from typing import Any

from hydromj.batch import run_batch
from hydromj.control.design import contact_damping_ratio, eq18_margin
from hydromj.paper.experiments import SPECS_DIR
from hydromj.paper.metrics import contact
from hydromj.spec import RunSpec
from hydromj.study.metrics import run_metrics
from hydromj.units import LB_IN_NM

CONTACT = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
ROBUST = {"controller.variant": "robust"}
DAMPINGS_LB_IN_S = (100.0, 300.0, 470.0, 700.0)
"""B_d of the eq. 18 table [lb-in·s/rad]: two violations, the closed-form minimum, the paper's."""
RANGE_POINTS = {"paper": (200.0, 210.0), "robust": (600.0, 625.0)}
"""K_e [N·m/rad] at θ_e = 0.15 rad where each variant settles and where it first oscillates."""
CUTOFFS_HZ = (0.0, 5.0, 9.0, 10.0, 12.0)


def damping_table(duration_s: float = 1.6) -> list[dict[str, Any]]:
    """The §5.2 cycloid into the paper's wall at each B_d of :data:`DAMPINGS_LB_IN_S`."""
    specs = [
        CONTACT.with_changes(
            {"impedance.damping_nm_s_rad": b * LB_IN_NM, "run.duration_s": duration_s}
        )
        for b in DAMPINGS_LB_IN_S
    ]
    stiffness = CONTACT.environment.stiffness_felt_nm_rad()
    rows = []
    for b, spec, result in zip(DAMPINGS_LB_IN_S, specs, run_batch(specs), strict=True):
        rows.append(
            {
                "damping_lb_in_s_rad": b,
                "eq18_holds": eq18_margin(spec.impedance, stiffness) >= 0,
                "contact_damping_ratio": contact_damping_ratio(spec.impedance, stiffness),
                **contact(result),
            }
        )
    return rows


def _settles(spec: RunSpec, result) -> bool:
    return not run_metrics(spec, result)["oscillating"]


def robust_checks() -> dict[str, Any]:
    """The variant against the paper's: the K_e where each settles and first oscillates, the
    §5.2 contact (settled and peak torque, max |θ − θ_I|), and the cut-off's trade."""
    wall = CONTACT.with_changes({"environment.angle_rad": 0.15})
    range_specs = {
        (variant, k): wall.with_changes(
            {"environment.stiffness_nm_rad": k, **(ROBUST if variant == "robust" else {})}
        )
        for variant, points in RANGE_POINTS.items()
        for k in points
    }
    settles = {
        key: _settles(spec, result)
        for (key, spec), result in zip(
            range_specs.items(), run_batch(list(range_specs.values())), strict=True
        )
    }
    ranges = {
        variant: {
            "settles_at": low,
            "settles": settles[(variant, low)],
            "oscillates_at": high,
            "oscillates": not settles[(variant, high)],
        }
        for variant, (low, high) in RANGE_POINTS.items()
    }
    paper_run = run_metrics(CONTACT, run_batch([CONTACT])[0])
    cutoffs = []
    for hz in CUTOFFS_HZ:
        change = {**ROBUST, "impedance.feedforward_torque_cutoff_hz": hz}
        stiff = wall.with_changes({"environment.stiffness_nm_rad": 600.0, **change})
        own = CONTACT.with_changes(change)
        stiff_result, own_result = run_batch([stiff, own])
        metrics = run_metrics(own, own_result)
        cutoffs.append(
            {
                "cutoff_hz": hz,
                "settles_at_600": _settles(stiff, stiff_result),
                "settled_vs_paper": metrics["settled_torque_nm"] / paper_run["settled_torque_nm"]
                - 1,
                "peak_vs_paper": metrics["peak_torque_nm"] / paper_run["peak_torque_nm"] - 1,
                "max_tracking_error_rad": metrics["max_tracking_error_rad"],
            }
        )
    return {
        "range": ranges,
        "range_ratio": RANGE_POINTS["robust"][0] / RANGE_POINTS["paper"][0],
        "paper_max_tracking_error_rad": paper_run["max_tracking_error_rad"],
        "cutoffs": cutoffs,
    }
