"""Desired joint trajectories theta_d(t) with their first two derivatives."""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple, Protocol

from hydromj.errors import ParameterError
from hydromj.params import param, validate


class Setpoint(NamedTuple):
    """Desired angle [rad] and its first three derivatives at one instant (the jerk feeds the
    rate of the feed-forward load pressure)."""

    angle_rad: float
    velocity_rad_s: float
    acceleration_rad_s2: float
    jerk_rad_s3: float = 0.0


class Trajectory(Protocol):
    """Anything that gives a :class:`Setpoint` at a time [s]."""

    def __call__(self, time_s: float) -> Setpoint: ...


def _blend(a: float, b: float, s: float, duration_s: float) -> Setpoint:
    """A cycloidal move from ``a`` to ``b`` at phase ``s`` ∈ [0, 1] of ``duration_s``: zero
    velocity and acceleration at both ends."""
    w = 2.0 * math.pi
    span, t = b - a, duration_s
    return Setpoint(
        a + span * (s - math.sin(w * s) / w),
        span / t * (1.0 - math.cos(w * s)),
        span / t**2 * w * math.sin(w * s),
        span / t**3 * w**2 * math.cos(w * s),
    )


@dataclasses.dataclass(frozen=True)
class Step:
    """A step of ``amplitude_rad`` at ``start_s``; its derivatives are taken as zero
    (a set-point change, as in the paper's §5.1, not an impulse)."""

    amplitude_rad: float = param(0.4, "rad", -3.0, 3.0, "paper §5.1: 0.4 rad step")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time of the step")

    def __post_init__(self) -> None:
        validate(self)

    def __call__(self, time_s: float) -> Setpoint:
        return Setpoint(self.amplitude_rad if time_s >= self.start_s else 0.0, 0.0, 0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class _Rise:
    """A rise 0 → ``amplitude_rad`` over ``rise_time_s`` from ``start_s``, then a hold; the
    subclass gives its shape over the phase ``s`` ∈ (0, 1)."""

    amplitude_rad: float = param(0.3, "rad", -3.0, 3.0, "paper §5.2: 0.3 rad")
    rise_time_s: float = param(1.0, "s", 1e-3, 1e6, "paper §5.2: 1 s")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time the rise begins")

    def __post_init__(self) -> None:
        validate(self)

    def __call__(self, time_s: float) -> Setpoint:
        s = (time_s - self.start_s) / self.rise_time_s
        if s <= 0.0:
            return Setpoint(0.0, 0.0, 0.0, 0.0)
        if s >= 1.0:
            return Setpoint(self.amplitude_rad, 0.0, 0.0, 0.0)
        return self._shape(s)

    def _shape(self, s: float) -> Setpoint:
        raise NotImplementedError


@dataclasses.dataclass(frozen=True)
class Cycloid(_Rise):
    """Cycloidal rise 0 -> ``amplitude_rad`` over ``rise_time_s`` from ``start_s``, with zero
    velocity and acceleration at both ends (paper §5.2):
    ``theta = A (s - sin(2 pi s) / (2 pi))``, ``s = (t - t0) / T``."""

    def _shape(self, s: float) -> Setpoint:
        return _blend(0.0, self.amplitude_rad, s, self.rise_time_s)


@dataclasses.dataclass(frozen=True)
class InOut:
    """Taps into the environment and out of it again: from rest at 0, a cycloidal move out
    to ``press_rad``, a hold, a move back to ``retract_rad``, a hold; ``taps`` times, then
    it stays retracted. With the press past the contact angle and the retract short of it,
    each tap makes contact and leaves it."""

    press_rad: float = param(0.3, "rad", -3.0, 3.0, "θ_d pressed: past θ_e (contact)")
    retract_rad: float = param(0.0, "rad", -3.0, 3.0, "θ_d retracted: short of θ_e (free)")
    taps: float = param(3.0, "1", 1.0, 1e4, "how many times it presses (a whole number)")
    move_time_s: float = param(0.3, "s", 1e-3, 1e4, "each move, out or back (cycloidal)")
    hold_time_s: float = param(0.2, "s", 0.0, 1e4, "each hold, pressed or retracted")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time the first move begins")

    def __post_init__(self) -> None:
        validate(self)
        if self.taps != int(self.taps):
            raise ParameterError(f"InOut.taps = {self.taps!r} must be a whole number")

    def pressed_until_s(self, duration_s: float) -> float:
        """The end of the last pressed hold within ``duration_s`` [s] (the run's end if no
        press completes in it): where a contact is settled, if it ever is."""
        period = 2.0 * (self.move_time_s + self.hold_time_s)
        for tap in range(int(self.taps) - 1, -1, -1):
            end = self.start_s + tap * period + self.move_time_s + self.hold_time_s
            if end <= duration_s:
                return end
        return duration_s

    def __call__(self, time_s: float) -> Setpoint:
        t = time_s - self.start_s
        if t <= 0.0:
            return Setpoint(0.0, 0.0, 0.0, 0.0)
        move, hold = self.move_time_s, self.hold_time_s
        period = 2.0 * (move + hold)
        tap = int(t // period)
        if tap >= self.taps:
            return Setpoint(self.retract_rad, 0.0, 0.0, 0.0)
        phase = t - tap * period
        start = 0.0 if tap == 0 else self.retract_rad
        if phase < move:
            return _blend(start, self.press_rad, phase / move, move)
        if phase < move + hold:
            return Setpoint(self.press_rad, 0.0, 0.0, 0.0)
        if phase < 2.0 * move + hold:
            return _blend(self.press_rad, self.retract_rad, (phase - move - hold) / move, move)
        return Setpoint(self.retract_rad, 0.0, 0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class Ramp(_Rise):
    """A straight ramp 0 → ``amplitude_rad`` over ``rise_time_s`` from ``start_s``, then a
    hold (velocity steps at both ends)."""

    def _shape(self, s: float) -> Setpoint:
        return Setpoint(self.amplitude_rad * s, self.amplitude_rad / self.rise_time_s, 0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class Sine:
    """``offset + A sin(2π f (t − t0))`` from ``start_s`` on (``offset`` before)."""

    amplitude_rad: float = param(0.1, "rad", -3.0, 3.0, "A")
    frequency_hz: float = param(1.0, "Hz", 0.0, 1e3, "f")
    offset_rad: float = param(0.0, "rad", -3.0, 3.0, "the angle it swings about")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time the swing begins")

    def __post_init__(self) -> None:
        validate(self)

    def __call__(self, time_s: float) -> Setpoint:
        t = time_s - self.start_s
        if t <= 0.0:
            return Setpoint(self.offset_rad, 0.0, 0.0, 0.0)
        w = 2.0 * math.pi * self.frequency_hz
        a = self.amplitude_rad
        return Setpoint(
            self.offset_rad + a * math.sin(w * t),
            a * w * math.cos(w * t),
            -a * w**2 * math.sin(w * t),
            -a * w**3 * math.cos(w * t),
        )


class TorqueSetpoint(NamedTuple):
    """Desired contact torque τ_d [N·m] that the link applies to the environment, with its
    first two derivatives [N·m/s, N·m/s²]."""

    torque_nm: float
    rate_nm_s: float = 0.0
    rate2_nm_s2: float = 0.0


class TorqueProfile(Protocol):
    """Anything that gives a :class:`TorqueSetpoint` at a time [s]."""

    def __call__(self, time_s: float) -> TorqueSetpoint: ...


@dataclasses.dataclass(frozen=True)
class ConstantTorque:
    """A desired contact torque that steps to ``torque_nm`` at ``start_s`` (paper §5.2: zero)."""

    torque_nm: float = param(0.0, "N·m", -1e4, 1e4, "paper §5.2: zero desired contact torque")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time the torque is asked for")

    def __post_init__(self) -> None:
        validate(self)

    def __call__(self, time_s: float) -> TorqueSetpoint:
        return TorqueSetpoint(self.torque_nm if time_s >= self.start_s else 0.0)


@dataclasses.dataclass(frozen=True)
class RampTorque:
    """A desired contact torque that ramps 0 → ``torque_nm`` over ``rise_time_s`` from
    ``start_s``, then holds."""

    torque_nm: float = param(1.0, "N·m", -1e4, 1e4, "the torque asked for at the end")
    rise_time_s: float = param(1.0, "s", 1e-3, 1e6, "duration of the ramp")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time the ramp begins")

    def __post_init__(self) -> None:
        validate(self)

    def __call__(self, time_s: float) -> TorqueSetpoint:
        s = (time_s - self.start_s) / self.rise_time_s
        if s <= 0.0:
            return TorqueSetpoint(0.0)
        if s >= 1.0:
            return TorqueSetpoint(self.torque_nm)
        return TorqueSetpoint(self.torque_nm * s, self.torque_nm / self.rise_time_s)


TRAJECTORIES = {"step": Step, "cycloid": Cycloid, "in_out": InOut, "ramp": Ramp, "sine": Sine}
"""Built-in trajectory kinds by name."""
TORQUE_PROFILES = {"constant": ConstantTorque, "ramp": RampTorque}
"""Built-in desired contact torque (τ_d) kinds by name: a constant (a step at ``start_s``)
or a ramp."""


def settled_time_s(trajectory, duration_s: float) -> float:
    """The instant [s] whose setpoint a settled contact holds: the end of the run, or for
    taps the end of the last pressed hold (a run of taps ends retracted)."""
    pressed = getattr(trajectory, "pressed_until_s", None)
    return pressed(duration_s) if pressed is not None else duration_s
