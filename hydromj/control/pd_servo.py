"""The plain joint PD position servo on valve current (the "manufacturer's controller")."""

from __future__ import annotations

import dataclasses

from hydromj.control.base import ControlOutput, Measurement, pd_law, saturate
from hydromj.control.trajectories import Trajectory
from hydromj.hydraulics.jit import jitable
from hydromj.params import param, validate


@dataclasses.dataclass(frozen=True)
class PDGains:
    """Gains of ``i = sat(K_p (theta_d - theta) + K_v (omega_d - omega), ±i_max)``."""

    kp_a_per_rad: float = param(7.0, "A/rad", 0.0, 1e4, "paper §5.1: K_p = 7")
    kv_a_s_per_rad: float = param(0.2, "A·s/rad", 0.0, 1e3, "paper §5.1: K_v = 0.2")
    current_limit_a: float = param(1.0, "A", 1e-3, 100.0, "paper §2.2: ±1 A")

    def __post_init__(self) -> None:
        validate(self)


@jitable
def pd_tick(gains, desired, measurement, out) -> float:
    """One tick of the servo: the valve current [A]; ``gains`` = (K_p, K_v, i_max), ``desired``
    θ_d and its rates, ``measurement`` (time, θ, θ̇, ...); ``out`` gets the three signals."""
    raw = pd_law(gains[0], gains[1], desired[0], measurement[1], desired[1], measurement[2])
    out[0], out[1], out[2] = desired[0], desired[1], raw
    return saturate(raw, gains[2])


class PDServo:
    """Tracks ``trajectory`` with joint PD feedback; signals: desired angle, unsaturated current."""

    signal_names = ("theta_des_rad", "omega_des_rad_s", "current_unsaturated_a")

    def __init__(self, trajectory: Trajectory, gains: PDGains | None = None) -> None:
        self.trajectory = trajectory
        self.gains = gains or PDGains()

    def reset(self, period_s: float) -> None:
        """Stateless: nothing to reset."""

    def update(self, measurement: Measurement) -> ControlOutput:
        signals = [0.0, 0.0, 0.0]
        current = pd_tick(self.row, self.trajectory(measurement.time_s), measurement, signals)
        return ControlOutput(current, tuple(signals))

    @property
    def row(self) -> tuple[float, float, float]:
        """The gains as :func:`pd_tick` reads them: (K_p, K_v, i_max)."""
        g = self.gains
        return (g.kp_a_per_rad, g.kv_a_s_per_rad, g.current_limit_a)
