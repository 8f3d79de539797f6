"""Desired joint trajectories theta_d(t) with their first two derivatives."""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple, Protocol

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
class Cycloid:
    """Cycloidal rise 0 -> ``amplitude_rad`` over ``rise_time_s`` from ``start_s``, with zero
    velocity and acceleration at both ends (paper §5.2):
    ``theta = A (s - sin(2 pi s) / (2 pi))``, ``s = (t - t0) / T``."""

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
        a, t = self.amplitude_rad, self.rise_time_s
        w = 2.0 * math.pi
        return Setpoint(
            a * (s - math.sin(w * s) / w),
            a / t * (1.0 - math.cos(w * s)),
            a / t**2 * w * math.sin(w * s),
            a / t**3 * w**2 * math.cos(w * s),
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


TRAJECTORIES = {"step": Step, "cycloid": Cycloid}
"""Built-in trajectory kinds by name."""
