"""Feedback of the paper's eq. 23, with signs that stabilise for positive gains.

    i_fb = K_p (θ_I − θ) + K_v (θ̇_I − θ̇) + K_pl H(s) (P_LI − P_L)

The paper prints ``K_p (θ − θ_I) + ...``; with positive current driving θ and P_L up, that
form needs negative gains. We write the errors as reference minus measurement and keep the
paper's positive gain values. ``K_pl = 0`` is the first law of eq. 23 (PD only).

``H(s)`` is 1 in the paper (static load-pressure feedback). Optionally it is the washout
``s / (s + ω_w)`` (classical *transient* pressure feedback): it keeps the damping the pressure
loop adds at the hydraulic frequency but drops its steady part, which otherwise holds the
joint off target when Coulomb friction sticks it with a load pressure the reduced model does
not predict (``K_pl ΔP_L = K_p Δθ``).
"""

from __future__ import annotations

import dataclasses
import math

from hydromj.errors import ParameterError
from hydromj.hydraulics.jit import jitable
from hydromj.params import param, validate
from hydromj.units import per_psi_to_per_pa


@dataclasses.dataclass(frozen=True)
class FeedbackGains:
    """Gains of eq. 23 and the valve current limit. Defaults: the paper's §5.2 values; its
    K_pl is per psi (0.0003 A/psi) and is converted to A/Pa here."""

    kp_a_per_rad: float = param(7.0, "A/rad", 0.0, 1e4, "paper §5.1-5.2: K_p = 7")
    kv_a_s_per_rad: float = param(0.2, "A·s/rad", 0.0, 1e3, "paper §5.1-5.2: K_v = 0.2")
    kpl_a_per_pa: float = param(
        per_psi_to_per_pa(0.0003), "A/Pa", 0.0, 1e-3, "paper §5.2: K_pl = 0.0003 A/psi"
    )
    pressure_washout_hz: float = param(
        0.0, "Hz", 0.0, 1e3, "corner of the pressure-feedback washout; 0 = static, as the paper"
    )
    current_limit_a: float = param(1.0, "A", 1e-3, 100.0, "paper §2.2: ±1 A")

    def __post_init__(self) -> None:
        validate(self)


def washout_blend(gains: FeedbackGains, period_s: float) -> float:
    """The washout low-pass's share of the error taken per tick (its exact discretisation
    for a held input; 0 for the paper's static law)."""
    return 1.0 - math.exp(-2.0 * math.pi * gains.pressure_washout_hz * period_s)


@jitable
def feedback_current(
    kp: float,
    kv: float,
    kpl: float,
    blend: float,
    lowpass_pa: float,
    angle_error_rad: float,
    velocity_error_rad_s: float,
    load_pressure_error_pa: float,
) -> tuple[float, float]:
    """i_fb [A] of eq. 23 and the washout's low-passed pressure error [Pa] a tick on."""
    pressure_term = load_pressure_error_pa - lowpass_pa
    lowpass_pa += blend * pressure_term
    current = kp * angle_error_rad + kv * velocity_error_rad_s + kpl * pressure_term
    return current, lowpass_pa


class Feedback:
    """Eq. 23 at a fixed period; ``update`` takes the errors reference − measurement."""

    def __init__(self, gains: FeedbackGains, period_s: float) -> None:
        if not period_s > 0:
            raise ParameterError(f"Feedback: period_s = {period_s!r} must be > 0")
        self.gains = gains
        self._blend = washout_blend(gains, period_s)
        self._pressure_lowpass_pa = 0.0  # the pressure error is taken as zero before the start

    def state(self) -> float:
        """The washout's low-passed pressure error [Pa] (0 for the paper's static law)."""
        return self._pressure_lowpass_pa

    def set_state(self, lowpass_pa: float) -> None:
        self._pressure_lowpass_pa = float(lowpass_pa)

    def update(
        self, angle_error_rad: float, velocity_error_rad_s: float, load_pressure_error_pa: float
    ) -> float:
        """i_fb [A] now; then advance the washout one tick."""
        g = self.gains
        current, self._pressure_lowpass_pa = feedback_current(
            g.kp_a_per_rad,
            g.kv_a_s_per_rad,
            g.kpl_a_per_pa,
            self._blend,
            self._pressure_lowpass_pa,
            angle_error_rad,
            velocity_error_rad_s,
            load_pressure_error_pa,
        )
        return current
