"""The feed-forward (eqs. 21-22) inverts the reduced model (eqs. 7, 9, 10)."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydromj.control import Cycloid, FeedbackGains, ImpedanceController, Measurement
from hydromj.control.reduced_model import (
    ReducedModel,
    feedforward_current,
    load_flow_for,
    load_pressure_for,
    load_pressure_rate_for,
    reduced_rhs,
)
from hydromj.sim import load_scene
from hydromj.sim.mechanics import nominal_reduced_model


@pytest.fixture(scope="module")
def model() -> ReducedModel:
    return nominal_reduced_model(load_scene("free_space"))


def sine_motion(t):
    """A smooth test trajectory theta(t) = A sin(w t) + c t^2 with its derivatives."""
    a, w, c = 0.3, 6.0, 0.2
    s, co = math.sin(w * t), math.cos(w * t)
    return (a * s + c * t * t, a * w * co + 2 * c * t, -a * w * w * s + 2 * c, -a * w**3 * co)


def sine_torque(t):
    """A prescribed environment torque tau_e(t) [N·m] and its rate."""
    return -1.5 * (1 - math.cos(3 * t)), -4.5 * math.sin(3 * t)


def ff_current(m, t):
    angle, velocity, accel, jerk = sine_motion(t)
    torque, torque_rate = sine_torque(t)
    p_l = load_pressure_for(m, angle, velocity, accel, torque)
    p_rate = load_pressure_rate_for(m, angle, velocity, accel, jerk, torque_rate)
    return feedforward_current(m, load_flow_for(m, velocity, p_l, p_rate), p_l), p_l


def test_feedforward_drives_the_reduced_plant_along_the_trajectory(model):
    # Continuous-time inversion: i_ff(t) from the trajectory's derivatives, fed to the
    # reduced plant from the matching initial state. Only the integrator's error remains
    # (rtol 1e-10; measured < 1e-8 rad). The friction term is on, so it is inverted too.
    m = model
    assert m.friction_torque_nm > 0

    def rhs(t, x):
        current, _ = ff_current(m, t)
        return reduced_rhs(m, x[0], x[1], x[2], current, sine_torque(t)[0])

    angle0, velocity0, *_ = sine_motion(0.0)
    x0 = [angle0, velocity0, ff_current(m, 0.0)[1]]
    t = np.linspace(0.0, 2.0, 401)
    sol = solve_ivp(rhs, (0, 2.0), x0, method="LSODA", t_eval=t, rtol=1e-10, atol=1e-12)
    assert sol.success
    expected = np.array([sine_motion(tk)[0] for tk in t])
    assert np.max(np.abs(sol.y[0] - expected)) < 1e-6
    # The current stayed inside the valve's range: a realistic test, not a saturated one.
    assert max(abs(ff_current(m, tk)[0]) for tk in t) < 1.0


def feedforward_only_error(m: ReducedModel, period: float, duration: float = 1.2) -> float:
    """Max |theta - theta_I| of the controller with every feedback gain zero driving the
    reduced plant, the current held between ticks (ZOH), §5.2 impedance, cycloid."""
    gains = FeedbackGains(kp_a_per_rad=0.0, kv_a_s_per_rad=0.0, kpl_a_per_pa=0.0)
    ctrl = ImpedanceController(Cycloid(), m, gains=gains)
    ctrl.reset(period)
    theta_imp = ctrl.signal_names.index("theta_imp_rad")
    x = np.array([0.0, 0.0, load_pressure_for(m, 0.0, 0.0, 0.0, 0.0)])
    worst = 0.0
    for k in range(round(duration / period)):
        out = ctrl.update(Measurement(k * period, x[0], x[1], x[2], 0.0, 0.0))
        worst = max(worst, abs(x[0] - out.signals[theta_imp]))
        sol = solve_ivp(
            lambda t, y, i=out.current_a: reduced_rhs(m, y[0], y[1], y[2], i, 0.0),
            (0, period),
            x,
            method="LSODA",
            rtol=1e-10,
            atol=1e-12,
        )
        x = sol.y[:, -1]
    return worst


def test_controller_feedforward_alone_tracks_theta_i_on_the_reduced_plant(model):
    # Open loop on the reduced plant only the sampling error of a held current remains, and
    # it must vanish as the tick shrinks. The feed-forward is taken at mid-tick, so it is
    # second order: 4x shorter ticks cut it ~16x (measured 1.1e-3 -> 7.1e-5 rad); taken at
    # the tick start it was first order and 0.021 rad at 1 kHz.
    m = dataclasses.replace(model, friction_torque_nm=0.0)
    coarse = feedforward_only_error(m, 1e-3)
    fine = feedforward_only_error(m, 2.5e-4)
    assert coarse < 2e-3, coarse
    assert coarse / fine > 10, (coarse, fine)


def test_square_root_guard_keeps_the_current_finite(model):
    # A load pressure beyond the supply: the root argument is floored, i_ff stays finite
    # and of the flow's sign; saturation then limits it.
    m = model
    beyond = 1.5 * m.pressure_drop_pa
    i = feedforward_current(m, 1e-5, beyond)
    assert math.isfinite(i) and i > 0
    assert i == pytest.approx(
        1e-5 / (m.flow_gain_m3_s_a_sqrt_pa * math.sqrt(m.sqrt_guard_fraction * m.pressure_drop_pa))
    )
    assert feedforward_current(m, -1e-5, -beyond) < 0


def test_nominal_model_matches_the_truth_valve(model):
    # Flow gain fitted to the truth valve's no-load flow: within 5 % of it from 20 % to
    # 100 % of rated current (the jet-pipe overlap law is not linear in the current).
    from hydromj.hydraulics.steady_state import no_load_flow_m3_s

    hp = load_scene("free_space").actuator.params
    root = math.sqrt(hp.supply_pressure_pa - hp.return_pressure_pa)
    for current in (0.2, 0.5, 1.0):
        ideal = model.flow_gain_m3_s_a_sqrt_pa * current * root
        assert ideal == pytest.approx(no_load_flow_m3_s(hp, current), rel=0.05)
    # The identified leakage is the cross-port R_v plus the valve's null spill: larger.
    assert model.leakage_m3_per_s_pa > hp.leakage_m3_per_s_pa
