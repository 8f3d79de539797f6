"""The impedance filter (eq. 19) and the torque-derivative filter against closed forms."""

import math

import numpy as np
import pytest

from hydromj.control import ImpedanceFilter, ImpedanceParams, Setpoint, Step, TorqueSetpoint
from hydromj.control.impedance_filter import TorqueRate, TorqueRateFilter

W_N = 10.0  # §5.1: desired natural frequency [rad/s]
AMPLITUDE = 0.4  # §5.1: step [rad]
NO_TORQUE = TorqueSetpoint(0.0)
NO_RATE = TorqueRate(0.0, 0.0)


def step_response(zeta: float, t: np.ndarray) -> np.ndarray:
    """Unit-step response of w^2 / (s^2 + 2 zeta w s + w^2) from rest."""
    w = W_N
    if zeta < 1:
        wd = w * math.sqrt(1 - zeta**2)
        return 1 - np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))
    if zeta == 1:
        return 1 - np.exp(-w * t) * (1 + w * t)
    r = math.sqrt(zeta**2 - 1)
    s1, s2 = -w * (zeta - r), -w * (zeta + r)
    return 1 + (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2)


def run_filter(params: ImpedanceParams, period_s: float, ticks: int, torque=0.0):
    f = ImpedanceFilter(params, period_s)
    f.reset(0.0, 0.0)
    step = Step(AMPLITUDE)
    states = [f.update(step(k * period_s), torque, NO_RATE, NO_TORQUE).now for k in range(ticks)]
    return np.array([s.angle_rad for s in states]), states


@pytest.mark.parametrize("zeta", [0.6, 1.0, 1.6])
def test_step_matches_the_second_order_response(zeta):
    # The filter is discretised with the matrix exponential, exact for a held input: the
    # samples match the closed form to rounding (measured < 1e-14 rad; bound 1e-9 rad).
    period = 1e-3
    theta, _ = run_filter(ImpedanceParams.free_space(W_N, zeta), period, 2000)
    t = np.arange(2000) * period
    np.testing.assert_allclose(theta, AMPLITUDE * step_response(zeta, t), rtol=0, atol=1e-9)


def test_underdamped_overshoot_is_the_textbook_value():
    zeta = 0.6
    peak_time = math.pi / (W_N * math.sqrt(1 - zeta**2))
    period = peak_time / 400  # a sample lands on the peak
    theta, _ = run_filter(ImpedanceParams.free_space(W_N, zeta), period, 1200)
    overshoot = theta.max() / AMPLITUDE - 1
    expected = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    assert overshoot == pytest.approx(expected, abs=1e-6)
    assert int(np.argmax(theta)) == 400


@pytest.mark.parametrize("zeta", [1.0, 1.6])
def test_no_overshoot_from_critical_damping_up(zeta):
    theta, _ = run_filter(ImpedanceParams.free_space(W_N, zeta), 1e-3, 5000)
    assert theta.max() <= AMPLITUDE * (1 + 1e-12)
    assert np.all(np.diff(theta) >= -1e-15)


def test_derivatives_are_consistent_with_the_angle():
    # Velocity and acceleration reported each tick against central differences of the
    # angle samples: O(h^2) = 1e-6 relative at h = 1e-3 s and these rates.
    period = 1e-3
    _, states = run_filter(ImpedanceParams.free_space(W_N, 0.6), period, 1000)
    theta = np.array([s.angle_rad for s in states])
    omega = np.array([s.velocity_rad_s for s in states])
    alpha = np.array([s.acceleration_rad_s2 for s in states])
    jerk = np.array([s.jerk_rad_s3 for s in states])
    central = (theta[2:] - theta[:-2]) / (2 * period)
    np.testing.assert_allclose(omega[1:-1], central, atol=2e-4 * np.abs(omega).max())
    np.testing.assert_allclose(
        alpha[1:-1], (omega[2:] - omega[:-2]) / (2 * period), atol=2e-3 * np.abs(alpha).max()
    )
    np.testing.assert_allclose(
        jerk[2:-1], (alpha[3:] - alpha[1:-2]) / (2 * period), atol=2e-3 * np.abs(jerk).max()
    )


def test_midpoint_is_the_state_half_a_tick_on():
    # The same filter run at half the period, input held: its odd samples are the midpoints.
    params = ImpedanceParams()
    coarse, fine = ImpedanceFilter(params, 2e-3), ImpedanceFilter(params, 1e-3)
    coarse.reset(0.0)
    fine.reset(0.0)
    step = Step(AMPLITUDE)
    for _ in range(50):
        tick = coarse.update(step(0.0), 0.0, NO_RATE, NO_TORQUE)
        fine.update(step(0.0), 0.0, NO_RATE, NO_TORQUE)
        half = fine.update(step(0.0), 0.0, NO_RATE, NO_TORQUE).now
        assert tick.midpoint.angle_rad == pytest.approx(half.angle_rad, abs=1e-12)
        assert tick.midpoint.velocity_rad_s == pytest.approx(half.velocity_rad_s, rel=1e-9)


def test_contact_torque_shifts_the_settled_trajectory():
    # Settled eq. 19: K_d theta_I = K_d theta_d + K_f (tau_e + tau_d).
    params = ImpedanceParams()  # §5.2
    f = ImpedanceFilter(params, 1e-3)
    f.reset(0.0)
    desired = Setpoint(0.3, 0.0, 0.0)
    tau_e, tau_d = -1.5, 0.5
    for _ in range(5000):
        state = f.update(desired, tau_e, NO_RATE, TorqueSetpoint(tau_d)).now
    expected = 0.3 + params.torque_gain * (tau_e + tau_d) / params.stiffness_nm_rad
    assert state.angle_rad == pytest.approx(expected, abs=1e-9)


def test_torque_rate_gain_enters_through_the_filtered_rate():
    # B_f (tau_e' + tau_d'): a held torque rate r shifts the settled theta_I by B_f r / K_d.
    params = ImpedanceParams(torque_rate_gain_s=0.05, torque_gain=0.0)
    f = ImpedanceFilter(params, 1e-3)
    f.reset(0.0)
    for _ in range(5000):
        state = f.update(Setpoint(0.0, 0.0, 0.0), 0.0, TorqueRate(2.0, 0.0), NO_TORQUE).now
    assert state.angle_rad == pytest.approx(0.05 * 2.0 / params.stiffness_nm_rad, rel=1e-9)


def test_torque_rate_filter_follows_a_ramp_and_a_slow_sine():
    period, cutoff = 1e-3, 50.0
    f = TorqueRateFilter(cutoff, period)
    f.reset(0.0)
    rates = [f.update(3.0 * k * period).rate_nm_s for k in range(500)]
    # A ramp's derivative comes through a unit-DC-gain low-pass, but the input is a held
    # staircase: its sawtooth (peak-to-peak c h) leaves a sampled bias in the rate of at most
    # w_c^2 h^2 / 8 of it, 1.2 % here (measured 0.8 %).
    w_c = 2 * math.pi * cutoff
    assert rates[-1] == pytest.approx(3.0, rel=w_c**2 * period**2 / 8)
    f.reset(0.0)
    w = 2 * math.pi * 2.0  # 2 Hz, well under the 50 Hz cut-off
    t = np.arange(3000) * period
    rate = np.array([f.update(math.sin(w * tk)).rate_nm_s for tk in t])
    # A Butterworth at 2/50 of its cut-off passes 1 - O((f/fc)^4) = 1 - 3e-6 of the rate;
    # the held staircase adds the same sampled bias as for the ramp (measured 0.8 %).
    assert np.abs(rate[1000:]).max() == pytest.approx(w, rel=w_c**2 * period**2 / 8)
