"""A folded vane in a circuit: its rotor and the shaft to the link ride in the circuit's
implicit block (:mod:`.circuit_block`), as the elbow's folded actuator (:mod:`.rotor`), so
the oil column acts on the light rotor inside the block and MuJoCo sees the link alone,
pulled by the shaft (:func:`circuit_shaft_torque`).

In actuator coordinates (a vane's angle from its travel's end ``x``, gear 1): the rotor at
``x_r``, ``v_r``, the link at ``x_l``, ``v_l``,
``J_v dv_r/dt = F(P1, P2, x_r, v_r) - b_r v_r - K_s (x_r - x_l) - c_s (v_r - v_l)``, where
``F`` is the vane's own force on what it turns (:func:`~.circuit.branch_force`: the pressures'
torque, its seals' friction, its end stops), ``b_r`` the rotor's drag beyond the seals'.
"""

from __future__ import annotations

import numpy as np

from hydromj.hydraulics.circuit import branch_force
from hydromj.hydraulics.circuit_layout import (
    B_CAP_AREA,
    B_COULOMB,
    B_FRICTION_VELOCITY,
    B_ROD_AREA,
    B_ROTOR_DAMPING,
    B_ROTOR_INERTIA,
    B_SHAFT_DAMPING,
    B_SHAFT_STIFFNESS,
    B_STOP_DAMPING,
    B_STOP_STIFFNESS,
    B_STROKE,
    B_VISCOUS,
)
from hydromj.hydraulics.cylinder import end_stop_slopes, friction_slope
from hydromj.hydraulics.jit import jitable


@jitable
def circuit_shaft_torque(
    rotor_m: float, rotor_rate: float, link_m: float, link_rate: float, p: np.ndarray, pb: int
) -> float:
    """``K_s (x_r - x_l) + c_s (v_r - v_l)`` [N·m]: what a folded vane's shaft applies to its
    link; ``p[pb:]`` holds the branch's parameters."""
    return p[pb + B_SHAFT_STIFFNESS] * (rotor_m - link_m) + p[pb + B_SHAFT_DAMPING] * (
        rotor_rate - link_rate
    )


@jitable
def rotor_acceleration(
    cap_pa: float,
    rod_pa: float,
    rotor_m: float,
    rotor_rate: float,
    link_m: float,
    link_rate: float,
    p: np.ndarray,
    pb: int,
) -> float:
    """``dv_r/dt`` [rad/s^2] of a folded vane's rotor (module docstring); its parameters read
    before the force, whose terms branch (:mod:`.jit`)."""
    damping, inertia = p[pb + B_ROTOR_DAMPING], p[pb + B_ROTOR_INERTIA]
    twist = circuit_shaft_torque(rotor_m, rotor_rate, link_m, link_rate, p, pb)
    drive = branch_force(cap_pa, rod_pa, rotor_m, rotor_rate, p, pb)
    drag = damping * rotor_rate
    return (drive - drag - twist) / inertia


@jitable
def rotor_slopes(
    rotor_m: float, rotor_rate: float, p: np.ndarray, pb: int
) -> tuple[float, float, float, float, float]:
    """:func:`rotor_acceleration`'s slopes in the cap and rod pressures, the rotor's
    position and rate, and the link's position (the link's rate is an input)."""
    inertia = p[pb + B_ROTOR_INERTIA]
    stiffness = p[pb + B_SHAFT_STIFFNESS]
    stop_x, stop_v = end_stop_slopes(
        rotor_m, rotor_rate, p[pb + B_STROKE], p[pb + B_STOP_STIFFNESS], p[pb + B_STOP_DAMPING]
    )
    seal = friction_slope(
        rotor_rate, p[pb + B_COULOMB], p[pb + B_VISCOUS], p[pb + B_FRICTION_VELOCITY]
    )
    rate_slope = -seal + stop_v - p[pb + B_ROTOR_DAMPING] - p[pb + B_SHAFT_DAMPING]
    return (
        p[pb + B_CAP_AREA] / inertia,
        -p[pb + B_ROD_AREA] / inertia,
        (stop_x - stiffness) / inertia,
        rate_slope / inertia,
        stiffness / inertia,
    )
