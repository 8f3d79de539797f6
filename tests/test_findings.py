"""The study's findings: counted right on small tables, and docs/study.json what the stored
study tables give (the README's study numbers come from it)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from hydromj.study.findings import agreements, monte_carlo, settled_edges, spread

ROOT = Path(__file__).resolve().parents[1]


def row(ke, kf, oscillating, smooth, eq18, stable=None, state=None, **extra):
    state = state or ("smooth" if smooth else "oscillatory")
    return {
        "k": ke,
        "f": kf,
        "oscillating": oscillating,
        "error": "",
        "full_loop_state": state,
        "full_loop_settles": state in ("smooth", "quiet"),
        "full_loop_smooth": smooth,
        "full_loop_stable": smooth if stable is None else stable,
        "eq18_holds": eq18,
        **extra,
    }


def test_agreements_count_each_rule_against_the_plant():
    rows = [
        row(100, 10, False, True, True),
        row(100, 50, True, False, True),  # eq. 18 optimistic
        row(300, 10, False, False, True, stable=True),  # the rule cautious
        row(300, 20, False, False, True, stable=True, state="quiet"),  # linear loop cautious
        row(300, 30, True, True, True, state="oscillatory"),  # the kick rings, linear smooth
        row(300, 50, True, False, False),
    ]
    found = agreements(rows)
    assert found == {
        "points": 6,
        "full_loop_settles": 5,
        "full_loop_quiet": 1,
        "full_loop_smooth": 3,
        "full_loop_stable": 5,
        "eq18": 4,
        "eq18_fine_but_oscillating": 2,
        "full_loop_conservative_misses": 1,
        "full_loop_optimistic_misses": 0,
        "linear_conservative_misses": 2,
    }


def test_settled_edges_take_the_largest_settled_value_or_nan():
    rows = [row(100, 10, False, 1, 1), row(100, 50, False, 1, 1), row(300, 10, True, 0, 0)]
    edges = settled_edges(rows, "k", "f")
    assert edges[0] == {"k": 100, "f": 50, "product": 5000}
    assert math.isnan(edges[1]["f"])


def test_spread_and_monte_carlo():
    assert spread([1.0, 3.0]) == {
        "mean": 2.0,
        "std": pytest.approx(math.sqrt(2)),
        "min": 1.0,
        "max": 3.0,
    }
    rows = [
        row(
            0,
            0,
            False,
            True,
            True,
            settled_torque_nm=t,
            peak_torque_nm=2.2,
            contact_losses=0,
            saturated_fraction=0.0,
            full_loop_damping_ratio=0.14,
            max_tracking_error_rad=1e-3,
            settled_tracking_error_rad=5e-4,
        )
        for t in (1.9, 2.0)
    ]
    mc = monte_carlo(rows, 2.0)
    assert mc["settled"] == 2 and mc["shortfall"]["max"] == pytest.approx(0.05)


def test_the_stored_findings_are_what_the_study_tables_give(tmp_path):
    out = tmp_path / "study.json"
    subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "study_summary.py"), "--json", str(out)],
        check=True,
        capture_output=True,
    )
    assert json.loads(out.read_text()) == json.loads((ROOT / "docs" / "study.json").read_text())
