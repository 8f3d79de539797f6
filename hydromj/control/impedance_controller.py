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

from hydromj.control import impedance_tick as tick
from hydromj.control.base import ControlOutput, Measurement
from hydromj.control.feedback import FeedbackGains
from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.control.reduced_model import ReducedModel
from hydromj.control.trajectories import ConstantTorque, TorqueProfile, Trajectory
from hydromj.errors import ParameterError, unknown_choice

VARIANTS = ("paper", "robust")
"""``paper``: the feed-forward along θ_I, as printed; ``robust``: along θ_I^free."""


def check_variant(variant: str) -> None:
    """Refuse a variant that is not one of :data:`VARIANTS`, naming the key."""
    if variant not in VARIANTS:
        raise ParameterError(unknown_choice("controller.variant", variant, VARIANTS))


class ImpedanceController:
    """``i = sat(i_ff + i_fb, ±i_max)`` with the feed-forward of eqs. 21-22 along θ_I (eq. 19)
    and the feedback of eq. 23. ``model`` is the controller's own belief about the joint;
    ``variant`` one of :data:`VARIANTS`."""

    signal_names = tick.SIGNAL_NAMES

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
        self._row: tuple[float, ...] | None = None  # the tick's parameter row, set by reset
        self._state = [0.0] * tick.S_SIZE
        self._signals = [0.0] * len(tick.SIGNAL_NAMES)

    def reset(self, period_s: float) -> None:
        """Prepare to run every ``period_s`` [s]; the filter starts at the first measurement."""
        if not period_s > 0:
            raise ParameterError(f"ImpedanceController: period_s = {period_s!r} must be > 0")
        self._row = tick.parameter_row(
            self.impedance, self.gains, period_s, self.variant == "robust"
        )
        self._state = [0.0] * tick.S_SIZE  # not started: the filters start at the joint

    def rows(self) -> tuple[tuple[float, ...], tuple[float, ...], list[float]]:
        """The tick's parameter row, the reduced model's row and the live state row (for
        the compiled loop, which runs :func:`~hydromj.control.impedance_tick.impedance_tick`
        on copies and hands the state back through :meth:`set_state_row`)."""
        self._require_reset()
        return self._row, self.model.vector, self._state

    def set_state_row(self, row) -> None:
        """Continue from a state row as :meth:`rows` gives it (started flag included)."""
        self._state = [float(value) for value in row]

    STATE_NAMES = tick.STATE_NAMES[:5]
    """The controller's own state between ticks (:meth:`state`), in SI units; the robust
    variant adds ``theta_ff_rad``, ``omega_ff_rad_s`` and ``torque_slow_nm``."""
    STATE_STEPS = (1e-7, 1e-5, 1e-6, 1e-4, 1.0, 1e-7, 1e-5, 1e-6)
    """Differencing steps of the states, in their units (for the full-loop rule)."""

    def _require_reset(self) -> None:
        if self._row is None:
            raise ParameterError("ImpedanceController used before reset(period_s)")

    def _size(self) -> int:
        return len(tick.STATE_NAMES) if self.variant == "robust" else len(self.STATE_NAMES)

    def state(self) -> tuple[float, ...]:
        """The state the next :meth:`update` starts from (``STATE_NAMES``)."""
        self._require_reset()
        return tuple(self._state[: self._size()])

    def set_state(self, values: tuple[float, ...]) -> None:
        """Start the next :meth:`update` from ``values`` (``STATE_NAMES``), as if running
        (the linearised full loop differentiates the tick map through this)."""
        self._require_reset()
        state = [float(value) for value in values[: self._size()]]
        state += [0.0] * (tick.S_SIZE - 1 - len(state))
        self._state = [*state, 1.0]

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
        if self.variant == "robust":
            values += [rest(tau), 0.0, tau]
        if self.gains.pressure_washout_hz > 0:  # the washout's low-pass holds the error
            self.set_state(tuple(values))
            reference = self.update(measurement).signals[3]
            values[4] = reference - (measurement.p1_pa - measurement.p2_pa)
        return tuple(values)

    def update(self, measurement: Measurement) -> ControlOutput:
        self._require_reset()
        time_s = measurement.time_s
        signals = self._signals
        current = tick.impedance_tick(
            self._row,
            self.model.vector,
            self._state,
            self.trajectory(time_s),
            self.contact_torque(time_s),
            measurement,
            signals,
        )
        return ControlOutput(current, tuple(signals))
