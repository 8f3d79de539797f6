"""What a controller sees each tick and what it returns."""

from __future__ import annotations

from typing import NamedTuple, Protocol

from hydromj.hydraulics.jit import jitable


class Measurement(NamedTuple):
    """Sensor readings at one controller tick, SI units."""

    time_s: float
    angle_rad: float  # link angle theta
    velocity_rad_s: float  # link angular velocity
    p1_pa: float  # chamber 1 pressure
    p2_pa: float  # chamber 2 pressure
    contact_torque_nm: float  # tau_e: torque the environment applies to the link


class ControlOutput(NamedTuple):
    """The valve current to apply [A] and the controller's internal signals for the traces."""

    current_a: float
    signals: tuple[float, ...]


class Controller(Protocol):
    """A fixed-rate controller: ``signal_names`` label ``ControlOutput.signals``; ``reset``
    gives the period [s] it will be called at, before the first ``update``."""

    signal_names: tuple[str, ...]

    def reset(self, period_s: float) -> None: ...

    def update(self, measurement: Measurement) -> ControlOutput: ...


@jitable
def pd_law(
    position_gain: float,
    velocity_gain: float,
    reference: float,
    position: float,
    reference_rate: float,
    rate: float,
) -> float:
    """``K_p (x_ref − x) + K_v (v_ref − v)`` before saturation: the law of every position
    servo, the elbow's PD servo on θ [rad] (:func:`~hydromj.control.pd_servo.pd_tick`) and a
    circuit's servo on each actuator's travel [m or rad]
    (:func:`~hydromj.control.waypoints.servo_current`)."""
    return position_gain * (reference - position) + velocity_gain * (reference_rate - rate)


@jitable
def saturate(current_a: float, limit_a: float) -> float:
    """Clamp a current to ``[-limit_a, limit_a]`` [A] (a NaN stays NaN)."""
    if current_a < -limit_a:
        return -limit_a
    if current_a > limit_a:
        return limit_a
    return current_a
