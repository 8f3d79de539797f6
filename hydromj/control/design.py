"""Impedance-parameter selection for contact (paper eqs. 16-18).

In contact with a stationary environment of stiffness ``K_e`` and constant desired torque,
eq. 15 has the characteristic polynomial (eq. 16)

    F(s) = M_d s² + (B_d + B_f K_e) s + (K_d + K_f K_e),

which is non-oscillatory (critically or over-damped) when (eq. 17, expanded as eq. 18)

    (B_d + B_f K_e)² ≥ 4 M_d (K_d + K_f K_e).

Over a range ``K_e ∈ [k_min, k_max]`` the smallest damping that satisfies it is
``B_d* = max_K (2 √(M_d (K_d + K_f K_e)) − B_f K_e)``; the bracket is concave in ``K_e``, so the
maximum is at an end of the range or at its one stationary point.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.errors import ParameterError


class ContactDesign(NamedTuple):
    """What eq. 18 says about an impedance over an environment-stiffness range."""

    non_oscillatory: bool
    min_damping_nm_s_rad: float  # smallest B_d that makes the whole range non-oscillatory
    worst_stiffness_nm_rad: float  # the K_e where the margin of eq. 18 is smallest
    worst_damping_ratio: float  # damping ratio of eq. 16 at that K_e


def eq18_margin(p: ImpedanceParams, env_stiffness_nm_rad: float) -> float:
    """Left side of eq. 18 [(N·m·s/rad)²]: ≥ 0 means non-oscillatory at this ``K_e``."""
    m, b, k = p.inertia_kg_m2, p.damping_nm_s_rad, p.stiffness_nm_rad
    bf, kf, ke = p.torque_rate_gain_s, p.torque_gain, env_stiffness_nm_rad
    return bf**2 * ke**2 + (2 * b * bf - 4 * m * kf) * ke + (b**2 - 4 * m * k)


def contact_damping_ratio(p: ImpedanceParams, env_stiffness_nm_rad: float) -> float:
    """Damping ratio of eq. 16: ``(B_d + B_f K_e) / (2 √(M_d (K_d + K_f K_e)))``."""
    ke = env_stiffness_nm_rad
    stiffness = p.stiffness_nm_rad + p.torque_gain * ke
    if stiffness <= 0:
        return math.inf
    return (p.damping_nm_s_rad + p.torque_rate_gain_s * ke) / (
        2.0 * math.sqrt(p.inertia_kg_m2 * stiffness)
    )


def _needed_damping(p: ImpedanceParams, ke: float) -> float:
    return 2.0 * math.sqrt(p.inertia_kg_m2 * (p.stiffness_nm_rad + p.torque_gain * ke)) - (
        p.torque_rate_gain_s * ke
    )


def design_contact(
    p: ImpedanceParams, min_stiffness_nm_rad: float, max_stiffness_nm_rad: float | None = None
) -> ContactDesign:
    """Check eq. 18 for every ``K_e`` in ``[min, max]`` [N·m/rad] and give the smallest B_d."""
    k_lo = min_stiffness_nm_rad
    k_hi = k_lo if max_stiffness_nm_rad is None else max_stiffness_nm_rad
    if not (math.isfinite(k_lo) and math.isfinite(k_hi) and 0 <= k_lo <= k_hi):
        raise ParameterError(
            f"environment stiffness range [{k_lo!r}, {k_hi!r}] N·m/rad must be finite with "
            "0 <= min <= max"
        )
    candidates = [k_lo, k_hi]
    m, kd, bf, kf = p.inertia_kg_m2, p.stiffness_nm_rad, p.torque_rate_gain_s, p.torque_gain
    if bf > 0 and kf > 0:
        stationary = (m * kf**2 / bf**2 - kd) / kf
        if k_lo < stationary < k_hi:
            candidates.append(stationary)
    needed = max(max(_needed_damping(p, ke) for ke in candidates), 0.0)
    # The margin of eq. 18 is a convex quadratic in K_e: its minimum is at an end or vertex.
    margins = [k_lo, k_hi]
    if bf > 0:
        vertex = -(2 * p.damping_nm_s_rad * bf - 4 * m * kf) / (2 * bf**2)
        if k_lo < vertex < k_hi:
            margins.append(vertex)
    worst = min(margins, key=lambda ke: eq18_margin(p, ke))
    return ContactDesign(
        non_oscillatory=all(eq18_margin(p, ke) >= 0 for ke in margins),
        min_damping_nm_s_rad=needed,
        worst_stiffness_nm_rad=worst,
        worst_damping_ratio=contact_damping_ratio(p, worst),
    )


def settled_contact_torque(
    p: ImpedanceParams,
    env_stiffness_nm_rad: float,
    env_angle_rad: float,
    desired_angle_rad: float,
    desired_torque_nm: float = 0.0,
) -> float:
    """Torque [N·m] the link settles to apply to a wall ``K_e`` at ``θ_e`` when eq. 19 is
    tracked exactly with constant ``θ_d`` and ``τ_d`` (positive pushes towards +θ):
    ``K_e (K_d (θ_d − θ_e) + K_f τ_d) / (K_d + K_f K_e)``, or 0 if that leaves the wall."""
    ke, kd, kf = env_stiffness_nm_rad, p.stiffness_nm_rad, p.torque_gain
    push = kd * (desired_angle_rad - env_angle_rad) + kf * desired_torque_nm
    torque = ke * push / (kd + kf * ke)
    return max(torque, 0.0)


def contact_torque_response(
    p: ImpedanceParams, env_stiffness_nm_rad: float, frequency_hz: float
) -> complex:
    """τ_e / φ at ``frequency_hz``: the contact torque [N·m] per radian of motion φ of a
    stiff environment (``K_e``) that the link presses on, when the joint follows eq. 19's
    θ_I exactly (constant θ_d and τ_d):

        τ_e/φ = K_e (M_d s² + B_d s + K_d) / (M_d s² + (B_d + B_f K_e) s + K_d + K_f K_e).

    At zero frequency it is the stiffness felt through the impedance, K_e K_d/(K_d + K_f K_e).
    """
    s = 2j * math.pi * frequency_hz
    m, b, k = p.inertia_kg_m2, p.damping_nm_s_rad, p.stiffness_nm_rad
    ke = env_stiffness_nm_rad
    impedance = m * s**2 + b * s + k
    return ke * impedance / (impedance + ke * (p.torque_rate_gain_s * s + p.torque_gain))


IMPACT_STEP_S = 1e-4
"""Step of the impact prediction's RK4 [s]: eq. 19's fast pole (B_d/M_d = 700 s⁻¹ for the
§5.2 set) times it is 0.07, far inside RK4's stable region."""


def predicted_contact(
    p: ImpedanceParams,
    env_stiffness_nm_rad: float,
    env_angle_rad: float,
    trajectory,
    desired_torque,
    duration_s: float,
    start_angle_rad: float | None = None,
) -> dict[str, float]:
    """The contact when the joint follows eq. 19's θ_I exactly into a linear wall ``K_e`` at
    ``θ_e`` (``trajectory(t)``: a setpoint, ``desired_torque(t)``: τ_d), over ``duration_s``,
    θ_I starting at rest at ``start_angle_rad`` [rad] (where the run starts: the controller
    starts its filter at the first measurement; None: at ``θ_d(0)``): the peak torque on the
    wall [N·m] and when [s], the torque at the end [N·m]. The impact's overshoot is this
    filter's own response to the approach (its B_d θ̇_d and M_d θ̈_d terms), whatever the
    actuator does. (Started at θ_d(0), a step 0.3 rad past the wall was predicted to peak at
    33.89 N·m at once where the run peaks at 3.23 N·m; from the run's start, 3.03 N·m.)"""
    m, b, k = p.inertia_kg_m2, p.damping_nm_s_rad, p.stiffness_nm_rad
    kf, bf, ke, te = p.torque_gain, p.torque_rate_gain_s, env_stiffness_nm_rad, env_angle_rad

    def rate(t: float, x: float, v: float) -> tuple[float, float]:
        d = trajectory(t)
        tau_d = desired_torque(t).torque_nm
        touching = x > te
        tau_e = -ke * (x - te) if touching else 0.0
        tau_e_rate = -ke * v if touching else 0.0
        force = m * d.acceleration_rad_s2 + b * d.velocity_rad_s + k * d.angle_rad
        force += bf * tau_e_rate + kf * (tau_e + tau_d)
        return v, (force - b * v - k * x) / m

    steps = max(1, round(duration_s / IMPACT_STEP_S))
    h = duration_s / steps
    start = trajectory(0.0).angle_rad if start_angle_rad is None else start_angle_rad
    x, v, peak, peak_t = start, 0.0, 0.0, 0.0
    for n in range(steps):
        t = n * h
        k1 = rate(t, x, v)
        k2 = rate(t + h / 2, x + h / 2 * k1[0], v + h / 2 * k1[1])
        k3 = rate(t + h / 2, x + h / 2 * k2[0], v + h / 2 * k2[1])
        k4 = rate(t + h, x + h * k3[0], v + h * k3[1])
        x += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        torque = ke * (x - te) if x > te else 0.0
        if torque > peak:
            peak, peak_t = torque, t + h
    return {
        "peak_torque_nm": peak,
        "peak_time_s": peak_t,
        "final_torque_nm": ke * (x - te) if x > te else 0.0,
    }
