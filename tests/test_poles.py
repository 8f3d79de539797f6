"""The design rules' one pole analysis against the analytic map of a second-order mode:
``z = exp(s T)`` with ``s = -ζ ω_n ± i ω_n sqrt(1 - ζ²)`` gives back ζ and the damped
frequency to rounding (1e-12 relative: a log and a few products of doubles)."""

import cmath
import math

import numpy as np
import pytest

from hydromj.design.poles import continuous_mode, least_damped

PERIOD_S = 1e-3


def _pole(hz: float, zeta: float) -> complex:
    omega = 2 * math.pi * hz
    return cmath.exp(complex(-zeta * omega, omega * math.sqrt(1 - zeta**2)) * PERIOD_S)


@pytest.mark.parametrize(("hz", "zeta"), [(30.0, 0.2), (406.0, 0.125), (2.0, 0.9), (14.1, 0.0)])
def test_a_sampled_second_order_mode_gives_back_its_damping_and_frequency(hz, zeta):
    frequency, damping = continuous_mode(_pole(hz, zeta), PERIOD_S)
    assert damping == pytest.approx(zeta, rel=1e-12, abs=1e-12)
    assert frequency == pytest.approx(hz * math.sqrt(1 - zeta**2), rel=1e-12)


def test_the_least_damped_oscillatory_pole_is_found_and_real_poles_are_not_modes():
    poles = [_pole(30.0, 0.2), _pole(30.0, 0.2).conjugate(), _pole(5.0, 0.05), 0.9, 0.0]
    frequency, damping = least_damped(np.array(poles), PERIOD_S)
    assert damping == pytest.approx(0.05, rel=1e-12)
    assert frequency == pytest.approx(5.0 * math.sqrt(1 - 0.05**2), rel=1e-12)
    assert least_damped(np.array([0.9, 0.5, 0.0]), PERIOD_S) == (0.0, 1.0)
