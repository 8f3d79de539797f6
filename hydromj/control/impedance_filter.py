"""The impedance filter of the paper's eq. 19: the trajectory theta_I the joint should follow.

    M_d θ̈_I + B_d θ̇_I + K_d θ_I = M_d θ̈_d + B_d θ̇_d + K_d θ_d + B_f (τ̇_e + τ̇_d) + K_f (τ_e + τ_d)

Sign conventions (SI, angles positive the way positive valve current turns the joint):

- ``τ_e`` is the torque the environment applies *to the link*, as the torque sensor of
  eq. 11 reads it: a wall ahead of the link (``θ > θ_e``) gives ``τ_e = K_e (θ_e − θ) < 0``.
  With ``K_f > 0`` the filter then backs ``θ_I`` away from ``θ_d``: the joint yields.
- ``τ_d`` is the torque the link should apply *to the environment* (positive pushes towards
  positive θ). At rest in contact the filter's torque term vanishes when ``τ_e = −τ_d``.
- With constant ``θ_d``, ``τ_d`` and a wall of stiffness ``K_e`` at ``θ_e`` the settled contact
  torque is ``τ_e = −K_e (K_d (θ_d − θ_e) + K_f τ_d) / (K_d + K_f K_e)``.

The filter is linear, so it is discretised exactly at the controller period for inputs held
over one tick. Besides θ_I at the tick it gives θ_I half a tick later: the feed-forward is
taken there, because the valve current it sets is then held for the whole tick (with the
desired impedance's fast pole near the tick rate, e.g. B_d/M_d = 700 1/s, the tick-start
sample makes a first-order lag: 0.021 rad on the reduced plant at 1 kHz, see the tests).

``τ̇_e`` (and ``τ̈_e`` when ``B_f ≠ 0``) come from a second-order low-pass state-variable
filter of the measured torque with a set cut-off: the measured torque is never differenced
directly.
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

from hydromj.control.second_order import SecondOrderFilter
from hydromj.control.trajectories import Setpoint, TorqueSetpoint
from hydromj.hydraulics.jit import jitable
from hydromj.params import param, validate
from hydromj.units import lb_in_to_nm

TORQUE_RATE_FILTER_DAMPING = 1.0 / math.sqrt(2.0)
"""Damping ratio of the torque-derivative filter (Butterworth: flat, no overshoot to speak of)."""


@dataclasses.dataclass(frozen=True)
class ImpedanceParams:
    """Desired impedance of eq. 19. Defaults: the paper's §5.2 contact experiment, given there
    in lb-in units (M_d = 1, B_d = 700, K_d = 4900, K_f = 50, B_f = 0) and converted here."""

    inertia_kg_m2: float = param(
        lb_in_to_nm(1.0), "kg·m^2", 1e-6, 1e6, "M_d: paper §5.2, 1 lb-in·s²/rad"
    )
    damping_nm_s_rad: float = param(
        lb_in_to_nm(700.0), "N·m·s/rad", 0.0, 1e7, "B_d: paper §5.2, 700 lb-in·s/rad"
    )
    stiffness_nm_rad: float = param(
        lb_in_to_nm(4900.0), "N·m/rad", 0.0, 1e9, "K_d: paper §5.2, 4900 lb-in/rad"
    )
    torque_rate_gain_s: float = param(
        0.0, "s", 0.0, 10.0, "B_f: paper §5.2 sets 0 (no derivative of a measured torque)"
    )
    torque_gain: float = param(50.0, "1", 0.0, 1e6, "K_f: paper §5.2 (torque/torque)")
    torque_rate_cutoff_hz: float = param(
        50.0, "Hz", 0.1, 1e4, "cut-off of the filtered torque derivative (our choice)"
    )
    feedforward_torque_cutoff_hz: float = param(
        10.0,
        "Hz",
        0.0,
        1e4,
        "robust variant: low-pass of the torque that drives the feed-forward's motion "
        "(0: none reaches it); unused by the paper's variant",
    )

    def __post_init__(self) -> None:
        validate(self)

    @classmethod
    def free_space(
        cls, natural_frequency_rad_s: float, damping_ratio: float, inertia_kg_m2: float = 1.0
    ) -> ImpedanceParams:
        """A pure position impedance ``ω_n, ζ`` (B_f = K_f = 0), as in the paper's §5.1."""
        return cls(
            inertia_kg_m2=inertia_kg_m2,
            damping_nm_s_rad=2.0 * damping_ratio * natural_frequency_rad_s * inertia_kg_m2,
            stiffness_nm_rad=natural_frequency_rad_s**2 * inertia_kg_m2,
            torque_rate_gain_s=0.0,
            torque_gain=0.0,
        )


@jitable
def _impedance_sum(impedance, second, first, value, rate_term, torque_term) -> float:
    """``M_d x'' + B_d x' + K_d x + B_f r + K_f t`` for ``impedance`` = (M_d, B_d, K_d, B_f,
    K_f): one side of eq. 19 at one derivative."""
    m, b, k, bf, kf = impedance
    return m * second + b * first + k * value + bf * rate_term + kf * torque_term


@jitable
def filter_input(
    m, b, k, bf, kf, desired, torque_nm, rate_nm_s, rate2_nm_s2, torque_desired
) -> tuple[float, float]:
    """Eq. 19's right-hand side ``u`` and its rate for the setpoint ``desired`` (θ_d and three
    derivatives), the measured torque with its filtered rates and ``torque_desired`` (τ_d
    and two rates); any indexables of floats. The rate is the same sum a derivative up."""
    impedance = (m, b, k, bf, kf)
    rate, rate2 = rate_nm_s + torque_desired[1], rate2_nm_s2 + torque_desired[2]
    torque = torque_nm + torque_desired[0]
    u = _impedance_sum(impedance, desired[2], desired[1], desired[0], rate, torque)
    u_rate = _impedance_sum(impedance, desired[3], desired[2], desired[1], rate2, rate)
    return u, u_rate


def torque_rate_filter(cutoff_hz: float, period_s: float) -> SecondOrderFilter:
    """``z'' = ω_c² (τ − z) − 2 ζ ω_c z'`` at ``period_s``: τ̇_e and τ̈_e low-passed at ω_c."""
    w = 2.0 * math.pi * cutoff_hz
    return SecondOrderFilter(1.0 / w**2, 2.0 * TORQUE_RATE_FILTER_DAMPING / w, 1.0, period_s)


class ImpedanceState(NamedTuple):
    """θ_I [rad] and its derivatives [rad/s, rad/s², rad/s³] at one tick."""

    angle_rad: float
    velocity_rad_s: float
    acceleration_rad_s2: float
    jerk_rad_s3: float


class ImpedanceTick(NamedTuple):
    """The filter's output for one tick: at the tick (for feedback) and half a tick on (for
    the feed-forward, so that a current held over the tick delivers the tick's mean flow)."""

    now: ImpedanceState
    midpoint: ImpedanceState


class TorqueRate(NamedTuple):
    """Filtered first and second derivatives of the measured contact torque."""

    rate_nm_s: float
    rate2_nm_s2: float


class TorqueRateFilter:
    """``ż, z̈`` of ``z'' = ω_c² (τ − z) − 2 ζ ω_c z'``: τ̇_e and τ̈_e low-passed at ω_c."""

    def __init__(self, cutoff_hz: float, period_s: float) -> None:
        self._filter = torque_rate_filter(cutoff_hz, period_s)

    def reset(self, torque_nm: float) -> None:
        self._filter.reset(torque_nm, 0.0)

    def state(self) -> tuple[float, float]:
        """The filtered torque [N·m] and its rate [N·m/s]."""
        return self._filter.position, self._filter.velocity

    def set_state(self, torque_nm: float, rate_nm_s: float) -> None:
        self._filter.reset(torque_nm, rate_nm_s)

    def update(self, torque_nm: float) -> TorqueRate:
        """Derivatives now for the torque measured now; then advance one tick."""
        f = self._filter
        rate = TorqueRate(f.velocity, f.derivatives(torque_nm)[0])
        f.advance(torque_nm)
        return rate


class ImpedanceFilter:
    """Eq. 19 at a fixed period; ``update`` returns θ_I and its derivatives for this tick."""

    def __init__(self, params: ImpedanceParams, period_s: float) -> None:
        self.params = params
        p = params
        self._filter = SecondOrderFilter(
            p.inertia_kg_m2, p.damping_nm_s_rad, p.stiffness_nm_rad, period_s
        )

    def reset(self, angle_rad: float, velocity_rad_s: float = 0.0) -> None:
        """Start θ_I at the joint's state (a bumpless start)."""
        self._filter.reset(angle_rad, velocity_rad_s)

    def state(self) -> tuple[float, float]:
        """θ_I [rad] and θ̇_I [rad/s] the next update starts from."""
        return self._filter.position, self._filter.velocity

    def update(
        self,
        desired: Setpoint,
        torque_nm: float,
        torque_rate: TorqueRate,
        torque_desired: TorqueSetpoint,
    ) -> ImpedanceTick:
        """θ_I now and half a tick on for the measured ``τ_e`` now, then advance one tick
        holding this input."""
        p = self.params
        u, u_rate = filter_input(
            p.inertia_kg_m2,
            p.damping_nm_s_rad,
            p.stiffness_nm_rad,
            p.torque_rate_gain_s,
            p.torque_gain,
            desired,
            torque_nm,
            torque_rate.rate_nm_s,
            torque_rate.rate2_nm_s2,
            torque_desired,
        )
        f = self._filter
        now = ImpedanceState(f.position, f.velocity, *f.derivatives(u, u_rate))
        x, v = f.midpoint(u)
        midpoint = ImpedanceState(x, v, *f.derivatives(u, u_rate, (x, v)))
        f.advance(u)
        return ImpedanceTick(now, midpoint)
