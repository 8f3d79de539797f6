"""The whole contact loop linearised: the design rule that sees the actuator.

Eq. 18 judges the impedance filter alone. Here the closed loop is linearised as it runs, at
the contact's operating point:

- **the plant**: the truth hydraulics (valve lag and tip dynamics, orifices, ports, lines,
  compressible chambers with leakage), the vane, shaft and link (:class:`PlantODE`), and the
  environment as a spring ``K_e`` and damper ``B_e`` at the contact angle, differentiated
  numerically and held over each tick (zero-order hold, the matrix exponential of one
  period);
- **the controller**: its tick map itself (impedance filter, torque-rate filter, the
  feed-forward's derivative chain, the feedback, the washout), differentiated numerically
  through :meth:`~hydromj.control.ImpedanceController.set_state`, so it is exactly the
  controller the run uses.

The closed loop's eigenvalues at the tick give stability (spectral radius below 1), and the
dominant pole its frequency and damping. Left out: the torque motor's play (a dead band,
zero gain for small signals; it is what makes the plant's small limit cycles near the
boundary), Coulomb friction with the feed-forward's term for it (relays at rest, with no
linear twin), saturation, and contact loss: the rule speaks for small motions about a
settled contact.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq

from hydromj.control.base import Measurement
from hydromj.control.design import settled_contact_torque
from hydromj.control.impedance_controller import ImpedanceController
from hydromj.control.reduced_model import ReducedModel
from hydromj.control.trajectories import settled_time_s
from hydromj.design.differences import central_differences
from hydromj.design.poles import loop_modes
from hydromj.display import shown
from hydromj.errors import InfeasibleError, ParameterError
from hydromj.hydraulics.layout import CHAMBER1_PRESSURE, CHAMBER2_PRESSURE
from hydromj.hydraulics.steady_state import held_vane_state
from hydromj.params import HydraulicParams
from hydromj.sim.reference import OMEGA, THETA, VANE, PlantODE
from hydromj.sim.scene import Scene

if TYPE_CHECKING:  # the spec imports the simulation: no import at run time
    from hydromj.spec import RunSpec


@dataclasses.dataclass(frozen=True)
class Contact:
    """The environment as the linear rule sees it: ``τ_e = K_e (θ_e − θ) − B_e θ̇``."""

    stiffness_nm_rad: float
    angle_rad: float
    damping_nm_s_rad: float = 0.0


DAMPING_FLOOR = 0.1
"""Least damping ratio of every oscillatory closed-loop mode for a *smooth* contact: below
it the valve's play keeps a lightly damped mode ringing (the paper's set at 200 N·m/rad:
ζ = 0.04, a sustained ripple on the plant; at 150: ζ = 0.16, settled)."""


SETTLING = ("smooth", "quiet")
"""The verdicts of a contact that comes to rest."""


def linear_state(infeasible: bool, smooth: bool, stable: bool) -> str:
    """A linear loop's verdict: ``infeasible``, ``smooth``, ``oscillatory`` or ``unstable``
    (for a verdict, and for a sweep's row, which stores the three)."""
    if infeasible:
        return "infeasible"
    if smooth:
        return "smooth"
    return "oscillatory" if stable else "unstable"


@dataclasses.dataclass(frozen=True)
class LoopVerdict:
    """The linearised loop at one operating point."""

    stable: bool  # every closed-loop pole inside the unit circle
    spectral_radius: float  # largest |z| of the closed-loop poles at the tick
    frequency_hz: float  # of the least damped oscillatory mode (the contact mode)
    damping_ratio: float  # of that mode (its continuous equivalent; < 0: growing)
    angle_rad: float  # the operating point: θ
    contact_torque_nm: float  # τ_e there
    infeasible: str = ""  # why the point cannot be held at rest (then nothing else holds)
    settling_time_s: float = math.nan  # to 2 % on the slowest pole (inf: it does not settle)
    # The settled contact kicked in the scene, every relay in place (hydromj.design.kick);
    # nan where it was not kicked (a search's point, the hand-built plant, infeasible).
    kicked_rad_s: float = math.nan  # the largest kick [rad/s]
    rings_from_rad_s: float = math.nan  # the least kick after which it rang (nan: none)
    ripple_nm: float = math.nan  # the torque ripple after the largest kick [N·m]
    ripple_current_a: float = math.nan  # the valve current's ripple there [A]
    ripple_frequency_hz: float = math.nan  # its strongest frequency (0: still) [Hz]
    kick_error: str = ""  # why a kicked run stopped (it then rings)
    # A quiet contact's margin (hydromj.design.kick.friction_margin): the least share of the
    # joints' Coulomb friction with which it still holds still (nan: not quiet).
    friction_margin: float = math.nan
    # A folded actuator's rotor on its shaft (hydromj.hydraulics.rotor): the mode in which
    # the rotor swings against a link nearly still, as the tick sees it (the physical one is
    # faster than the tick's Nyquist frequency and aliased); its damping is the rotor's own
    # (seal drag, shaft, oil), so it is left out of the damping floor, not out of stability.
    # nan: no such mode.
    rotor_frequency_hz: float = math.nan
    rotor_damping_ratio: float = math.nan

    @property
    def smooth(self) -> bool:
        """The linear loop: stable, every oscillatory mode damped at least
        :data:`DAMPING_FLOOR`."""
        return self.stable and self.damping_ratio >= DAMPING_FLOOR

    @property
    def kicked(self) -> bool:
        """Whether the settled contact was kicked (then the kick decides ringing)."""
        return not math.isnan(self.kicked_rad_s)

    @property
    def linear_state(self) -> str:
        """The linear loop's own verdict, the kick set aside (:func:`linear_state`)."""
        return linear_state(bool(self.infeasible), self.smooth, self.stable)

    @property
    def state(self) -> str:
        """``smooth``, ``quiet`` (the linear loop is not smooth, but the kicked contact holds
        still: the play and the friction stop it), ``oscillatory``, ``unstable`` or
        ``infeasible``. Kicked, a contact that rings is ``oscillatory`` (``unstable`` where
        its linear loop is), however smooth its linear loop; one that holds still is
        ``smooth`` or ``quiet``. Not kicked, the linear loop alone speaks."""
        if self.infeasible or not self.kicked:
            return self.linear_state
        if math.isnan(self.rings_from_rad_s):
            return "smooth" if self.smooth else "quiet"
        return "oscillatory" if self.stable else "unstable"

    @property
    def settles(self) -> bool:
        """The contact comes to rest: ``smooth`` or ``quiet``."""
        return self.state in SETTLING


def infeasible_verdict(reason: str) -> LoopVerdict:
    """The verdict of a point the plant cannot hold at rest."""
    nan = math.nan
    return LoopVerdict(False, nan, nan, nan, nan, nan, reason)


def contact_statics(
    ode: PlantODE, contact: Contact, torque_nm: float
) -> tuple[float, float, float]:
    """The link angle [rad], the shaft's twist torque [N·m] and the load pressure [Pa] that
    press ``torque_nm`` (τ_e = −torque) into the contact at rest; :class:`InfeasibleError`
    when that is no contact, or a load pressure the valve cannot hold at its rated current
    (two algebraic steady states, at ±rated)."""
    if not torque_nm > 0:
        raise InfeasibleError(
            f"no contact at the operating point (the settled torque on the environment would "
            f"be {torque_nm:.4g} N·m)"
        )
    theta = contact.angle_rad + torque_nm / contact.stiffness_nm_rad
    twist = ode.mech.gravity_torque_nm * math.sin(theta) + torque_nm
    load_pressure = twist / ode.params.displacement_m3_per_rad
    rated = ode.params.rated_current_a
    low, high = (
        _held_load_pressure(ode.params, current) - load_pressure for current in (-rated, rated)
    )
    if low * high > 0:
        raise InfeasibleError(
            f"the valve cannot hold the contact's load pressure {shown('pressure', load_pressure)} "
            f"(at ±{rated:g} A it holds {shown('pressure', low + load_pressure)} to "
            f"{shown('pressure', high + load_pressure)})"
        )
    return theta, twist, load_pressure


def _held_load_pressure(params: HydraulicParams, current_a: float) -> float:
    """P1 − P2 [Pa] of the blocked vane at ``current_a`` [A] (the algebraic steady state)."""
    y = held_vane_state(params, current_a)
    return float(y[CHAMBER1_PRESSURE] - y[CHAMBER2_PRESSURE])


def _operating_point(ode: PlantODE, contact: Contact, torque_nm: float) -> np.ndarray:
    """Plant state at rest pressing ``torque_nm`` (τ_e = −torque) into the contact."""
    theta, twist, load_pressure = contact_statics(ode, contact, torque_nm)
    rated = ode.params.rated_current_a
    current = brentq(
        lambda i: _held_load_pressure(ode.params, i) - load_pressure, -rated, rated, xtol=1e-12
    )
    x = np.zeros(len(ode.initial_state()))
    x[:VANE] = held_vane_state(ode.params, current)
    x[VANE] = theta + twist / ode.mech.shaft_stiffness_nm_rad
    x[THETA] = theta
    return x


def settled_setpoints(spec: RunSpec) -> tuple[float, float, float]:
    """When a contact settles [s] (:func:`settled_time_s`), and the desired angle [rad] and
    desired torque [N·m] it holds there."""
    end = settled_time_s(spec.trajectory, spec.run.duration_s)
    return end, spec.trajectory(end).angle_rad, spec.desired_torque(end).torque_nm


def settled_torque(spec: RunSpec) -> float:
    """Eq. 19's settled torque on ``spec``'s environment [N·m], into the stiffness the link
    feels, with the setpoints it settles at."""
    contact = spec_contact(spec)
    _, angle, torque = settled_setpoints(spec)
    return settled_contact_torque(
        spec.impedance, contact.stiffness_nm_rad, contact.angle_rad, angle, torque
    )


def _measure(ode: PlantODE, x: np.ndarray, contact: Contact, time_s: float) -> Measurement:
    """What the controller reads in ``x``, the contact the linear spring and damper."""
    tau = contact.stiffness_nm_rad * (contact.angle_rad - x[THETA]) - (
        contact.damping_nm_s_rad * x[OMEGA]
    )
    return ode.measure(time_s, x)._replace(contact_torque_nm=float(tau))


MEASURED = ("theta", "omega", "p1", "p2", "tau")
_MEASURE_STEPS = np.array([1e-7, 1e-5, 1.0, 1.0, 1e-6])


def _controller_jacobians(
    controller: ImpedanceController,
    state: np.ndarray,
    y: np.ndarray,
    time_s: float,
    state_steps: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``A_c, B_c, C_c, D_c`` of ``s' = A_c s + B_c y``, ``i = C_c s + D_c y`` (central
    differences of the tick map)."""

    def tick(s: np.ndarray, meas: np.ndarray) -> np.ndarray:
        controller.set_state(tuple(s))
        out = controller.update(Measurement(time_s, *(float(v) for v in meas)))
        return np.array([*controller.state(), out.current_a])

    a = central_differences(lambda s: tick(s, y), state, state_steps)
    b = central_differences(lambda meas: tick(state, meas), y, _MEASURE_STEPS)
    n = len(state)
    return a[:n], b[:n], a[n:], b[n:]


def _plant_jacobians(ode: PlantODE, x: np.ndarray, current_a: float, contact: Contact):
    """``A, B`` of ``dx/dt = A x + B i`` about ``(x, current_a)``, the contact's spring and
    damper on the link."""
    a = central_differences(lambda v: ode.f(0.0, v, current_a), x, ode.atol(1e-6))
    b = central_differences(lambda i: ode.f(0.0, x, i[0]), np.array([current_a]), [1e-6])[:, 0]
    inertia = ode.mech.link_inertia_kg_m2
    a[OMEGA, THETA] -= contact.stiffness_nm_rad / inertia
    a[OMEGA, OMEGA] -= contact.damping_nm_s_rad / inertia
    return a, b


def _measurement_matrix(n: int, contact: Contact) -> np.ndarray:
    c = np.zeros((len(MEASURED), n))
    c[0, THETA] = 1.0
    c[1, OMEGA] = 1.0
    c[2, CHAMBER1_PRESSURE] = 1.0
    c[3, CHAMBER2_PRESSURE] = 1.0
    c[4, THETA] = -contact.stiffness_nm_rad
    c[4, OMEGA] = -contact.damping_nm_s_rad
    return c


def closed_loop_matrix(
    scene: Scene,
    hydraulics: HydraulicParams,
    controller: ImpedanceController,
    contact: Contact,
    desired_angle_rad: float,
    desired_torque_nm: float,
    period_s: float,
    time_s: float,
) -> tuple[np.ndarray, float, float]:
    """The closed loop's state-transition matrix over one tick at the settled contact,
    with the operating angle and contact torque. ``time_s``: when the controller is asked
    (after its trajectory has settled)."""
    if not contact.stiffness_nm_rad > 0:
        raise ParameterError("the full-loop rule needs a contact stiffness K_e > 0")
    rule_params = dataclasses.replace(hydraulics, hysteresis_half_width_a=0.0)
    ode = PlantODE(scene, rule_params)
    impedance = controller.impedance
    torque = settled_contact_torque(
        impedance,
        contact.stiffness_nm_rad,
        contact.angle_rad,
        desired_angle_rad,
        desired_torque_nm,
    )
    x = _operating_point(ode, contact, torque)
    controller.reset(period_s)
    meas = _measure(ode, x, contact, time_s)
    y = np.array(
        [meas.angle_rad, meas.velocity_rad_s, meas.p1_pa, meas.p2_pa, meas.contact_torque_nm]
    )
    state = np.array(controller.steady_state(meas))
    controller.set_state(tuple(state))
    current = controller.update(meas).current_a
    steps = np.array(controller.STATE_STEPS[: len(state)])
    a_c, b_c, c_c, d_c = _controller_jacobians(controller, state, y, time_s, steps)
    # A state the tick never moves (the static pressure law's washout low-pass) is a pole
    # at exactly 1 that nothing excites: left out.
    moving = [
        j
        for j in range(len(state))
        if not (a_c[j, j] == 1.0 and not np.any(np.delete(a_c[j], j)) and not np.any(b_c[j]))
    ]
    a_c, b_c, c_c = a_c[np.ix_(moving, moving)], b_c[moving], c_c[:, moving]
    a_p, b_p = _plant_jacobians(ode, x, current, contact)
    n = len(x)
    block = np.zeros((n + 1, n + 1))
    block[:n, :n] = a_p
    block[:n, n] = b_p
    held = expm(block * period_s)
    phi, gamma = held[:n, :n], held[:n, n : n + 1]
    c = _measurement_matrix(n, contact)
    top = np.hstack([phi + gamma @ d_c @ c, gamma @ c_c])
    bottom = np.hstack([b_c @ c, a_c])
    return np.vstack([top, bottom]), float(x[THETA]), -torque


def verdict(
    matrix: np.ndarray,
    period_s: float,
    angle_rad: float,
    torque_nm: float,
    speeds: tuple[int, int] | None = None,
) -> LoopVerdict:
    """Stability (spectral radius) and the least damped oscillatory mode of a closed-loop
    tick matrix; ``speeds``: where the link's and a folded actuator's rotor's speeds sit in
    its state, to tell the rotor's own mode (:data:`~hydromj.design.poles.ROTOR_SHARE`) from
    the loop's (:func:`~hydromj.design.poles.loop_modes`)."""
    modes = loop_modes(matrix, period_s, () if speeds is None else (speeds,))
    radius = modes.spectral_radius
    settling = math.log(50.0) * period_s / -math.log(radius) if 0 < radius < 1 else math.inf
    return LoopVerdict(
        radius < 1.0,
        radius,
        modes.frequency_hz,
        modes.damping_ratio,
        angle_rad,
        torque_nm,
        settling_time_s=settling,
        rotor_frequency_hz=modes.rotor_frequency_hz,
        rotor_damping_ratio=modes.rotor_damping_ratio,
    )


def rule_model(spec: RunSpec, scene: Scene) -> ReducedModel:
    """The controller's model as the rule uses it: the spec's, without its friction term.
    The feed-forward's F_c tanh(θ̇_I / v_s) has a slope of F_c / v_s at rest (100 N·m·s/rad
    for the elbow) that only the plant's dry friction, a relay at rest with no linear twin,
    balances: both are left out."""
    return spec.with_changes({"model.friction_torque_nm": 0.0}).nominal_model(scene)


def hand_built_verdict(
    spec: RunSpec,
    contact: Contact | None = None,
    *,
    scene: Scene | None = None,
    model: ReducedModel | None = None,
) -> LoopVerdict:
    """The hand-built rule (:class:`PlantODE`, the contact a spring and damper): the
    linearised loop of a RunSpec (impedance controller) at its settled contact:
    the environment of the spec unless ``contact`` is given; the setpoints the trajectory
    and the desired torque have where the contact settles (the end of the run; for taps, the
    end of the last pressed hold). ``scene`` and ``model`` (the
    :func:`rule_model`), when given, spare deriving them again for variations of one spec
    that leave the plant alone (its contact, impedance or gains)."""
    if spec.controller != "impedance":
        raise ParameterError("the full-loop rule judges the impedance controller")
    scene = scene or spec.load_scene()
    if contact is None:
        contact = spec_contact(spec)
    controller = spec.make_controller(scene, model or rule_model(spec, scene))
    end, desired_angle, desired_torque = settled_setpoints(spec)
    period = 1.0 / spec.run.control_rate_hz
    try:
        matrix, angle, torque = closed_loop_matrix(
            scene,
            spec.hydraulics,
            controller,
            contact,
            desired_angle,
            desired_torque,
            period,
            end,
        )
    except InfeasibleError as exc:
        return infeasible_verdict(str(exc))
    return verdict(matrix, period, angle, torque)


def spec_contact(spec: RunSpec) -> Contact:
    """The contact of a spec's environment: the stiffness the link feels, at its angle."""
    env = spec.environment
    if env is None or env.face_body is None:
        raise ParameterError(
            f"scene {spec.scene!r} has no environment the link presses: give the contact "
            "stiffness and angle"
        )
    return Contact(env.stiffness_felt_nm_rad(), env.contact_angle_rad, env.face_damping_nm_s_rad())
