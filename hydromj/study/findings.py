"""What a study's table says, in numbers: how often each design rule called the plant right,
where the plant settles, and the spread of a Monte Carlo (the README's study numbers, from
``docs/study/*.csv`` through ``scripts/study_summary.py``)."""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from typing import Any

Row = dict[str, Any]


def _settled(row: Row) -> bool:
    return not row["oscillating"] and not row["error"]


def agreements(rows: Sequence[Row]) -> dict[str, int]:
    """Points where each verdict matches the plant (settled = settles/smooth/holds/stable),
    of all: the full-loop rule (its linear loop and kicked contact), its linear loop alone
    (smooth, stable) and eq. 18; the rule's misses each way, and eq. 18's optimistic ones
    (it holds, the plant oscillates)."""
    return {
        "points": len(rows),
        "full_loop_settles": sum(bool(r["full_loop_settles"]) == _settled(r) for r in rows),
        "full_loop_quiet": sum(r["full_loop_state"] == "quiet" for r in rows),
        "full_loop_smooth": sum(bool(r["full_loop_smooth"]) == _settled(r) for r in rows),
        "full_loop_stable": sum(bool(r["full_loop_stable"]) == _settled(r) for r in rows),
        "eq18": sum(bool(r["eq18_holds"]) == _settled(r) for r in rows),
        "eq18_fine_but_oscillating": sum(bool(r["eq18_holds"]) and not _settled(r) for r in rows),
        "full_loop_conservative_misses": sum(
            not r["full_loop_settles"] and _settled(r) for r in rows
        ),
        "full_loop_optimistic_misses": sum(
            bool(r["full_loop_settles"]) and not _settled(r) for r in rows
        ),
        "linear_conservative_misses": sum(not r["full_loop_smooth"] and _settled(r) for r in rows),
    }


def settled_edges(rows: Sequence[Row], across: str, along: str) -> list[dict[str, float]]:
    """For each value of ``across``, the largest ``along`` at which the plant still settles
    (NaN where it settles nowhere) and the largest product of the two there."""
    edges = []
    for value in sorted({r[across] for r in rows}):
        settled = [r[along] for r in rows if r[across] == value and _settled(r)]
        top = max(settled) if settled else math.nan
        edges.append({across: value, along: top, "product": value * top})
    return edges


def torque_and_saturation(rows: Sequence[Row]) -> dict[str, float]:
    """The settled torque's worst error against eq. 19 where the plant settles, and the
    largest saturated share where it settles and where it oscillates."""
    settled = [r for r in rows if _settled(r)]
    moving = [r for r in rows if not _settled(r)]
    return {
        "settled_points": len(settled),
        "max_abs_settled_torque_error": max(abs(r["settled_torque_error"]) for r in settled),
        "max_saturated_settled": max((r["saturated_fraction"] for r in settled), default=0.0),
        "max_saturated_oscillating": max((r["saturated_fraction"] for r in moving), default=0.0),
    }


def spread(values: Sequence[float]) -> dict[str, float]:
    """Mean, sample standard deviation, least and largest."""
    return {
        "mean": statistics.fmean(values),
        "std": statistics.stdev(values) if len(values) > 1 else 0.0,
        "min": min(values),
        "max": max(values),
    }


def monte_carlo(rows: Sequence[Row], analytic_torque_nm: float) -> dict[str, Any]:
    """A Monte Carlo's outcome: how many settled, lost contact, saturated, were smooth by the
    full loop; the spread of the settled and peak torques, the tracking errors [rad] and the
    full loop's least damping; the settled torque's shortfall against eq. 19."""
    settled = [r["settled_torque_nm"] for r in rows]
    return {
        "runs": len(rows),
        "settled": sum(_settled(r) for r in rows),
        "with_contact_loss": sum(r["contact_losses"] > 0 for r in rows),
        "saturated": sum(r["saturated_fraction"] > 0 for r in rows),
        "full_loop_smooth": sum(bool(r["full_loop_smooth"]) for r in rows),
        "full_loop_settles": sum(bool(r["full_loop_settles"]) for r in rows),
        "full_loop_damping_ratio": spread([r["full_loop_damping_ratio"] for r in rows]),
        "settled_torque_nm": spread(settled),
        "peak_torque_nm": spread([r["peak_torque_nm"] for r in rows]),
        "max_tracking_error_rad": spread([r["max_tracking_error_rad"] for r in rows]),
        "settled_tracking_error_rad": spread([r["settled_tracking_error_rad"] for r in rows]),
        "analytic_torque_nm": analytic_torque_nm,
        "shortfall": spread([(analytic_torque_nm - t) / analytic_torque_nm for t in settled]),
    }
