"""One tick of the impedance controller as a function of flat rows: the one source of both
paths. :class:`~hydromj.control.ImpedanceController` calls :func:`impedance_tick` with tuples
and lists (the plain path); the compiled loop calls the very same function, compiled by numba,
with arrays (:mod:`hydromj.sim.compiled_loop`). The tests hold the two bit-identical.

The parameter row (:func:`parameter_row`, ``P_*`` indices) holds eq. 19's impedance with its
exact held transitions, the torque-rate filter's, the feedback gains of eq. 23, the current
limit and the robust variant's low-pass; the reduced model of eqs. 9-10 comes as its own row
(:attr:`~hydromj.control.ReducedModel.vector`). The state row (``S_*``) is what the
controller carries between ticks, in :data:`STATE_NAMES` order, then a started flag.
"""

from __future__ import annotations

import math

from hydromj.control.base import saturate
from hydromj.control.feedback import FeedbackGains, feedback_current, washout_blend
from hydromj.control.impedance_filter import ImpedanceParams, filter_input, torque_rate_filter
from hydromj.control.reduced_model import current_for, flow_for, pressure_for, pressure_rate_for
from hydromj.control.second_order import accelerations, held_step, held_transitions
from hydromj.hydraulics.jit import jitable

# The parameter row.
P_M, P_B, P_K, P_BF, P_KF = range(5)  # eq. 19: M_d, B_d, K_d, B_f, K_f
P_STEP, P_HALF = 5, 11  # eq. 19's [Φ | Γ] over a tick and half a tick (6 each)
P_TORQUE_M, P_TORQUE_B, P_TORQUE_K, P_TORQUE_STEP = 17, 18, 19, 20  # the τ̇_e filter (+6)
P_KP, P_KV, P_KPL, P_WASHOUT, P_LIMIT = 26, 27, 28, 29, 30  # eq. 23, its washout, ±i_max
P_ROBUST, P_SLOW_BLEND, P_SLOW_GAIN, P_PERIOD = 31, 32, 33, 34
P_SIZE = 35

# The state row.
S_X, S_V, S_Z, S_Z_RATE, S_LOWPASS, S_FREE_X, S_FREE_V, S_SLOW, S_STARTED = range(9)
S_SIZE = 9
STATE_NAMES = (
    "theta_imp_rad",
    "omega_imp_rad_s",
    "torque_filtered_nm",
    "torque_rate_filtered_nm_s",
    "pressure_washout_lowpass_pa",
    "theta_ff_rad",
    "omega_ff_rad_s",
    "torque_slow_nm",
)
"""The carried state in SI units (the last three: the robust variant's θ_I^free and the
slow torque that drives it; unused by the paper's variant)."""

SIGNAL_NAMES = (
    "theta_des_rad",
    "theta_imp_rad",
    "omega_imp_rad_s",
    "load_pressure_ref_pa",
    "current_ff_a",
    "current_fb_a",
    "current_unsaturated_a",
)
"""The signals a tick writes to ``out``: θ_d, θ_I, θ̇_I, P_LI, i_ff, i_fb, i_ff + i_fb."""


def parameter_row(
    impedance: ImpedanceParams, gains: FeedbackGains, period_s: float, robust: bool
) -> tuple[float, ...]:
    """The tick's parameter row for a controller run every ``period_s`` [s]."""
    p = impedance
    step, half = held_transitions(p.inertia_kg_m2, p.damping_nm_s_rad, p.stiffness_nm_rad, period_s)
    torque = torque_rate_filter(p.torque_rate_cutoff_hz, period_s)
    corner = 2.0 * math.pi * p.feedforward_torque_cutoff_hz
    row = (
        p.inertia_kg_m2,
        p.damping_nm_s_rad,
        p.stiffness_nm_rad,
        p.torque_rate_gain_s,
        p.torque_gain,
        *step.ravel().tolist(),
        *half.ravel().tolist(),
        torque.mass,
        torque.damping,
        torque.stiffness,
        *torque.step,
        gains.kp_a_per_rad,
        gains.kv_a_s_per_rad,
        gains.kpl_a_per_pa,
        washout_blend(gains, period_s),
        gains.current_limit_a,
        1.0 if robust else 0.0,
        1.0 - math.exp(-corner * period_s),
        corner,
        period_s,
    )
    assert len(row) == P_SIZE
    return tuple(float(value) for value in row)


@jitable
def filter_tick(p, s, desired, torque_desired, theta, omega, tau):
    """Eq. 19's part of a tick for one axis: the filters started (the first tick, at the
    joint's state), advanced a tick in ``s``; returns θ_I, θ̇_I, θ̈_I now, the feed-forward's
    motion half a tick on (θ_I there, and the θ̇, θ̈, jerk of θ_I or, robust, θ_I^free) and the
    filtered torque rate. ``p`` is :func:`parameter_row`; the arm's controller runs it per
    joint or task axis and takes the rigid-body terms from its own model."""
    robust = p[P_ROBUST] != 0.0
    if s[S_STARTED] == 0.0:  # a bumpless start
        s[S_X], s[S_V], s[S_Z], s[S_Z_RATE] = theta, omega, tau, 0.0
        if robust:
            s[S_FREE_X], s[S_FREE_V], s[S_SLOW] = theta, omega, tau
        s[S_STARTED] = 1.0
    # τ̇_e and τ̈_e from the torque filter, then the filter a tick on.
    z, z_rate = s[S_Z], s[S_Z_RATE]
    rate = z_rate
    rate2 = accelerations(p[P_TORQUE_M], p[P_TORQUE_B], p[P_TORQUE_K], z, z_rate, tau, 0.0)[0]
    s[S_Z], s[S_Z_RATE] = held_step(p, P_TORQUE_STEP, z, z_rate, tau)
    # Eq. 19: θ_I now (feedback) and half a tick on (feed-forward), then a tick on.
    m, b, k = p[P_M], p[P_B], p[P_K]
    u, u_rate = filter_input(m, b, k, p[P_BF], p[P_KF], desired, tau, rate, rate2, torque_desired)
    x, v = s[S_X], s[S_V]
    a = accelerations(m, b, k, x, v, u, u_rate)[0]
    x_mid, v_mid = held_step(p, P_HALF, x, v, u)
    a_mid, j_mid = accelerations(m, b, k, x_mid, v_mid, u, u_rate)
    s[S_X], s[S_V] = held_step(p, P_STEP, x, v, u)
    if robust:  # the feed-forward's motion from θ_I^free, driven by the slow torque
        slow = s[S_SLOW]
        slow_rate = p[P_SLOW_GAIN] * (tau - slow)
        s[S_SLOW] = slow + p[P_SLOW_BLEND] * (tau - slow)
        u_free, u_free_rate = filter_input(
            m, b, k, p[P_BF], p[P_KF], desired, slow, slow_rate, 0.0, torque_desired
        )
        fx, fv = s[S_FREE_X], s[S_FREE_V]
        fx_mid, v_mid = held_step(p, P_HALF, fx, fv, u_free)
        a_mid, j_mid = accelerations(m, b, k, fx_mid, v_mid, u_free, u_free_rate)
        s[S_FREE_X], s[S_FREE_V] = held_step(p, P_STEP, fx, fv, u_free)
        # the gravity term stays at θ_I's midpoint (x_mid)
    return x, v, a, x_mid, v_mid, a_mid, j_mid, rate


@jitable
def impedance_tick(p, r, s, desired, torque_desired, measurement, out) -> float:
    """One tick: the valve current [A] for ``measurement`` (time, θ, θ̇, P1, P2, τ_e in SI);
    ``s`` advances in place and ``out`` receives the signals of :data:`SIGNAL_NAMES`.

    ``p`` is :func:`parameter_row`, ``r`` the reduced model's row, ``desired`` the setpoint
    (θ_d and three derivatives) and ``torque_desired`` τ_d with two rates, both at the
    measurement's time. The first tick starts the filters at the joint's state.
    """
    theta, omega = measurement[1], measurement[2]
    load_pressure = measurement[3] - measurement[4]
    tau = measurement[5]
    x, v, a, x_mid, v_mid, a_mid, j_mid, rate = filter_tick(
        p, s, desired, torque_desired, theta, omega, tau
    )
    p_ref = pressure_for(r, x, v, a, tau)
    # Feed-forward at mid-tick (the held current's mean), τ_e extrapolated there.
    tau_mid = tau + 0.5 * p[P_PERIOD] * rate
    p_mid = pressure_for(r, x_mid, v_mid, a_mid, tau_mid)
    p_mid_rate = pressure_rate_for(r, x_mid, v_mid, a_mid, j_mid, rate)
    i_ff = current_for(r, flow_for(r, v_mid, p_mid, p_mid_rate), p_mid)
    i_fb, s[S_LOWPASS] = feedback_current(
        p[P_KP],
        p[P_KV],
        p[P_KPL],
        p[P_WASHOUT],
        s[S_LOWPASS],
        x - theta,
        v - omega,
        p_ref - load_pressure,
    )
    raw = i_ff + i_fb
    out[0], out[1], out[2], out[3] = desired[0], x, v, p_ref
    out[4], out[5], out[6] = i_ff, i_fb, raw
    return saturate(raw, p[P_LIMIT])
