"""A folded actuator's implicit block: the hydraulics, the vane rotor and the shaft to the link.

The rotor is light (2e-3 kg·m² on the elbow) and its shaft stiff: against the hydraulic
stiffness and the shaft, its modes run at thousands of rad/s. Integrated inside the block,
implicitly with the pressures that drive it, they no longer bound MuJoCo's step; MuJoCo
integrates the link alone, pulled by the shaft torque (:func:`shaft_torque`).

Block state ``z`` (:data:`~hydromj.hydraulics.layout.N_BLOCK_STATES`): the hydraulic states,
the rotor's angle and speed, and the link's angle. Over one MuJoCo step the link moves at
its step-start speed ``u[VANE_SPEED]`` (``dθ/dt = ω``): the block sees the link's motion to
first order, MuJoCo the rotor's torque at the step's start. Rotor:
``J_v ω̇_v = D_v (P1 − P2) − b_v ω_v − K_s (θ_v − θ) − c_s (ω_v − ω)``.
"""

from __future__ import annotations

import numpy as np

from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    CHAMBER2_PRESSURE,
    CURRENT,
    LINK_ANGLE,
    P_DV,
    P_ROTOR_DAMPING,
    P_ROTOR_INERTIA,
    P_SHAFT_DAMPING,
    P_SHAFT_STIFFNESS,
    ROTOR_ANGLE,
    ROTOR_SPEED,
    VANE_SPEED,
)
from hydromj.hydraulics.truth_model import chamber_terms, hydraulic_jacobian, hydraulic_rhs


@jitable
def shaft_torque(
    rotor_angle: float, rotor_speed: float, link_angle: float, link_speed: float, p: np.ndarray
) -> float:
    """``K_s (θ_v − θ) + c_s (ω_v − ω)`` [N·m]: what the shaft applies to the link."""
    return p[P_SHAFT_STIFFNESS] * (rotor_angle - link_angle) + p[P_SHAFT_DAMPING] * (
        rotor_speed - link_speed
    )


@jitable
def block_rhs(z: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """dz/dt of a folded block (module docstring); ``u``: the current [A], and the link's
    angle (unused: the block carries it) and speed [rad/s] at the step's start."""
    hydraulic_rhs(z, u[CURRENT], z[ROTOR_ANGLE], z[ROTOR_SPEED], p, out)
    twist = shaft_torque(z[ROTOR_ANGLE], z[ROTOR_SPEED], z[LINK_ANGLE], u[VANE_SPEED], p)
    drive = p[P_DV] * (z[CHAMBER1_PRESSURE] - z[CHAMBER2_PRESSURE])
    out[ROTOR_ANGLE] = z[ROTOR_SPEED]
    out[ROTOR_SPEED] = (drive - p[P_ROTOR_DAMPING] * z[ROTOR_SPEED] - twist) / p[P_ROTOR_INERTIA]
    out[LINK_ANGLE] = u[VANE_SPEED]


@jitable
def block_jacobian(z: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """d(:func:`block_rhs`)/dz, analytic: the hydraulics' own Jacobian, the chambers' terms in
    the rotor's angle (the volumes ``V_0 ± D_v θ_v``) and speed (the displaced flow), and the
    rotor's row."""
    out[:, :] = 0.0
    hydraulic_jacobian(z, u[CURRENT], z[ROTOR_ANGLE], z[ROTOR_SPEED], p, out)
    dv = p[P_DV]
    volume1, volume2, beta1, beta2, flow1, flow2 = chamber_terms(
        z, z[ROTOR_ANGLE], z[ROTOR_SPEED], p
    )
    out[CHAMBER1_PRESSURE, ROTOR_ANGLE] = -beta1 * flow1 * dv / (volume1 * volume1)
    out[CHAMBER2_PRESSURE, ROTOR_ANGLE] = beta2 * flow2 * dv / (volume2 * volume2)
    out[CHAMBER1_PRESSURE, ROTOR_SPEED] = -beta1 * dv / volume1
    out[CHAMBER2_PRESSURE, ROTOR_SPEED] = beta2 * dv / volume2
    inertia = p[P_ROTOR_INERTIA]
    out[ROTOR_ANGLE, ROTOR_SPEED] = 1.0
    out[ROTOR_SPEED, CHAMBER1_PRESSURE] = dv / inertia
    out[ROTOR_SPEED, CHAMBER2_PRESSURE] = -dv / inertia
    out[ROTOR_SPEED, ROTOR_ANGLE] = -p[P_SHAFT_STIFFNESS] / inertia
    out[ROTOR_SPEED, ROTOR_SPEED] = -(p[P_ROTOR_DAMPING] + p[P_SHAFT_DAMPING]) / inertia
    out[ROTOR_SPEED, LINK_ANGLE] = p[P_SHAFT_STIFFNESS] / inertia


@jitable
def joint_torque(
    act: np.ndarray,
    act_adr: int,
    joint_angle: float,
    joint_speed: float,
    p: np.ndarray,
) -> float:
    """The torque an actuator applies to the joint it drives [N·m], from its activation at
    ``act[act_adr:]``: the vane's ``D_v (P1 − P2)``, or a folded actuator's shaft torque
    on the link at ``joint_angle`` [rad], ``joint_speed`` [rad/s]."""
    if p[P_ROTOR_INERTIA] > 0.0:
        return shaft_torque(
            act[act_adr + ROTOR_ANGLE], act[act_adr + ROTOR_SPEED], joint_angle, joint_speed, p
        )
    return p[P_DV] * (act[act_adr + CHAMBER1_PRESSURE] - act[act_adr + CHAMBER2_PRESSURE])
