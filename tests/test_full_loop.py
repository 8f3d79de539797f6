"""The full-loop design rule against the nonlinear plant, on points it was not tuned on.

The rule has one chosen number, the damping floor of a smooth contact (0.1), picked from the
paper's set at K_e = 150 and 200 N·m/rad (θ_e = 0.15 rad); stability itself (spectral radius
below 1) is not tuned at all. The points here vary K_f, K_e and B_d instead.
"""

import numpy as np
import pytest

from hydromj import RunSpec
from hydromj.batch import run_one
from hydromj.paper.experiments import SPECS_DIR
from hydromj.sim.full_loop import Contact, full_loop_verdict

BASE = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
RIPPLE_SMOOTH = 0.02
"""A settled contact: the torque's peak-to-peak over the last second under 2 % of its mean."""


def plant_ripple(spec: RunSpec) -> float:
    result = run_one(spec)
    assert result.completed, result.error
    tail = result["contact_torque_nm"][-1000:]
    return float(np.ptp(tail) / abs(np.mean(tail)))


@pytest.mark.parametrize(
    ("stiffness", "torque_gain", "damping", "smooth"),
    [
        (300.0, 20.0, None, True),
        (300.0, 40.0, None, False),
        (500.0, 10.0, None, True),
        (500.0, 25.0, None, False),
        (1000.0, 5.0, None, True),
        (300.0, 50.0, 160.0, False),  # eq. 18 calls this fine; the plant bounces
    ],
)
def test_the_rule_predicts_the_plant(stiffness, torque_gain, damping, smooth):
    changes = {
        "environment.stiffness_nm_rad": stiffness,
        "environment.angle_rad": 0.15,
        "impedance.torque_gain": torque_gain,
    }
    if damping is not None:
        changes["impedance.damping_nm_s_rad"] = damping
    spec = BASE.with_changes(changes)
    verdict = full_loop_verdict(spec)
    assert verdict.smooth is smooth
    ripple = plant_ripple(spec)  # measured: under 0.001 where smooth, over 0.18 where not
    assert (ripple < RIPPLE_SMOOTH) is smooth, ripple


def test_the_paper_set_loses_stability_near_kf_ke_11000_at_35_hz():
    """The issue's sketch put the boundary near K_f K_e ≈ 11 000 N·m/rad with the oscillation
    at ~35 Hz (the plant limit-cycles at ~33 Hz at 300 N·m/rad); this rule: stable up to
    K_e = 221.9 (K_f K_e = 11 097), the growing mode at 34-36 Hz just past it."""
    below = full_loop_verdict(BASE, Contact(215.0, 0.15))
    above = full_loop_verdict(BASE, Contact(230.0, 0.15))
    assert below.stable and not above.stable
    assert 30.0 < above.frequency_hz < 40.0
    assert above.damping_ratio < 0 < below.damping_ratio < 0.1  # oscillatory before unstable
