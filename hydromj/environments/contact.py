"""MuJoCo contact parameters in physical units, for the actual pair of bodies.

With a pinned tiny impedance (``solimp="1e-4 1e-4 0.001 0.5 2"``, so the bodies' inertia is
not inflated) and a direct ``solref="-k -b"``, MuJoCo's normal contact force is

    f = (k · pen + b · pen_rate) / A,

where ``A`` is the diagonal approximation MuJoCo uses for the contact row: the sum of the
translational inverse weights at ``qpos0`` (``body_invweight0``) of *both* bodies in contact
(zero for the world and for mocap bodies). A stiffness ``K`` [N/m] therefore needs
``k = K · A``; using one body's weight alone (the old recipe) makes a contact against a moving
body too soft by the ratio of the sums. A torsional stiffness ``K_θ`` [N·m/rad] met at lever
``r`` is ``K = K_θ / r²``.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco

SOLIMP = (1e-4, 1e-4, 0.001, 0.5, 2.0)
"""The pinned tiny impedance: the force law above holds to about 1e-4."""


class ContactParameters(NamedTuple):
    """``solref = (-k, -b)`` and ``solimp`` of a geom, and the inverse weight ``A`` used."""

    solref: tuple[float, float]
    solimp: tuple[float, ...]
    inverse_weight: float  # A [1/kg]: both bodies' translational inverse weights


def contact_inverse_weight(model: mujoco.MjModel, body_a: int, body_b: int) -> float:
    """``A`` [1/kg] of a contact between two bodies: the sum of their translational
    ``body_invweight0`` (MuJoCo's diagonal approximation of the contact row)."""
    return float(model.body_invweight0[body_a, 0] + model.body_invweight0[body_b, 0])


def contact_parameters(
    model: mujoco.MjModel,
    body_a: int,
    body_b: int,
    stiffness_n_m: float,
    damping_n_s_m: float = 0.0,
) -> ContactParameters:
    """The ``solref``/``solimp`` that give a normal force ``K pen + B pen_rate`` [N] between
    two bodies of a compiled model (``K`` [N/m], ``B`` [N·s/m])."""
    weight = contact_inverse_weight(model, body_a, body_b)
    return ContactParameters((-stiffness_n_m * weight, -damping_n_s_m * weight), SOLIMP, weight)


def torsional_contact_parameters(
    model: mujoco.MjModel,
    body_a: int,
    body_b: int,
    stiffness_nm_rad: float,
    lever_m: float,
    damping_nm_s_rad: float = 0.0,
) -> ContactParameters:
    """The same for a torsional stiffness and damping felt about a joint axis when the
    contact is met at ``lever_m`` from it: ``K = K_θ / r²``, ``B = B_θ / r²``."""
    return contact_parameters(
        model, body_a, body_b, stiffness_nm_rad / lever_m**2, damping_nm_s_rad / lever_m**2
    )
