"""Desired joint trajectories theta_d(t) with their first two derivatives."""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any, NamedTuple, Protocol

from hydromj.errors import ParameterError
from hydromj.hydraulics.jit import jitable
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


# Each kind's setpoint is a jitable function of its parameter row (the dataclass's fields in
# order, ``row``) and the time, returning (θ, θ̇, θ̈, θ⃛): the classes call it on the
# plain path, the compiled loop through :func:`setpoint`, so both follow one source. Powers
# are written as products: numba multiplies where Python calls pow(), an ulp apart.
@jitable
def _blend(a: float, b: float, s: float, duration_s: float) -> tuple[float, float, float, float]:
    """A cycloidal move from ``a`` to ``b`` at phase ``s`` ∈ [0, 1] of ``duration_s``: zero
    velocity and acceleration at both ends."""
    w = 2.0 * math.pi
    span, t = b - a, duration_s
    return (
        a + span * (s - math.sin(w * s) / w),
        span / t * (1.0 - math.cos(w * s)),
        span / (t * t) * w * math.sin(w * s),
        span / (t * t * t) * (w * w) * math.cos(w * s),
    )


@jitable
def step_setpoint(p, time_s: float) -> tuple[float, float, float, float]:
    """:class:`Step` (``p`` = amplitude, start)."""
    return (p[0] if time_s >= p[1] else 0.0, 0.0, 0.0, 0.0)


@jitable
def rise_setpoint(p, time_s: float, cycloidal: bool) -> tuple[float, float, float, float]:
    """:class:`Cycloid` or :class:`Ramp` (``p`` = amplitude, rise time, start)."""
    amplitude, rise, start = p[0], p[1], p[2]
    s = (time_s - start) / rise
    if s <= 0.0:
        return (0.0, 0.0, 0.0, 0.0)
    if s >= 1.0:
        return (amplitude, 0.0, 0.0, 0.0)
    if cycloidal:
        return _blend(0.0, amplitude, s, rise)
    return (amplitude * s, amplitude / rise, 0.0, 0.0)


@jitable
def in_out_setpoint(p, time_s: float) -> tuple[float, float, float, float]:
    """:class:`InOut` (``p`` = press, retract, taps, move time, hold time, start)."""
    press, retract, taps, move, hold, start = p[0], p[1], p[2], p[3], p[4], p[5]
    t = time_s - start
    if t <= 0.0:
        return (0.0, 0.0, 0.0, 0.0)
    period = 2.0 * (move + hold)
    tap = int(t // period)
    if tap >= taps:
        return (retract, 0.0, 0.0, 0.0)
    phase = t - tap * period
    begin = 0.0 if tap == 0 else retract
    if phase < move:
        return _blend(begin, press, phase / move, move)
    if phase < move + hold:
        return (press, 0.0, 0.0, 0.0)
    if phase < 2.0 * move + hold:
        return _blend(press, retract, (phase - move - hold) / move, move)
    return (retract, 0.0, 0.0, 0.0)


@jitable
def sine_setpoint(p, time_s: float) -> tuple[float, float, float, float]:
    """:class:`Sine` (``p`` = amplitude, frequency, offset, start)."""
    amplitude, frequency, offset, start = p[0], p[1], p[2], p[3]
    t = time_s - start
    if t <= 0.0:
        return (offset, 0.0, 0.0, 0.0)
    w = 2.0 * math.pi * frequency
    a = amplitude
    return (
        offset + a * math.sin(w * t),
        a * w * math.cos(w * t),
        -a * (w * w) * math.sin(w * t),
        -a * (w * w * w) * math.cos(w * t),
    )


class _Row:
    """A built-in kind's parameter row: its fields in order, as floats (computed once)."""

    @functools.cached_property
    def row(self) -> tuple[float, ...]:
        return tuple(float(getattr(self, f.name)) for f in dataclasses.fields(self))


@dataclasses.dataclass(frozen=True)
class Step(_Row):
    """A step of ``amplitude_rad`` at ``start_s``; its derivatives are taken as zero
    (a set-point change, as in the paper's §5.1, not an impulse)."""

    amplitude_rad: float = param(0.4, "rad", -3.0, 3.0, "paper §5.1: 0.4 rad step")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time of the step")

    def __post_init__(self) -> None:
        validate(self)

    def __call__(self, time_s: float) -> Setpoint:
        return Setpoint(*step_setpoint(self.row, time_s))


@dataclasses.dataclass(frozen=True)
class _Rise(_Row):
    """A rise 0 → ``amplitude_rad`` over ``rise_time_s`` from ``start_s``, then a hold; the
    subclass gives its shape over the phase ``s`` ∈ (0, 1)."""

    amplitude_rad: float = param(0.3, "rad", -3.0, 3.0, "paper §5.2: 0.3 rad")
    rise_time_s: float = param(1.0, "s", 1e-3, 1e6, "paper §5.2: 1 s")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time the rise begins")

    def __post_init__(self) -> None:
        validate(self)

    cycloidal = False

    def __call__(self, time_s: float) -> Setpoint:
        return Setpoint(*rise_setpoint(self.row, time_s, self.cycloidal))


@dataclasses.dataclass(frozen=True)
class Cycloid(_Rise):
    """Cycloidal rise 0 -> ``amplitude_rad`` over ``rise_time_s`` from ``start_s``, with zero
    velocity and acceleration at both ends (paper §5.2):
    ``theta = A (s - sin(2 pi s) / (2 pi))``, ``s = (t - t0) / T``."""

    cycloidal = True


@dataclasses.dataclass(frozen=True)
class InOut(_Row):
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
        return Setpoint(*in_out_setpoint(self.row, time_s))


@dataclasses.dataclass(frozen=True)
class Ramp(_Rise):
    """A straight ramp 0 → ``amplitude_rad`` over ``rise_time_s`` from ``start_s``, then a
    hold (velocity steps at both ends)."""


@dataclasses.dataclass(frozen=True)
class Sine(_Row):
    """``offset + A sin(2π f (t − t0))`` from ``start_s`` on (``offset`` before)."""

    amplitude_rad: float = param(0.1, "rad", -3.0, 3.0, "A")
    frequency_hz: float = param(1.0, "Hz", 0.0, 1e3, "f")
    offset_rad: float = param(0.0, "rad", -3.0, 3.0, "the angle it swings about")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time the swing begins")

    def __post_init__(self) -> None:
        validate(self)

    def __call__(self, time_s: float) -> Setpoint:
        return Setpoint(*sine_setpoint(self.row, time_s))


class TorqueSetpoint(NamedTuple):
    """Desired contact torque τ_d [N·m] that the link applies to the environment, with its
    first two derivatives [N·m/s, N·m/s²]."""

    torque_nm: float
    rate_nm_s: float = 0.0
    rate2_nm_s2: float = 0.0


class TorqueProfile(Protocol):
    """Anything that gives a :class:`TorqueSetpoint` at a time [s]."""

    def __call__(self, time_s: float) -> TorqueSetpoint: ...


@jitable
def constant_torque(p, time_s: float) -> tuple[float, float, float]:
    """:class:`ConstantTorque` (``p`` = torque, start): (τ_d, τ̇_d, τ̈_d)."""
    return (p[0] if time_s >= p[1] else 0.0, 0.0, 0.0)


@jitable
def ramp_torque(p, time_s: float) -> tuple[float, float, float]:
    """:class:`RampTorque` (``p`` = torque, rise time, start)."""
    torque, rise, start = p[0], p[1], p[2]
    s = (time_s - start) / rise
    if s <= 0.0:
        return (0.0, 0.0, 0.0)
    if s >= 1.0:
        return (torque, 0.0, 0.0)
    return (torque * s, torque / rise, 0.0)


@dataclasses.dataclass(frozen=True)
class ConstantTorque(_Row):
    """A desired contact torque that steps to ``torque_nm`` at ``start_s`` (paper §5.2: zero)."""

    torque_nm: float = param(0.0, "N·m", -1e4, 1e4, "paper §5.2: zero desired contact torque")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time the torque is asked for")

    def __post_init__(self) -> None:
        validate(self)

    def __call__(self, time_s: float) -> TorqueSetpoint:
        return TorqueSetpoint(*constant_torque(self.row, time_s))


@dataclasses.dataclass(frozen=True)
class RampTorque(_Row):
    """A desired contact torque that ramps 0 → ``torque_nm`` over ``rise_time_s`` from
    ``start_s``, then holds."""

    torque_nm: float = param(1.0, "N·m", -1e4, 1e4, "the torque asked for at the end")
    rise_time_s: float = param(1.0, "s", 1e-3, 1e6, "duration of the ramp")
    start_s: float = param(0.0, "s", 0.0, 1e6, "time the ramp begins")

    def __post_init__(self) -> None:
        validate(self)

    def __call__(self, time_s: float) -> TorqueSetpoint:
        return TorqueSetpoint(*ramp_torque(self.row, time_s))


TRAJECTORY_CODES = {Step: 0, Cycloid: 1, Ramp: 2, InOut: 3, Sine: 4}
"""The compiled loop's number for each built-in trajectory class (:func:`setpoint`)."""
TORQUE_CODES = {ConstantTorque: 0, RampTorque: 1}
"""The compiled loop's number for each built-in torque profile class (:func:`torque_setpoint`)."""


@jitable
def setpoint(code: int, p, time_s: float) -> tuple[float, float, float, float]:
    """The setpoint of the built-in trajectory numbered ``code`` (:data:`TRAJECTORY_CODES`)
    with parameter row ``p`` at ``time_s`` [s]; NaNs for an unknown code."""
    if code == 0:
        return step_setpoint(p, time_s)
    if code == 1:
        return rise_setpoint(p, time_s, True)
    if code == 2:
        return rise_setpoint(p, time_s, False)
    if code == 3:
        return in_out_setpoint(p, time_s)
    if code == 4:
        return sine_setpoint(p, time_s)
    return (math.nan, math.nan, math.nan, math.nan)


@jitable
def torque_setpoint(code: int, p, time_s: float) -> tuple[float, float, float]:
    """τ_d and its rates of the built-in profile numbered ``code`` (:data:`TORQUE_CODES`)."""
    if code == 0:
        return constant_torque(p, time_s)
    if code == 1:
        return ramp_torque(p, time_s)
    return (math.nan, math.nan, math.nan)


TRAJECTORIES = {"step": Step, "cycloid": Cycloid, "in_out": InOut, "ramp": Ramp, "sine": Sine}
"""Built-in trajectory kinds by name."""
TORQUE_PROFILES = {"constant": ConstantTorque, "ramp": RampTorque}
"""Built-in desired contact torque (τ_d) kinds by name: a constant (a step at ``start_s``)
or a ramp."""


def moves_until_s(setpoints: Any) -> float:
    """When a built-in trajectory or torque profile stops changing [s]: a step's start, a
    rise's or ramp's end, the last retraction of taps; ``inf`` for a sine that swings and
    for a kind not built in (it may move for ever)."""
    if isinstance(setpoints, Step | ConstantTorque):
        return setpoints.start_s
    if isinstance(setpoints, _Rise | RampTorque):
        return setpoints.start_s + setpoints.rise_time_s
    if isinstance(setpoints, InOut):
        period = 2.0 * (setpoints.move_time_s + setpoints.hold_time_s)
        return setpoints.start_s + setpoints.taps * period - setpoints.hold_time_s
    if isinstance(setpoints, Sine) and (
        setpoints.amplitude_rad == 0.0 or setpoints.frequency_hz == 0.0
    ):
        return setpoints.start_s
    return math.inf


def settled_time_s(trajectory, duration_s: float) -> float:
    """The instant [s] whose setpoint a settled contact holds: the end of the run, or for
    taps the end of the last pressed hold (a run of taps ends retracted)."""
    pressed = getattr(trajectory, "pressed_until_s", None)
    return pressed(duration_s) if pressed is not None else duration_s
