"""The paper's controller (its Fig. 3): impedance filter → reduced-model feed-forward →
feedback → saturation, at the fixed rate of the simulation loop; and its contact-robust
variant.

``variant="robust"`` changes one thing: the feed-forward's motion (θ̇, θ̈ and the jerk in
eqs. 21-22) follows the impedance trajectory *without the measured torque*, θ_I^free (eq. 19
driven by θ_d and τ_d alone), while its gravity term stays at θ_I and the feedback still
tracks the full θ_I. In free space τ_e = 0 and the two trajectories are the
same, so tracking is the paper's. In contact the paper's feed-forward turns every change of
the measured torque into valve flow through θ̇_I, θ̈_I and the jerk (a second, fast loop
around the contact, with a gain that grows with K_f K_e / M_d and does not shrink with B_d:
the full-loop rule puts the paper set's limit at K_f K_e ≈ 11 100 N·m/rad). The robust
feed-forward opens that loop; the static pressure the contact needs still comes from the
measured torque in eq. 21, and the feedback of eq. 23 alone makes θ follow θ_I's
torque-driven part.
"""

from __future__ import annotations

import math

from hydromj.control.base import ControlOutput, Measurement, saturate
from hydromj.control.feedback import Feedback, FeedbackGains
from hydromj.control.impedance_filter import (
    ImpedanceFilter,
    ImpedanceParams,
    TorqueRate,
    TorqueRateFilter,
)
from hydromj.control.reduced_model import (
    ReducedModel,
    feedforward_current,
    load_flow_for,
    load_pressure_for,
    load_pressure_rate_for,
)
from hydromj.control.trajectories import ConstantTorque, TorqueProfile, Trajectory
from hydromj.errors import ParameterError

VARIANTS = ("paper", "robust")
"""``paper``: the feed-forward along θ_I, as printed; ``robust``: along θ_I^free."""
_NO_TORQUE_RATE = TorqueRate(0.0, 0.0)


def check_variant(variant: str) -> None:
    """Refuse a variant that is not one of :data:`VARIANTS`, naming the key."""
    if variant not in VARIANTS:
        raise ParameterError(
            f"controller.variant {variant!r} unknown; known: {', '.join(VARIANTS)}"
        )


class ImpedanceController:
    """``i = sat(i_ff + i_fb, ±i_max)`` with the feed-forward of eqs. 21-22 along θ_I (eq. 19)
    and the feedback of eq. 23. ``model`` is the controller's own belief about the joint;
    ``variant`` one of :data:`VARIANTS`."""

    signal_names = (
        "theta_des_rad",
        "theta_imp_rad",
        "omega_imp_rad_s",
        "load_pressure_ref_pa",
        "current_ff_a",
        "current_fb_a",
        "current_unsaturated_a",
    )

    def __init__(
        self,
        trajectory: Trajectory,
        model: ReducedModel,
        impedance: ImpedanceParams | None = None,
        gains: FeedbackGains | None = None,
        contact_torque: TorqueProfile | None = None,
        variant: str = "paper",
    ) -> None:
        check_variant(variant)
        self.variant = variant
        self.trajectory = trajectory
        self.model = model
        self.impedance = impedance or ImpedanceParams()
        self.gains = gains or FeedbackGains()
        self.contact_torque = contact_torque or ConstantTorque()
        self._filter: ImpedanceFilter | None = None
        self._torque_rate: TorqueRateFilter | None = None
        self._feedback: Feedback | None = None
        self._free: ImpedanceFilter | None = None  # θ_I^free, for the robust feed-forward
        self._period_s = 0.0
        self._started = False

    def reset(self, period_s: float) -> None:
        """Prepare to run every ``period_s`` [s]; the filter starts at the first measurement."""
        if not period_s > 0:
            raise ParameterError(f"ImpedanceController: period_s = {period_s!r} must be > 0")
        self._filter = ImpedanceFilter(self.impedance, period_s)
        self._torque_rate = TorqueRateFilter(self.impedance.torque_rate_cutoff_hz, period_s)
        self._feedback = Feedback(self.gains, period_s)
        if self.variant == "robust":
            self._free = ImpedanceFilter(self.impedance, period_s)
            corner = 2.0 * math.pi * self.impedance.feedforward_torque_cutoff_hz
            self._slow_blend = 1.0 - math.exp(-corner * period_s)
            self._slow_rate_gain = corner
            self._slow_torque_nm = 0.0
        self._period_s = period_s
        self._started = False

    STATE_NAMES = (
        "theta_imp_rad",
        "omega_imp_rad_s",
        "torque_filtered_nm",
        "torque_rate_filtered_nm_s",
        "pressure_washout_lowpass_pa",
    )
    """The controller's own state between ticks (:meth:`state`), in SI units; the robust
    variant adds ``theta_ff_rad``, ``omega_ff_rad_s`` and ``torque_slow_nm``."""
    STATE_STEPS = (1e-7, 1e-5, 1e-6, 1e-4, 1.0, 1e-7, 1e-5, 1e-6)
    """Differencing steps of the states, in their units (for the full-loop rule)."""

    def _require_reset(self) -> None:
        if self._filter is None or self._torque_rate is None or self._feedback is None:
            raise ParameterError("ImpedanceController used before reset(period_s)")

    def state(self) -> tuple[float, ...]:
        """The state the next :meth:`update` starts from (``STATE_NAMES``)."""
        self._require_reset()
        values = (*self._filter.state(), *self._torque_rate.state(), self._feedback.state())
        if self._free is None:
            return values
        return (*values, *self._free.state(), self._slow_torque_nm)

    def set_state(self, values: tuple[float, ...]) -> None:
        """Start the next :meth:`update` from ``values`` (``STATE_NAMES``), as if running
        (the linearised full loop differentiates the tick map through this)."""
        self._require_reset()
        x, v, z, z_rate, lowpass = values[:5]
        self._filter.reset(x, v)
        self._torque_rate.set_state(z, z_rate)
        self._feedback.set_state(lowpass)
        if self._free is not None:
            self._free.reset(values[5], values[6])
            self._slow_torque_nm = values[7]
        self._started = True

    def steady_state(self, measurement: Measurement) -> tuple[float, ...]:
        """The state this controller settles to while ``measurement`` stays as it is, with
        the setpoints of ``measurement.time_s`` held (for the full-loop rule): θ_I at eq.
        19's rest, the torque filter at the torque, the washout at the pressure error."""
        self._require_reset()
        p = self.impedance
        desired = self.trajectory(measurement.time_s).angle_rad
        torque_desired = self.contact_torque(measurement.time_s).torque_nm
        tau = measurement.contact_torque_nm

        def rest(torque_nm: float) -> float:
            if p.stiffness_nm_rad > 0:
                return desired + p.torque_gain * (torque_nm + torque_desired) / p.stiffness_nm_rad
            return measurement.angle_rad

        values = [rest(tau), 0.0, tau, 0.0, 0.0]
        if self._free is not None:
            values += [rest(tau), 0.0, tau]
        if self.gains.pressure_washout_hz > 0:  # the washout's low-pass holds the error
            self.set_state(tuple(values))
            reference = self.update(measurement).signals[3]
            values[4] = reference - (measurement.p1_pa - measurement.p2_pa)
        return tuple(values)

    def update(self, measurement: Measurement) -> ControlOutput:
        self._require_reset()
        meas = measurement
        tau = meas.contact_torque_nm
        if not self._started:
            self._filter.reset(meas.angle_rad, meas.velocity_rad_s)
            self._torque_rate.reset(tau)
            if self._free is not None:
                self._free.reset(meas.angle_rad, meas.velocity_rad_s)
                self._slow_torque_nm = tau
            self._started = True
        desired = self.trajectory(meas.time_s)
        tau_rate = self._torque_rate.update(tau)
        torque_desired = self.contact_torque(meas.time_s)
        tick = self._filter.update(desired, tau, tau_rate, torque_desired)
        imp, mid = tick.now, tick.midpoint
        if self._free is not None:  # robust: the feed-forward's motion from the slow torque
            slow = self._slow_torque_nm
            slow_rate = TorqueRate(self._slow_rate_gain * (tau - slow), 0.0)
            self._slow_torque_nm = slow + self._slow_blend * (tau - slow)
            free = self._free.update(desired, slow, slow_rate, torque_desired).midpoint
            mid = free._replace(angle_rad=mid.angle_rad)  # gravity where θ_I is
        m = self.model
        p_ref = load_pressure_for(
            m, imp.angle_rad, imp.velocity_rad_s, imp.acceleration_rad_s2, tau
        )
        # Feed-forward at mid-tick (the held current's mean), tau_e extrapolated there.
        tau_mid = tau + 0.5 * self._period_s * tau_rate.rate_nm_s
        p_mid = load_pressure_for(
            m, mid.angle_rad, mid.velocity_rad_s, mid.acceleration_rad_s2, tau_mid
        )
        p_mid_rate = load_pressure_rate_for(
            m,
            mid.angle_rad,
            mid.velocity_rad_s,
            mid.acceleration_rad_s2,
            mid.jerk_rad_s3,
            tau_rate.rate_nm_s,
        )
        flow = load_flow_for(m, mid.velocity_rad_s, p_mid, p_mid_rate)
        i_ff = feedforward_current(m, flow, p_mid)
        i_fb = self._feedback.update(
            imp.angle_rad - meas.angle_rad,
            imp.velocity_rad_s - meas.velocity_rad_s,
            p_ref - (meas.p1_pa - meas.p2_pa),
        )
        raw = i_ff + i_fb
        current = saturate(raw, self.gains.current_limit_a)
        return ControlOutput(
            current,
            (desired.angle_rad, imp.angle_rad, imp.velocity_rad_s, p_ref, i_ff, i_fb, raw),
        )
