"""The paper's controller for an arm of N hydraulic joints, in joint or in task space.

Each tick, for the measured joint angles, rates, chamber pressures and the environment's
wrench on the tool (``W = (F_x, F_z, M_φ)`` at the task point, in the world):

1. **Impedance filters** (eq. 19). In joint space one per joint, driven by
   ``τ_e = Jᵀ W`` and ``τ_d = Jᵀ F_d``. In task space one per task axis (x, z, pitch),
   driven by ``W`` and ``F_d`` themselves; their trajectory becomes joint references by
   damped least-squares inverse kinematics (:mod:`hydromj.control.task_space`).
2. **Feed-forward** (eqs. 21-22 for N joints): the load pressure each vane must give for
   the impedance trajectory is ``P_LI = (τ_rb + b_v q̇ + F_c s(q̇) - τ_e) / D_v`` with
   ``τ_rb = M(q) q̈ + c(q, q̇) + g(q)`` from the controller's *nominal* rigid-body model (its
   own MuJoCo model, :class:`~hydromj.control.task_space.RigidBodyModel`), the vane's seal
   friction from its reduced model; its rate is the derivative along the trajectory (a
   central difference of the inverse dynamics); each joint's current from its reduced
   hydraulic model (eqs. 9, 22), half a tick on as the elbow's.
3. **Feedback** (eq. 23) per joint, then saturation at each valve's current limit.

``variant="robust"`` is the elbow's contact-robust variant on every filter: the
feed-forward's motion (its rates, half a tick on) follows each filter driven by a slow
low-pass of the measured force instead of the force itself, its pose term still at the
impedance trajectory, the feedback still tracking it
(:mod:`hydromj.control.impedance_controller`).

With one joint, no coupling, and ``τ_rb = J θ̈ + b θ̇ + W sin θ`` this is the elbow's
controller (:func:`~hydromj.control.impedance_tick.impedance_tick`); it shares its filter
code (:func:`~hydromj.control.impedance_tick.filter_tick`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from hydromj.control.base import saturate
from hydromj.control.design import settled_contact_torque
from hydromj.control.feedback import FeedbackGains, feedback_current
from hydromj.control.impedance_controller import check_variant
from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.control.impedance_tick import (
    P_KP,
    P_KPL,
    P_KV,
    P_LIMIT,
    P_WASHOUT,
    S_LOWPASS,
    S_SIZE,
    S_STARTED,
    S_V,
    filter_tick,
    parameter_row,
)
from hydromj.control.reduced_model import (
    ReducedModel,
    current_for,
    flow_for,
    pressure_for_rigid,
    pressure_rate_for_rigid,
)
from hydromj.control.task_space import (
    KinematicsParams,
    RigidBodyModel,
    joint_motion,
    solve_pose,
)
from hydromj.errors import ParameterError
from hydromj.params import param, validate

SPACES = ("joint", "task")
"""``joint``: an impedance per joint; ``task``: one per task axis (x, z, pitch)."""

TASK_AXES = ("x", "z", "pitch")
"""The task coordinates: the task point's x and z [m], its pitch about -y [rad]."""


def check_space(space: str) -> None:
    """Refuse a space that is not one of :data:`SPACES`, naming the key."""
    if space not in SPACES:
        raise ParameterError(f"controller.space {space!r} unknown; known: {', '.join(SPACES)}")


@dataclasses.dataclass(frozen=True)
class TaskImpedanceParams:
    """The desired impedance of the tool in task space (eq. 19 per axis, Cartesian): the
    paper's §5.2 numbers read per metre (M_d = 1 kg, B_d = 700 N·s/m, K_d = 4900 N/m:
    ω_n = 70 rad/s, ζ = 5) with a force gain for a stiff surface (the paper's K_f = 50 would
    put K_f K_e far past the full-loop limit on a 1e4 N/m wall); the pitch axis alike with
    the inertia of a 0.2 m lever."""

    mass_kg: float = param(1.0, "kg", 1e-4, 1e4, "M_d: the paper's 1, per metre")
    damping_n_s_m: float = param(700.0, "N·s/m", 0.0, 1e7, "B_d: the paper's 700, per metre")
    stiffness_n_m: float = param(4900.0, "N/m", 0.0, 1e8, "K_d: the paper's 4900, per metre")
    force_gain: float = param(
        1.0, "1", 0.0, 1e4, "K_f: force/force; our choice for a 1e4 N/m surface"
    )
    rotational_inertia_kg_m2: float = param(
        0.04, "kg·m^2", 1e-6, 1e4, "M_d of the pitch: 1 kg at 0.2 m"
    )
    rotational_damping_nm_s_rad: float = param(
        28.0, "N·m·s/rad", 0.0, 1e7, "B_d of the pitch: the translation's ζ = 5 at 70 rad/s"
    )
    rotational_stiffness_nm_rad: float = param(
        196.0, "N·m/rad", 0.0, 1e8, "K_d of the pitch: ω_n = 70 rad/s"
    )
    torque_gain: float = param(1.0, "1", 0.0, 1e4, "K_f of the pitch: torque/torque")
    force_rate_cutoff_hz: float = param(
        50.0, "Hz", 0.1, 1e4, "cut-off of the filtered force derivative (as the elbow's)"
    )
    feedforward_force_cutoff_hz: float = param(
        10.0,
        "Hz",
        0.0,
        1e4,
        "robust variant: low-pass of the force that drives the feed-forward's motion (as the "
        "elbow's); unused by the paper's variant",
    )

    def __post_init__(self) -> None:
        validate(self)

    def axes(self) -> tuple[ImpedanceParams, ImpedanceParams, ImpedanceParams]:
        """Eq. 19's parameters per task axis (x, z, pitch), in the filter's terms."""
        translation = ImpedanceParams(
            inertia_kg_m2=self.mass_kg,
            damping_nm_s_rad=self.damping_n_s_m,
            stiffness_nm_rad=self.stiffness_n_m,
            torque_gain=self.force_gain,
            torque_rate_cutoff_hz=self.force_rate_cutoff_hz,
            feedforward_torque_cutoff_hz=self.feedforward_force_cutoff_hz,
        )
        pitch = ImpedanceParams(
            inertia_kg_m2=self.rotational_inertia_kg_m2,
            damping_nm_s_rad=self.rotational_damping_nm_s_rad,
            stiffness_nm_rad=self.rotational_stiffness_nm_rad,
            torque_gain=self.torque_gain,
            torque_rate_cutoff_hz=self.force_rate_cutoff_hz,
            feedforward_torque_cutoff_hz=self.feedforward_force_cutoff_hz,
        )
        return translation, translation, pitch


def settled_contact_force(
    axis: ImpedanceParams,
    stiffness_n_m: float,
    face_m: float,
    desired_m: float,
    force_desired_n: float,
    normal: float = 1.0,
) -> float:
    """The force [N] a surface of stiffness ``K_e`` met at ``face_m`` along one task axis
    applies to the tool when that axis's eq. 19 settles against it (tracked exactly, the
    setpoints held): the elbow's :func:`~hydromj.control.design.settled_contact_torque` in
    Cartesian form, ``normal`` +1 for a surface ahead along the axis (pressed towards +),
    -1 for one behind (a table below, pressed towards -z)."""
    push = settled_contact_torque(
        axis, stiffness_n_m, normal * face_m, normal * desired_m, normal * force_desired_n
    )
    return -normal * push


class ArmMeasurement(NamedTuple):
    """What the arm's controller reads each tick, SI: joint angles [rad] and rates
    [rad/s], each vane's chamber pressures [Pa], and the wrench the environment applies to
    the tool at the task point, in the world ``(F_x [N], F_z [N], M_φ [N·m])``."""

    time_s: float
    q: np.ndarray
    v: np.ndarray
    p1_pa: np.ndarray
    p2_pa: np.ndarray
    wrench: np.ndarray


Setpoints = Callable[[float], np.ndarray]
"""``t -> (k, 4)``: per axis the desired value and its first three rates."""
Forces = Callable[[float], np.ndarray]
"""``t -> (3, 3)``: per task axis the desired force (or torque) the tool applies to the
environment and its first two rates."""


SIGNALS_PER_JOINT = ("desired_rad", "impedance_rad", "impedance_rad_s", "load_pressure_ref_pa")
SIGNALS_PER_JOINT += ("current_ff_a", "current_fb_a", "current_unsaturated_a")
SIGNALS_PER_AXIS = ("desired", "impedance", "actual", "wrench", "force_desired")


class ArmImpedanceController:
    """``i_j = sat(i_ff,j + i_fb,j)`` for every joint of an arm (see the module's text).

    ``joints`` are the reduced models (eqs. 9-10) of the joints' vanes and valves, in the
    rigid-body model's joint order: their displacement, compliance, leakage, supply drop,
    flow gain, and their seals' viscous (``damping``) and Coulomb friction; their inertia
    and gravity fields are not used (``M(q)`` and ``g(q)`` come from ``rigid``).
    """

    def __init__(
        self,
        rigid: RigidBodyModel,
        joints: Sequence[ReducedModel],
        gains: Sequence[FeedbackGains],
        space: str = "joint",
        joint_impedance: ImpedanceParams | None = None,
        task_impedance: TaskImpedanceParams | None = None,
        joint_setpoints: Setpoints | None = None,
        task_setpoints: Setpoints | None = None,
        forces: Forces | None = None,
        kinematics: KinematicsParams | None = None,
        pressure_step_s: float = 1e-4,
        variant: str = "paper",
    ) -> None:
        check_space(space)
        check_variant(variant)
        self.variant = variant
        n = rigid.dof_count
        if len(joints) != n or len(gains) != n:
            raise ParameterError(
                f"the arm's controller needs a reduced model and gains per joint ({n}), "
                f"got {len(joints)} and {len(gains)}"
            )
        if space == "joint" and joint_setpoints is None:
            raise ParameterError("a joint-space controller needs joint setpoints")
        if space == "task" and task_setpoints is None:
            raise ParameterError("a task-space controller needs task setpoints")
        self.rigid, self.space, self.n = rigid, space, n
        self.joints = tuple(joints)
        self.gains = tuple(gains)
        self.joint_impedance = joint_impedance or ImpedanceParams()
        self.task_impedance = task_impedance or TaskImpedanceParams()
        self.joint_setpoints = joint_setpoints
        self.task_setpoints = task_setpoints
        self.forces = forces or (lambda t: np.zeros((3, 3)))
        self.kinematics = kinematics or KinematicsParams()
        self.pressure_step_s = pressure_step_s
        self.signal_names = tuple(
            f"{name}/{k}" for k in range(n) for name in SIGNALS_PER_JOINT
        ) + tuple(f"task/{name}/{axis}" for name in SIGNALS_PER_AXIS for axis in TASK_AXES)
        self._rows: list[tuple[float, ...]] = []
        self.period_s = 0.0

    def reset(self, period_s: float) -> None:
        """Prepare to run every ``period_s`` [s]; the filters start at the first reading."""
        if not period_s > 0:
            raise ParameterError(f"ArmImpedanceController: period_s = {period_s!r} must be > 0")
        self.period_s = period_s
        robust = self.variant == "robust"
        self._rows = [parameter_row(self.joint_impedance, g, period_s, robust) for g in self.gains]
        axes = self.task_impedance.axes()
        self._task_rows = [parameter_row(a, self.gains[0], period_s, robust) for a in axes]
        self._joint_states = [[0.0] * S_SIZE for _ in range(self.n)]
        self._task_states = [[0.0] * S_SIZE for _ in range(3)]
        self._q_ref: np.ndarray | None = None
        self._q_desired: np.ndarray | None = None

    def state_vector(self) -> np.ndarray:
        """Everything the controller carries between ticks, flat (the filters' rows, joint
        then task axes, and the task space's last joint solution): for the full-loop rule,
        which differences the tick map through :meth:`set_state_vector`."""
        if not self._rows:
            raise ParameterError("ArmImpedanceController used before reset(period_s)")
        q_ref = self._q_ref if self._q_ref is not None else np.full(self.n, np.nan)
        rows = [*self._joint_states, *self._task_states]
        return np.concatenate([np.ravel(rows), q_ref])

    def set_state_vector(self, values: np.ndarray) -> None:
        """Continue from a :meth:`state_vector` (as if running)."""
        k = S_SIZE * (self.n + 3)
        rows = np.asarray(values[:k], dtype=float).reshape(self.n + 3, S_SIZE)
        self._joint_states = [list(row) for row in rows[: self.n]]
        self._task_states = [list(row) for row in rows[self.n :]]
        q_ref = np.asarray(values[k:], dtype=float)
        self._q_ref = None if np.isnan(q_ref).any() else q_ref.copy()

    def state_steps(self) -> np.ndarray:
        """The central differences' step for each of :meth:`state_vector` (the full-loop
        rule's): 1e-6 for every filter state, 0 for the filters' started flags (constants)."""
        steps = np.full(len(self.state_vector()), 1e-6)
        steps[S_STARTED : (self.n + 3) * S_SIZE : S_SIZE] = 0.0
        return steps

    def update(self, m: ArmMeasurement) -> tuple[np.ndarray, np.ndarray]:
        """The valve currents [A] per joint and the tick's signals (:attr:`signal_names`)."""
        if not self._rows:
            raise ParameterError("ArmImpedanceController used before reset(period_s)")
        rigid, n, t = self.rigid, self.n, m.time_s
        jacobian = rigid.task_jacobian(m.q)
        force_desired = self.forces(t)
        tau = jacobian.T @ m.wrench
        torque_rates = np.zeros(n)
        pose = rigid.task_pose(m.q)
        task_signals = np.zeros((len(SIGNALS_PER_AXIS), 3))
        task_signals[2], task_signals[3], task_signals[4] = pose, m.wrench, force_desired[:, 0]
        if self.space == "joint":
            desired = self.joint_setpoints(t)
            tau_desired = (jacobian.T @ force_desired).reshape(n, 3)  # τ_d and two rates
            now, mid = np.zeros((3, n)), np.zeros((4, n))
            for k in range(n):
                out = filter_tick(
                    self._rows[k],
                    self._joint_states[k],
                    desired[k],
                    tau_desired[k],
                    m.q[k],
                    m.v[k],
                    tau[k],
                )
                now[:, k], mid[:, k], torque_rates[k] = out[:3], out[3:7], out[7]
                now[2, k] = self._mean_acceleration(self._joint_states[k], out[1])
            task_signals[0] = rigid.task_pose(desired[:, 0])
            task_signals[1] = rigid.task_pose(now[0])
        else:
            desired_task = self.task_setpoints(t)
            task_rate = jacobian @ m.v
            task_now, task_mid = np.zeros((3, 3)), np.zeros((4, 3))
            wrench_rates = np.zeros(3)
            for k in range(3):
                out = filter_tick(
                    self._task_rows[k],
                    self._task_states[k],
                    desired_task[k],
                    force_desired[k],
                    pose[k],
                    task_rate[k],
                    m.wrench[k],
                )
                task_now[:, k], task_mid[:, k], wrench_rates[k] = out[:3], out[3:7], out[7]
                task_now[2, k] = self._mean_acceleration(self._task_states[k], out[1])
            if self._q_ref is None:
                self._q_ref = np.array(m.q, dtype=float)
            q_now = solve_pose(rigid, task_now[0], self._q_ref, self.kinematics)
            q_mid = solve_pose(rigid, task_mid[0], q_now, self.kinematics)
            self._q_ref = q_now
            v_now, a_now, _ = joint_motion(
                rigid, q_now, task_now[1], task_now[2], np.zeros(3), self.kinematics
            )
            v_mid, a_mid, j_mid = joint_motion(
                rigid, q_mid, task_mid[1], task_mid[2], task_mid[3], self.kinematics
            )
            now = np.array([q_now, v_now, a_now])
            mid = np.array([q_mid, v_mid, a_mid, j_mid])
            torque_rates = jacobian.T @ wrench_rates
            desired = np.zeros((n, 4))  # for the traces: the desired pose's joints
            start = q_now if self._q_desired is None else self._q_desired
            self._q_desired = solve_pose(rigid, desired_task[:, 0], start, self.kinematics)
            desired[:, 0] = self._q_desired
            task_signals[0] = desired_task[:, 0]
            task_signals[1] = task_now[0]
        return self._joint_currents(m, desired[:, 0], now, mid, tau, torque_rates, task_signals)

    def _mean_acceleration(self, state, velocity: float) -> float:
        """The filter's mean acceleration over the tick just stepped, ``(v(t + T) - v(t)) /
        T``: the pressure reference's. The tick-start sample of a filter whose fast pole
        ``B_d / M_d`` (700 1/s for the paper's numbers) is near the tick rate is biased by
        ``B_d / M_d`` times the held input's lag, a 1 kHz sawtooth no arm follows: on
        ``arm_reach`` it put the pressure reference 4 N·m off the shoulder's and the
        pressure feedback tripled the tracking error."""
        return (state[S_V] - velocity) / self.period_s

    def _joint_currents(self, m, desired, now, mid, tau, torque_rates, task_signals):
        """The feed-forward from the nominal rigid body and each joint's reduced model, the
        feedback of eq. 23, the saturation; the signals of the tick."""
        rigid, n = self.rigid, self.n
        x, v, a = now
        x_mid, v_mid, a_mid, j_mid = mid
        rigid_now = rigid.inverse_dynamics(x, v, a)
        rigid_mid = rigid.inverse_dynamics(x_mid, v_mid, a_mid)
        h = self.pressure_step_s  # the derivative along the trajectory, centrally
        ahead = rigid.inverse_dynamics(x_mid + h * v_mid, v_mid + h * a_mid, a_mid + h * j_mid)
        behind = rigid.inverse_dynamics(x_mid - h * v_mid, v_mid - h * a_mid, a_mid - h * j_mid)
        rigid_rate = (ahead - behind) / (2.0 * h)
        currents = np.zeros(n)
        signals = np.zeros((n, len(SIGNALS_PER_JOINT)))
        for k in range(n):
            r, p = self.joints[k].vector, self._rows[k]
            tau_mid = tau[k] + 0.5 * self.period_s * torque_rates[k]
            p_ref = pressure_for_rigid(r, rigid_now[k], v[k], tau[k])
            p_mid = pressure_for_rigid(r, rigid_mid[k], v_mid[k], tau_mid)
            p_rate = pressure_rate_for_rigid(r, rigid_rate[k], v_mid[k], a_mid[k], torque_rates[k])
            i_ff = current_for(r, flow_for(r, v_mid[k], p_mid, p_rate), p_mid)
            state = self._joint_states[k]
            i_fb, state[S_LOWPASS] = feedback_current(
                p[P_KP],
                p[P_KV],
                p[P_KPL],
                p[P_WASHOUT],
                state[S_LOWPASS],
                x[k] - m.q[k],
                v[k] - m.v[k],
                p_ref - (m.p1_pa[k] - m.p2_pa[k]),
            )
            raw = i_ff + i_fb
            currents[k] = saturate(raw, p[P_LIMIT])
            signals[k] = (desired[k], x[k], v[k], p_ref, i_ff, i_fb, raw)
        return currents, np.concatenate([signals.ravel(), task_signals.ravel()])


def loop_gains_for(
    model: ReducedModel,
    position_gain_1_s: float,
    velocity_gain: float,
    pressure_gain_rad_s_pa: float,
    current_limit_a: float,
) -> FeedbackGains:
    """Eq. 23's gains [A/rad, A·s/rad, A/Pa] of one joint from loop gains that hold across
    valves and vanes: the vane speed an error asks, per error. The valve's no-load flow per
    ampere ``K_q = K √ΔP`` turns a current into the speed ``K_q / D_v`` per ampere, so
    ``K_p = ω_p D_v / K_q`` and likewise ``K_v``, ``K_pl``."""
    per_amp = model.flow_gain_m3_s_a_sqrt_pa * math.sqrt(model.pressure_drop_pa)
    scale = model.displacement_m3_per_rad / per_amp
    return FeedbackGains(
        kp_a_per_rad=position_gain_1_s * scale,
        kv_a_s_per_rad=velocity_gain * scale,
        kpl_a_per_pa=pressure_gain_rad_s_pa * scale,
        current_limit_a=current_limit_a,
    )


@dataclasses.dataclass(frozen=True)
class ArmLoopGains:
    """Eq. 23's feedback as loop gains (:func:`loop_gains_for`), the same for every joint
    whatever its valve and vane. The paper's §5.2 gains (K_p = 7 A/rad, K_v = 0.2 A·s/rad,
    K_pl = 0.0003 A/psi) on the SARCOS elbow's jet-pipe valve and vane (K_q = 3.93e-5
    m³/(s·A) at no load, D_v = 5e-6 m³/rad) are 55 1/s, 1.57 and 3.42e-7 rad/(s·Pa) (a test
    recomputes them); on the arm's 200 Hz spool valves they ring at 135 Hz, measured on
    ``arm_wall_press`` (its wrist sensor ±100 N in free space): the defaults keep the
    paper's pressure gain, drop the velocity gain and lower the position gain to 30 1/s,
    quiet there."""

    position_gain_1_s: float = param(
        30.0, "1/s", 0.0, 1e5, "ω_p = K_p K_q / D_v; the paper's elbow 55 rang on the arm"
    )
    velocity_gain: float = param(
        0.0, "1", 0.0, 1e3, "K_v K_q / D_v; the paper's elbow 1.57 rang on the arm"
    )
    pressure_gain_rad_s_pa: float = param(
        3.42e-7, "rad/(s·Pa)", 0.0, 1e-3, "K_pl K_q / D_v: the paper's 0.0003 A/psi"
    )
    pressure_washout_hz: float = param(
        0.0,
        "Hz",
        0.0,
        1e3,
        "corner of the pressure feedback's washout (as the elbow's); 0 = static, as the paper",
    )

    def __post_init__(self) -> None:
        validate(self)

    def for_joint(self, model: ReducedModel, current_limit_a: float) -> FeedbackGains:
        """One joint's gains of eq. 23 [A/rad, A·s/rad, A/Pa] and its washout."""
        gains = loop_gains_for(
            model,
            self.position_gain_1_s,
            self.velocity_gain,
            self.pressure_gain_rad_s_pa,
            current_limit_a,
        )
        return dataclasses.replace(gains, pressure_washout_hz=self.pressure_washout_hz)
