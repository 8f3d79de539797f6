"""The plain joint PD position servo on valve current (the "manufacturer's controller")."""

from __future__ import annotations

import dataclasses

from hydromj.control.base import ControlOutput, Measurement, saturate
from hydromj.control.trajectories import Trajectory
from hydromj.params import param, validate


@dataclasses.dataclass(frozen=True)
class PDGains:
    """Gains of ``i = sat(K_p (theta_d - theta) + K_v (omega_d - omega), ±i_max)``."""

    kp_a_per_rad: float = param(7.0, "A/rad", 0.0, 1e4, "paper §5.1: K_p = 7")
    kv_a_s_per_rad: float = param(0.2, "A·s/rad", 0.0, 1e3, "paper §5.1: K_v = 0.2")
    current_limit_a: float = param(1.0, "A", 1e-3, 100.0, "paper §2.2: ±1 A")

    def __post_init__(self) -> None:
        validate(self)


class PDServo:
    """Tracks ``trajectory`` with joint PD feedback; signals: desired angle, unsaturated current."""

    signal_names = ("theta_des_rad", "omega_des_rad_s", "current_unsaturated_a")

    def __init__(self, trajectory: Trajectory, gains: PDGains | None = None) -> None:
        self.trajectory = trajectory
        self.gains = gains or PDGains()

    def reset(self, period_s: float) -> None:
        """Stateless: nothing to reset."""

    def update(self, measurement: Measurement) -> ControlOutput:
        target = self.trajectory(measurement.time_s)
        g = self.gains
        raw = g.kp_a_per_rad * (target.angle_rad - measurement.angle_rad) + g.kv_a_s_per_rad * (
            target.velocity_rad_s - measurement.velocity_rad_s
        )
        current = saturate(raw, g.current_limit_a)
        return ControlOutput(current, (target.angle_rad, target.velocity_rad_s, raw))
