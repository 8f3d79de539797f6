"""Eq. 23 feedback: signs, the paper's unit conversion, and the optional washout."""

import math

import pytest

from hydromj.control import Feedback, FeedbackGains
from hydromj.units import PSI_PA


def test_reference_ahead_of_the_joint_asks_for_positive_current():
    g = FeedbackGains()
    fb = Feedback(g, 1e-3)
    # theta_I 0.01 rad ahead, 0.1 rad/s faster, 1 MPa more load pressure wanted.
    i = fb.update(0.01, 0.1, 1e6)
    assert i == pytest.approx(7 * 0.01 + 0.2 * 0.1 + 0.0003 / PSI_PA * 1e6)
    assert i > 0


def test_paper_pressure_gain_is_per_psi():
    # 0.0003 A/psi: one psi of load-pressure error gives 0.3 mA.
    assert FeedbackGains().kpl_a_per_pa * PSI_PA == pytest.approx(0.0003, rel=1e-12)


@pytest.mark.parametrize("corner_hz", [0.0, 2.0])
def test_washout_forgets_a_steady_pressure_error(corner_hz):
    g = FeedbackGains(kp_a_per_rad=0.0, kv_a_s_per_rad=0.0, pressure_washout_hz=corner_hz)
    fb = Feedback(g, 1e-3)
    error = 1e6
    currents = [fb.update(0.0, 0.0, error) for _ in range(1001)]
    # Static law: constant. Washout s/(s + w): exp(-w t) of the step, exact at the samples.
    expected = g.kpl_a_per_pa * error * math.exp(-2 * math.pi * corner_hz * 1.0)
    assert currents[-1] == pytest.approx(expected, rel=1e-9)
    assert currents[0] == pytest.approx(g.kpl_a_per_pa * error)
