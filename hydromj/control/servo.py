"""Position servos on a machine's actuators, one per actuator along its waypoints: the
controller a circuit's run ticks (:class:`~hydromj.sim.machine_run.MachineRun`), with the
controllers' protocol (``reset``, ``update`` to currents, the state the design rule
differences). Its tick is the jitable :func:`~hydromj.control.waypoints.minimum_jerk` and
:func:`~hydromj.control.waypoints.servo_current`, which the compiled machine loop runs too."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from hydromj.control.waypoints import minimum_jerk, servo_current
from hydromj.params import param, validate


@dataclasses.dataclass(frozen=True)
class CylinderServoParams:
    """A position servo on each actuator: ``i = K_p (x_ref - x) + K_v (v_ref - v)``, clipped
    to the valve's rated current (a proportional valve makes the actuator a velocity source,
    so the position loop's crossover is ``K_p K_q / A``); a cylinder's gains per metre, a
    vane's per radian."""

    position_gain_a_per_m: float = param(
        0.15, "A/m", 0.0, 1e3, "full current (10 mA) at 67 mm error; the boom settles"
    )
    velocity_gain_a_s_per_m: float = param(
        0.0, "A·s/m", 0.0, 1e3, "none: 0.005 made the boom's stick and tool limit-cycle"
    )
    angle_gain_a_per_rad: float = param(
        2e-3, "A/rad", 0.0, 1e3, "full current (10 mA) at 5 rad: ~20 rad/s on a 1e-5 m^3/rad vane"
    )
    angular_velocity_gain_a_s_per_rad: float = param(
        0.0, "A·s/rad", 0.0, 1e3, "none, as for the cylinders"
    )

    def gains(self, kind: str) -> tuple[float, float]:
        """The position and velocity gains for an actuator of ``kind``."""
        if kind == "vane":
            return self.angle_gain_a_per_rad, self.angular_velocity_gain_a_s_per_rad
        return self.position_gain_a_per_m, self.velocity_gain_a_s_per_m

    def __post_init__(self) -> None:
        validate(self)


class PositionServos:
    """``i_k = K_p (x_ref - x) + K_v (v_ref - v)`` per actuator ``k``, clipped to its valve's
    rated current, the references following each actuator's waypoints by minimum jerk. No
    state: the references follow the time."""

    def __init__(
        self,
        tables: Sequence[np.ndarray],
        gains: Sequence[tuple[float, float]],
        limits_a: Sequence[float],
    ) -> None:
        """``tables``: each actuator's waypoints, ``(t [s], x)`` rows; ``gains`` its position
        and velocity gains [A per unit, A·s per unit]; ``limits_a`` its rated current [A]."""
        self.tables = [np.asarray(t, dtype=np.float64) for t in tables]
        self.gains = np.array(gains, dtype=np.float64).reshape(len(self.tables), 2)
        self.limits = np.array(limits_a, dtype=np.float64)

    def reset(self, period_s: float) -> None:
        """Ready to run every ``period_s`` [s] (nothing to clear)."""

    def update(
        self, time_s: float, positions: Sequence[float], rates: Sequence[float]
    ) -> tuple[list[float], list[tuple[float, float]]]:
        """The currents [A] at ``time_s`` [s] for the actuators' ``positions`` and ``rates``,
        and each one's reference and its rate."""
        currents, refs = [], []
        for k, table in enumerate(self.tables):
            x_ref, v_ref = minimum_jerk(table, time_s)
            kp, kv = self.gains[k]
            refs.append((x_ref, v_ref))
            currents.append(
                servo_current(kp, kv, x_ref, positions[k], v_ref, rates[k], self.limits[k])
            )
        return currents, refs

    def state_vector(self) -> np.ndarray:
        """Nothing carried between ticks."""
        return np.zeros(0)

    def set_state_vector(self, values: np.ndarray) -> None:
        """Nothing to continue from."""

    def state_steps(self) -> np.ndarray:
        """No state to difference."""
        return np.zeros(0)
