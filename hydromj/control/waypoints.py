"""Waypoints and the position servo of a circuit's actuators, as jitable functions of
floats and flat arrays: the Python loop and the compiled one call these very functions
(every product written out, so both paths round alike).

Waypoints are ``(time [s], position)`` rows joined by minimum-jerk segments
(``10 s^3 - 15 s^4 + 6 s^5``), held before the first and after the last.
"""

from __future__ import annotations

import numpy as np

from hydromj.control.base import pd_law, saturate
from hydromj.hydraulics.jit import jitable


@jitable
def minimum_jerk(points: np.ndarray, t: float) -> tuple[float, float]:
    """Position and its rate [per s] at ``t`` along ``points`` (an ``(n, 2)`` array)."""
    n = points.shape[0]
    if t <= points[0, 0] or n == 1:
        return points[0, 1], 0.0
    if t >= points[n - 1, 0]:
        return points[n - 1, 1], 0.0
    k = 0
    while points[k + 1, 0] <= t:
        k += 1
    span = points[k + 1, 0] - points[k, 0]
    s = (t - points[k, 0]) / span
    s2 = s * s
    shape = s2 * s * (10.0 - 15.0 * s + 6.0 * s2)
    rest = 1.0 - s
    slope = 30.0 * s2 * rest * rest / span
    step = points[k + 1, 1] - points[k, 1]
    return points[k, 1] + step * shape, step * slope


@jitable
def servo_current(
    position_gain: float,
    velocity_gain: float,
    reference: float,
    position: float,
    reference_rate: float,
    rate: float,
    limit_a: float,
) -> float:
    """``K_p (x_ref - x) + K_v (v_ref - v)`` clipped to ``±limit_a`` [A]: the elbow's PD law
    (:func:`~hydromj.control.base.pd_law`) on an actuator's travel."""
    raw = pd_law(position_gain, velocity_gain, reference, position, reference_rate, rate)
    return saturate(raw, limit_a)


@jitable
def minimum_jerk_derivatives(points: np.ndarray, t: float) -> tuple[float, float, float, float]:
    """Position and its first three rates [per s, s², s³] at ``t`` along ``points`` (the
    impedance filters' setpoint: the jerk feeds the feed-forward's pressure rate)."""
    n = points.shape[0]
    if t <= points[0, 0] or n == 1:
        return points[0, 1], 0.0, 0.0, 0.0
    if t >= points[n - 1, 0]:
        return points[n - 1, 1], 0.0, 0.0, 0.0
    k = 0
    while points[k + 1, 0] <= t:
        k += 1
    span = points[k + 1, 0] - points[k, 0]
    s = (t - points[k, 0]) / span
    s2 = s * s
    rest = 1.0 - s
    step = points[k + 1, 1] - points[k, 1]
    shape = s2 * s * (10.0 - 15.0 * s + 6.0 * s2)
    slope = 30.0 * s2 * (rest * rest)
    curve = 60.0 * s * rest * (1.0 - 2.0 * s)
    jerk = 60.0 * (1.0 - 6.0 * s + 6.0 * s2)
    return (
        points[k, 1] + step * shape,
        step * slope / span,
        step * curve / (span * span),
        step * jerk / (span * span * span),
    )
