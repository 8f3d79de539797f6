"""How long a MuJoCo step the mechanics of a hydraulic actuator allow: MuJoCo steps the link
with the actuator's force of each step's start, an explicit coupling, so a stiff shaft, an
oil column or a steep friction bounds the step. One check for every machine (the elbow's
folded vane, an arm's, a circuit's cylinders)."""

from __future__ import annotations

import math

ROTOR_STEP_LIMIT = 0.5
"""Largest ``sqrt(K_s / J) · dt`` a folded actuator's shaft may take against the link it
turns (``J``: the link's inertia at its hinge): MuJoCo steps the link with the shaft torque
of each step's start, an explicit coupling. Measured on the wall's contact spec with the
shaft stiffened, the angle against a 0.1 ms run: 7e-5 rad at 0.21, 4.2e-4 at 0.42, 9.5e-4 at
0.72, 2.5e-3 at 0.83 (past the 1 mrad bound), diverging at 1.3 and beyond. The elbow at its
0.25 ms default: 0.07; at 1 ms: 0.26."""
FRICTION_STEP_LIMIT = 1.0
"""The largest ``dt c / m`` a run may take for an actuator's seal friction or a shaft's
damping, ``c`` its slope at rest (``F_c / v_s`` of the regularised Coulomb friction plus the
viscous term): MuJoCo steps the actuator's force explicitly, and an explicit damper
overshoots (the state chatters from step to step) above 1, diverges above 2. Measured: the
arm's wrist at 3.2 chattered, its force sensor reading 57 % over the tool's weight at rest."""


def shaft_step_problem(
    stiffness_nm_rad: float, damping_nm_s_rad: float, inertia_kg_m2: float, timestep_s: float
) -> str | None:
    """Why a folded vane's shaft (``K_s`` [N·m/rad], ``c_s`` [N·m·s/rad]) cannot take the
    step ``timestep_s`` [s] against the link it turns (``J`` [kg·m²]): ``sqrt(K_s / J) dt``
    from :data:`ROTOR_STEP_LIMIT` on, or ``c_s dt / J`` from :data:`FRICTION_STEP_LIMIT` on;
    None when it can."""
    omega = math.sqrt(stiffness_nm_rad / inertia_kg_m2)
    if omega * timestep_s >= ROTOR_STEP_LIMIT:
        return (
            f"its shaft ({stiffness_nm_rad:.3g} N·m/rad against {inertia_kg_m2:.3g} kg·m^2, "
            f"{omega:.4g} rad/s: sqrt(K_s / J) · dt = {omega * timestep_s:.3g}, from "
            f"{ROTOR_STEP_LIMIT:g} on the link's explicit coupling fails) needs a step below "
            f"{ROTOR_STEP_LIMIT / omega:.3g} s; the run's is {timestep_s:.3g} s"
        )
    if damping_nm_s_rad * timestep_s / inertia_kg_m2 >= FRICTION_STEP_LIMIT:
        longest = FRICTION_STEP_LIMIT * inertia_kg_m2 / damping_nm_s_rad
        return (
            f"its shaft's damping ({damping_nm_s_rad:.3g} N·m·s/rad against "
            f"{inertia_kg_m2:.3g} kg·m^2) needs a step below {longest:.3g} s; the run's is "
            f"{timestep_s:.3g} s"
        )
    return None
