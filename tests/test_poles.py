"""The design rules' one pole analysis against the analytic map of a second-order mode:
``z = exp(s T)`` with ``s = -ζ ω_n ± i ω_n sqrt(1 - ζ²)`` gives back ζ and the damped
frequency to rounding (1e-12 relative: a log and a few products of doubles)."""

import cmath
import math

import numpy as np
import pytest

from hydromj.design.poles import continuous_mode, loop_modes

PERIOD_S = 1e-3


def _pole(hz: float, zeta: float) -> complex:
    omega = 2 * math.pi * hz
    return cmath.exp(complex(-zeta * omega, omega * math.sqrt(1 - zeta**2)) * PERIOD_S)


@pytest.mark.parametrize(("hz", "zeta"), [(30.0, 0.2), (406.0, 0.125), (2.0, 0.9), (14.1, 0.0)])
def test_a_sampled_second_order_mode_gives_back_its_damping_and_frequency(hz, zeta):
    frequency, damping = continuous_mode(_pole(hz, zeta), PERIOD_S)
    assert damping == pytest.approx(zeta, rel=1e-12, abs=1e-12)
    assert frequency == pytest.approx(hz * math.sqrt(1 - zeta**2), rel=1e-12)


def _tick_matrix(modes: list[tuple[complex, np.ndarray, np.ndarray]], real: list[float]):
    """A real tick matrix with the pole pairs ``z`` (eigenvector ``u + i v``) and real
    poles given: ``P B P^-1``, ``B`` of 2x2 blocks ``[[a, b], [-b, a]]``."""
    n = 2 * len(modes) + len(real)
    columns, block = [], np.zeros((n, n))
    for k, (z, u, v) in enumerate(modes):
        columns += [u, v]
        block[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = [[z.real, z.imag], [-z.imag, z.real]]
    for k, r in enumerate(real, start=2 * len(modes)):
        columns.append(np.eye(n)[k])
        block[k, k] = r
    shape = np.array(columns).T
    return shape @ block @ np.linalg.inv(shape)


def test_the_least_damped_oscillatory_pole_is_found_and_real_poles_are_not_modes():
    basis = np.eye(6)
    modes = [(_pole(30.0, 0.2), basis[0], basis[1]), (_pole(5.0, 0.05), basis[2], basis[3])]
    found = loop_modes(_tick_matrix(modes, [0.9, 0.0]), PERIOD_S)
    assert found.damping_ratio == pytest.approx(0.05, rel=1e-9)
    assert found.frequency_hz == pytest.approx(5.0 * math.sqrt(1 - 0.05**2), rel=1e-9)
    assert found.spectral_radius == pytest.approx(abs(_pole(5.0, 0.05)), rel=1e-12)
    assert math.isnan(found.rotor_frequency_hz)
    still = loop_modes(np.diag([0.9, 0.5, 0.0]), PERIOD_S)
    assert (still.frequency_hz, still.damping_ratio, still.spectral_radius) == (0.0, 1.0, 0.9)


def test_a_rotors_own_mode_is_told_from_the_loops():
    """States: the link's speed, the rotor's, two others. The contact mode turns link and
    rotor together (a share of twist 0), the rotor's mode swings the rotor against a link
    nearly still (a share 0.99): with the speeds named, the rotor's mode (the less damped)
    is set apart and the loop's least damped is the contact's; without them it is the
    rotor's."""
    contact = (_pole(26.0, 0.3), np.array([1.0, 1.0, 0.3, 0.0]), np.array([0.0, 0.0, 0.0, 0.5]))
    rotor = (_pole(406.0, 0.125), np.array([0.01, 1.0, 0.0, 0.2]), np.array([0, 0, 0.4, 0.0]))
    matrix = _tick_matrix([contact, rotor], [])
    told = loop_modes(matrix, PERIOD_S, [(0, 1)])
    assert told.damping_ratio == pytest.approx(0.3, rel=1e-9)
    assert told.rotor_damping_ratio == pytest.approx(0.125, rel=1e-9)
    assert told.rotor_frequency_hz == pytest.approx(406.0 * math.sqrt(1 - 0.125**2), rel=1e-9)
    untold = loop_modes(matrix, PERIOD_S)
    assert untold.damping_ratio == pytest.approx(0.125, rel=1e-9)
    assert math.isnan(untold.rotor_damping_ratio)
