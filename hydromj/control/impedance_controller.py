"""The paper's controller (its Fig. 3): impedance filter → reduced-model feed-forward →
feedback → saturation, at the fixed rate of the simulation loop."""

from __future__ import annotations

from hydromj.control.base import ControlOutput, Measurement, saturate
from hydromj.control.feedback import Feedback, FeedbackGains
from hydromj.control.impedance_filter import ImpedanceFilter, ImpedanceParams, TorqueRateFilter
from hydromj.control.reduced_model import (
    ReducedModel,
    feedforward_current,
    load_flow_for,
    load_pressure_for,
    load_pressure_rate_for,
)
from hydromj.control.trajectories import ConstantTorque, TorqueProfile, Trajectory
from hydromj.errors import ParameterError


class ImpedanceController:
    """``i = sat(i_ff + i_fb, ±i_max)`` with the feed-forward of eqs. 21-22 along θ_I (eq. 19)
    and the feedback of eq. 23. ``model`` is the controller's own belief about the joint."""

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
    ) -> None:
        self.trajectory = trajectory
        self.model = model
        self.impedance = impedance or ImpedanceParams()
        self.gains = gains or FeedbackGains()
        self.contact_torque = contact_torque or ConstantTorque()
        self._filter: ImpedanceFilter | None = None
        self._torque_rate: TorqueRateFilter | None = None
        self._feedback: Feedback | None = None
        self._period_s = 0.0
        self._started = False

    def reset(self, period_s: float) -> None:
        """Prepare to run every ``period_s`` [s]; the filter starts at the first measurement."""
        if not period_s > 0:
            raise ParameterError(f"ImpedanceController: period_s = {period_s!r} must be > 0")
        self._filter = ImpedanceFilter(self.impedance, period_s)
        self._torque_rate = TorqueRateFilter(self.impedance.torque_rate_cutoff_hz, period_s)
        self._feedback = Feedback(self.gains, period_s)
        self._period_s = period_s
        self._started = False

    STATE_NAMES = (
        "theta_imp_rad",
        "omega_imp_rad_s",
        "torque_filtered_nm",
        "torque_rate_filtered_nm_s",
        "pressure_washout_lowpass_pa",
    )
    """The controller's own state between ticks (:meth:`state`), in SI units."""

    def state(self) -> tuple[float, ...]:
        """The state the next :meth:`update` starts from (``STATE_NAMES``)."""
        if self._filter is None or self._torque_rate is None or self._feedback is None:
            raise ParameterError("ImpedanceController.state called before reset(period_s)")
        return (*self._filter.state(), *self._torque_rate.state(), self._feedback.state())

    def set_state(self, values: tuple[float, ...]) -> None:
        """Start the next :meth:`update` from ``values`` (``STATE_NAMES``), as if running
        (the linearised full loop differentiates the tick map through this)."""
        if self._filter is None or self._torque_rate is None or self._feedback is None:
            raise ParameterError("ImpedanceController.set_state called before reset(period_s)")
        x, v, z, z_rate, lowpass = values
        self._filter.reset(x, v)
        self._torque_rate.set_state(z, z_rate)
        self._feedback.set_state(lowpass)
        self._started = True

    def update(self, measurement: Measurement) -> ControlOutput:
        if self._filter is None or self._torque_rate is None or self._feedback is None:
            raise ParameterError("ImpedanceController.update called before reset(period_s)")
        meas = measurement
        tau = meas.contact_torque_nm
        if not self._started:
            self._filter.reset(meas.angle_rad, meas.velocity_rad_s)
            self._torque_rate.reset(tau)
            self._started = True
        desired = self.trajectory(meas.time_s)
        tau_rate = self._torque_rate.update(tau)
        tick = self._filter.update(desired, tau, tau_rate, self.contact_torque(meas.time_s))
        imp, mid = tick.now, tick.midpoint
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
