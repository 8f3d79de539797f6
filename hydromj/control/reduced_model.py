"""The controller's reduced joint model (paper eqs. 9-10) and the feed-forward it yields
(eqs. 21-22).

    Q_L = V_t/(4β) Ṗ_L + D_v ω + R_v P_L,        Q_L = K i √(ΔP − sgn(i) P_L)      (9, 7)
    J θ̈ + b θ̇ + W sin θ + F_c s(θ̇) = D_v P_L + τ_e                               (10)

``P_L = P1 − P2`` [Pa], ``ΔP = P_S − P_R`` (supply above return) and ``τ_e`` is the torque the
environment applies to the link. The valve is ideal critical-centre with no leakage from
supply to return and the shaft is rigid, as in the paper. The paper also neglects friction;
we add an optional Coulomb term ``F_c s(θ̇)`` with the smooth sign
``s(v) = tanh(v / v_s)``. ``F_c = 0`` is the paper's model exactly.

**Square-root guard.** Eq. 22 divides by ``√(ΔP − sgn(Q) P_LI)``, which vanishes when the
impedance trajectory asks for a load pressure the supply cannot give. The argument is floored
at ``sqrt_guard_fraction · ΔP``: the feed-forward then stays finite (and large) and the
±1 A saturation limits it, instead of a division by zero or the root of a negative number.
"""

from __future__ import annotations

import dataclasses
import functools
import math

from hydromj.hydraulics.jit import jitable
from hydromj.params import param, validate

_REQUIRED = dataclasses.MISSING


@dataclasses.dataclass(frozen=True)
class ReducedModel:
    """Parameters of eqs. 9-10 as the controller believes them; build the nominal set from a
    plant with :func:`hydromj.sim.mechanics.nominal_reduced_model` and ``replace`` fields to
    study model mismatch."""

    inertia_kg_m2: float = param(_REQUIRED, "kg·m^2", 1e-9, 1e6, "J_t: vane and link, rigid")
    damping_nm_s_rad: float = param(_REQUIRED, "N·m·s/rad", 0.0, 1e6, "b_t: viscous")
    gravity_torque_nm: float = param(_REQUIRED, "N·m", 0.0, 1e6, "W_t of W_t sin(theta - theta_g)")
    friction_torque_nm: float = param(_REQUIRED, "N·m", 0.0, 1e6, "F_c: 0 in the paper")
    displacement_m3_per_rad: float = param(_REQUIRED, "m^3/rad", 1e-9, 1e-2, "D_v")
    total_volume_m3: float = param(_REQUIRED, "m^3", 1e-9, 1e-1, "V_t: both sides")
    bulk_modulus_pa: float = param(_REQUIRED, "Pa", 1e6, 1e11, "beta at the working pressure")
    leakage_m3_per_s_pa: float = param(
        _REQUIRED, "m^3/(s·Pa)", 0.0, 1e-8, "R_v of eq. 9 (nominal: plus the valve null leakage)"
    )
    pressure_drop_pa: float = param(_REQUIRED, "Pa", 1e5, 1e8, "P_S - P_R")
    flow_gain_m3_s_a_sqrt_pa: float = param(
        _REQUIRED, "m^3/(s·A·Pa^0.5)", 1e-15, 1e-3, "K of Q_L = K i sqrt(dP - sgn P_L)"
    )
    friction_smoothing_rad_s: float = param(
        0.02, "rad/s", 1e-6, 1e3, "v_s of the smooth sign tanh(v / v_s) of the friction term"
    )
    sqrt_guard_fraction: float = param(
        0.05, "1", 1e-6, 1.0, "floor of the eq. 22 root argument, share of P_S - P_R"
    )
    gravity_angle_rad: float = param(
        0.0,
        "rad",
        -math.pi,
        math.pi,
        "theta_g: where gravity's torque is nil, hanging (0: the paper's)",
    )

    def __post_init__(self) -> None:
        validate(self)

    @property
    def compliance_m3_pa(self) -> float:
        """V_t / (4 β) of eq. 9 [m^3/Pa]."""
        return self.total_volume_m3 / (4.0 * self.bulk_modulus_pa)

    @functools.cached_property
    def vector(self) -> tuple[float, ...]:
        """The model as the flat row the array functions read (``M_*`` indices, SI)."""
        return (
            self.inertia_kg_m2,
            self.damping_nm_s_rad,
            self.gravity_torque_nm,
            self.friction_torque_nm,
            self.displacement_m3_per_rad,
            self.compliance_m3_pa,
            self.leakage_m3_per_s_pa,
            self.pressure_drop_pa,
            self.flow_gain_m3_s_a_sqrt_pa,
            self.friction_smoothing_rad_s,
            self.sqrt_guard_fraction,
            self.gravity_angle_rad,
        )


# Where each parameter sits in ReducedModel.vector (and in the controller's parameter row).
M_INERTIA, M_DAMPING, M_GRAVITY, M_FRICTION, M_DISPLACEMENT, M_COMPLIANCE = range(6)
M_LEAKAGE, M_DROP, M_FLOW_GAIN, M_SMOOTHING, M_GUARD, M_GRAVITY_ANGLE = range(6, 12)
M_SIZE = 12


# The array functions: ``r`` is ReducedModel.vector (a tuple) on the plain path and a slice
# of the controller's parameter array on the compiled one; the same code runs both ways.
@jitable
def friction_torque(r, velocity_rad_s):
    """``F_c s(v)`` [N·m]: the smooth Coulomb term of eq. 10 (``s(v) = tanh(v / v_s)``)."""
    return r[M_FRICTION] * math.tanh(velocity_rad_s / r[M_SMOOTHING])


@jitable
def friction_torque_rate(r, velocity_rad_s, acceleration_rad_s2):
    """d/dt of :func:`friction_torque` [N·m/s]: ``F_c a / (v_s cosh²(v / v_s))``, 0 where
    cosh would overflow (past |v / v_s| ~ 700; it is 0 to rounding well before)."""
    slip = velocity_rad_s / r[M_SMOOTHING]
    if abs(slip) >= 300.0:
        return 0.0
    cosh = math.cosh(slip)  # squared as a product: numba and Python then agree bitwise
    return (r[M_FRICTION] * acceleration_rad_s2 / r[M_SMOOTHING]) / (cosh * cosh)


@jitable
def pressure_for(r, angle_rad, velocity_rad_s, acceleration_rad_s2, torque_nm):
    """P_L [Pa] of eq. 21 (see :func:`load_pressure_for`)."""
    return (
        r[M_INERTIA] * acceleration_rad_s2
        + r[M_DAMPING] * velocity_rad_s
        + r[M_GRAVITY] * math.sin(angle_rad - r[M_GRAVITY_ANGLE])
        + friction_torque(r, velocity_rad_s)
        - torque_nm
    ) / r[M_DISPLACEMENT]


@jitable
def pressure_rate_for(r, angle_rad, velocity_rad_s, acceleration_rad_s2, jerk_rad_s3, rate_nm_s):
    """dP_L/dt [Pa/s] (see :func:`load_pressure_rate_for`)."""
    return (
        r[M_INERTIA] * jerk_rad_s3
        + r[M_DAMPING] * acceleration_rad_s2
        + r[M_GRAVITY] * math.cos(angle_rad - r[M_GRAVITY_ANGLE]) * velocity_rad_s
        + friction_torque_rate(r, velocity_rad_s, acceleration_rad_s2)
        - rate_nm_s
    ) / r[M_DISPLACEMENT]


@jitable
def pressure_for_rigid(r, rigid_nm, velocity_rad_s, torque_nm):
    """P_L [Pa] of eq. 21 with the link's terms given whole, ``τ_rb = M(q) q̈ + c + g`` (an
    arm's, from its rigid-body model): ``(τ_rb + b v + F_c s(v) − τ_e) / D_v``; the inertia
    and gravity fields of ``r`` are not read."""
    return (
        rigid_nm + r[M_DAMPING] * velocity_rad_s + friction_torque(r, velocity_rad_s) - torque_nm
    ) / r[M_DISPLACEMENT]


@jitable
def pressure_rate_for_rigid(r, rigid_rate_nm_s, velocity_rad_s, acceleration_rad_s2, rate_nm_s):
    """dP_L/dt [Pa/s] of :func:`pressure_for_rigid` along the motion (``rigid_rate_nm_s``
    the rigid-body torque's own rate)."""
    return (
        rigid_rate_nm_s
        + r[M_DAMPING] * acceleration_rad_s2
        + friction_torque_rate(r, velocity_rad_s, acceleration_rad_s2)
        - rate_nm_s
    ) / r[M_DISPLACEMENT]


@jitable
def flow_for(r, velocity_rad_s, load_pressure_pa, load_pressure_rate_pa_s):
    """Q_L [m^3/s] of eq. 9 (see :func:`load_flow_for`)."""
    return (
        r[M_COMPLIANCE] * load_pressure_rate_pa_s
        + r[M_DISPLACEMENT] * velocity_rad_s
        + r[M_LEAKAGE] * load_pressure_pa
    )


@jitable
def current_for(r, load_flow_m3_s, load_pressure_pa):
    """i_ff [A] of eq. 22 (see :func:`feedforward_current`)."""
    direction = 1.0 if load_flow_m3_s >= 0.0 else -1.0
    drop = r[M_DROP]
    argument = max(drop - direction * load_pressure_pa, r[M_GUARD] * drop)
    return load_flow_m3_s / (r[M_FLOW_GAIN] * math.sqrt(argument))


def load_pressure_for(
    m: ReducedModel,
    angle_rad: float,
    velocity_rad_s: float,
    acceleration_rad_s2: float,
    torque_nm: float,
) -> float:
    """P_L [Pa] that moves the joint along the given motion against ``τ_e`` (eq. 21)."""
    return pressure_for(m.vector, angle_rad, velocity_rad_s, acceleration_rad_s2, torque_nm)


def load_pressure_rate_for(
    m: ReducedModel,
    angle_rad: float,
    velocity_rad_s: float,
    acceleration_rad_s2: float,
    jerk_rad_s3: float,
    torque_rate_nm_s: float,
) -> float:
    """dP_L/dt [Pa/s]: the time derivative of eq. 21."""
    return pressure_rate_for(
        m.vector, angle_rad, velocity_rad_s, acceleration_rad_s2, jerk_rad_s3, torque_rate_nm_s
    )


def load_flow_for(
    m: ReducedModel, velocity_rad_s: float, load_pressure_pa: float, load_pressure_rate_pa_s: float
) -> float:
    """Q_L [m^3/s] that gives this vane speed and load-pressure rate (eq. 9)."""
    return flow_for(m.vector, velocity_rad_s, load_pressure_pa, load_pressure_rate_pa_s)


def feedforward_current(m: ReducedModel, load_flow_m3_s: float, load_pressure_pa: float) -> float:
    """i_ff [A] of eq. 22: the valve current that passes ``Q_L`` at ``P_L`` (root guarded)."""
    return current_for(m.vector, load_flow_m3_s, load_pressure_pa)


def valve_load_flow(m: ReducedModel, current_a: float, load_pressure_pa: float) -> float:
    """Q_L [m^3/s] of the ideal valve (eq. 7); zero where ``P_L`` would exceed the supply."""
    direction = 1.0 if current_a >= 0.0 else -1.0
    argument = max(m.pressure_drop_pa - direction * load_pressure_pa, 0.0)
    return m.flow_gain_m3_s_a_sqrt_pa * current_a * math.sqrt(argument)


def reduced_rhs(
    m: ReducedModel,
    angle_rad: float,
    velocity_rad_s: float,
    load_pressure_pa: float,
    current_a: float,
    torque_nm: float,
) -> tuple[float, float, float]:
    """``(θ̇, θ̈, Ṗ_L)`` of the reduced plant (eqs. 7, 9, 10) driven by ``current_a``."""
    acceleration = (
        m.displacement_m3_per_rad * load_pressure_pa
        + torque_nm
        - m.damping_nm_s_rad * velocity_rad_s
        - m.gravity_torque_nm * math.sin(angle_rad - m.gravity_angle_rad)
        - m.friction_torque_nm * math.tanh(velocity_rad_s / m.friction_smoothing_rad_s)
    ) / m.inertia_kg_m2
    flow = valve_load_flow(m, current_a, load_pressure_pa)
    pressure_rate = (
        flow - m.displacement_m3_per_rad * velocity_rad_s - m.leakage_m3_per_s_pa * load_pressure_pa
    ) / m.compliance_m3_pa
    return velocity_rad_s, acceleration, pressure_rate
