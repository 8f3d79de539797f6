"""The paper's controller for an arm of N hydraulic joints, in joint or in task space: its
parameter sets, its loop gains per joint, the settled contact force of a task axis, and what
it reads each tick (:class:`ArmMeasurement`). The tick itself
(:func:`~hydromj.bridge.arm_tick.arm_update`: eq. 19's filters per joint or task axis, the
feed-forward of eqs. 21-22 from the nominal rigid-body model and each joint's reduced model,
eq. 23's feedback and the saturation) calls MuJoCo's inverse dynamics and kinematics, so it
sits in :mod:`hydromj.bridge`, run by :class:`~hydromj.sim.arm_control.
ArmImpedanceController` and by the compiled loop alike.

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
from typing import NamedTuple

import numpy as np

from hydromj.control.cylinder_model import CylinderReducedModel, valve_flow
from hydromj.control.design import settled_contact_torque
from hydromj.control.feedback import FeedbackGains
from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.control.reduced_model import (
    ReducedModel,
)
from hydromj.errors import ParameterError, unknown_choice
from hydromj.params import param, validate

SPACES = ("joint", "task")
"""``joint``: an impedance per joint; ``task``: one per task axis (x, z, pitch)."""

TASK_AXES = ("x", "z", "pitch")
"""The task coordinates: the task point's x and z [m], its pitch about -y [rad]."""


FORCE_SOURCES = ("sensor", "pressures")
"""What the filters react to: ``sensor``, the wrist force/torque sensor's wrench on the tool;
``pressures``, the wrench the actuators' chamber pressures say, less the nominal rigid body
and friction (force-sensorless, as virtual decomposition control estimates it)."""


def check_force_source(source: str) -> None:
    """Refuse a force source that is not one of :data:`FORCE_SOURCES`, naming the key."""
    if source not in FORCE_SOURCES:
        raise ParameterError(unknown_choice("controller.force_source", source, FORCE_SOURCES))


def check_space(space: str) -> None:
    """Refuse a space that is not one of :data:`SPACES`, naming the key."""
    if space not in SPACES:
        raise ParameterError(unknown_choice("controller.space", space, SPACES))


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
    [rad/s], each actuator's chamber pressures [Pa], the wrench the environment applies to
    the tool at the task point, in the world ``(F_x [N], F_z [N], M_φ [N·m])``, and the
    supply's pressure [Pa] (a cylinder joint's valve law reads it; NaN: its model's own)."""

    time_s: float
    q: np.ndarray
    v: np.ndarray
    p1_pa: np.ndarray
    p2_pa: np.ndarray
    wrench: np.ndarray
    supply_pa: float = math.nan


SIGNALS_PER_JOINT = ("desired_rad", "impedance_rad", "impedance_rad_s", "load_pressure_ref_pa")
SIGNALS_PER_JOINT += ("current_ff_a", "current_fb_a", "current_unsaturated_a")
SIGNALS_PER_AXIS = ("desired", "impedance", "actual", "wrench", "force_desired")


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


def cylinder_loop_gains_for(
    model: CylinderReducedModel,
    lever_m: float,
    position_gain_1_s: float,
    velocity_gain: float,
    pressure_gain_rad_s_pa: float,
    current_limit_a: float,
) -> FeedbackGains:
    """Eq. 23's gains [A/rad, A·s/rad, A/Pa] of a joint a cylinder turns, from the same loop
    gains as a vane's (:func:`loop_gains_for`): its valve's no-load flow into the cap side
    per ampere ``K_q`` (:func:`~hydromj.control.cylinder_model.valve_flow` at ``p_L = 0``)
    turns a current into the joint speed ``K_q / (A1 |ρ|)`` per ampere at the lever arm
    ``lever_m`` [m/rad] (the start pose's), so ``K_p = ω_p A1 |ρ| / K_q`` and likewise."""
    per_amp = valve_flow(model.vector, 1.0, 0.0)
    scale = model.cap_area_m2 * abs(lever_m) / per_amp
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

    def for_joint(
        self,
        model: ReducedModel | CylinderReducedModel,
        current_limit_a: float,
        lever_m: float = 1.0,
    ) -> FeedbackGains:
        """One joint's gains of eq. 23 [A/rad, A·s/rad, A/Pa] and its washout: a vane's, or
        a cylinder's at the lever arm ``lever_m`` [m/rad]."""
        loop = (self.position_gain_1_s, self.velocity_gain, self.pressure_gain_rad_s_pa)
        if isinstance(model, CylinderReducedModel):
            gains = cylinder_loop_gains_for(model, lever_m, *loop, current_limit_a)
        else:
            gains = loop_gains_for(model, *loop, current_limit_a)
        return dataclasses.replace(gains, pressure_washout_hz=self.pressure_washout_hz)
