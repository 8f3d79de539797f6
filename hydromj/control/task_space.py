"""Task-space kinematics for the arm's controller, on any model that gives its task pose and
Jacobian (:class:`RigidBodyModel`): the damped least-squares inverse near singular poses and
the inverse kinematics that turns the task impedance's trajectory into joint references.

The task coordinates are the tool point's ``x``, ``z`` [m] and the pitch ``φ`` [rad] about
``-y`` (the arm's pitch plane). Singular values mix metres and radians, so the pitch row is
scaled by a length (``orientation_length_m``) before the damping is chosen: all in metres.
The damping follows Maciejewski and Klein: none while the smallest singular value is above
``singular_threshold_m``, rising to ``damping_m`` as it falls to zero.
"""

from __future__ import annotations

import dataclasses
from typing import Protocol

import numpy as np

from hydromj.params import param, validate

IK_ITERATIONS = 3
"""Damped Newton steps of the inverse kinematics per call: from the last tick's answer the
task pose moves a fraction of a millimetre, and three steps meet it to rounding."""
IK_TOLERANCE = 1e-13
"""A pose this near its target [m, rad] is met: the steps stop."""


class RigidBodyModel(Protocol):
    """The controller's nominal rigid-body arm (in :mod:`hydromj.sim`, from MuJoCo): joint
    torques by inverse dynamics and the task point's pose and Jacobian."""

    dof_count: int

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``M(q) a + c(q, v) + g(q)`` less the passive torques (joint damping) [N·m]."""
        ...

    def task_pose(self, q: np.ndarray) -> np.ndarray:
        """``(x [m], z [m], φ [rad])`` of the task point."""
        ...

    def task_jacobian(self, q: np.ndarray) -> np.ndarray:
        """``∂(x, z, φ)/∂q``, 3 × n."""
        ...


@dataclasses.dataclass(frozen=True)
class KinematicsParams:
    """The damped least-squares inverse and the inverse kinematics of the task references."""

    damping_m: float = param(0.02, "m", 0.0, 1.0, "λ_max: the damping at a singular pose")
    singular_threshold_m: float = param(
        0.05, "m", 1e-6, 10.0, "σ below which the damping sets in (Maciejewski-Klein)"
    )
    orientation_length_m: float = param(
        0.2, "m", 1e-3, 10.0, "the pitch row's length scale (about the tool's reach)"
    )
    rate_step_s: float = param(
        1e-4, "s", 1e-7, 1e-2, "step of the central difference of J along q̇ (J̇ q̇)"
    )

    def __post_init__(self) -> None:
        validate(self)


def damped_inverse(jacobian: np.ndarray, params: KinematicsParams) -> np.ndarray:
    """``J^T (J J^T + λ² I)^-1`` in the scaled task coordinates, mapped back (n × 3)."""
    scale = np.array([1.0, 1.0, params.orientation_length_m])
    scaled = jacobian * scale[:, None]
    sigma_min = np.linalg.svd(scaled, compute_uv=False)[-1]
    threshold = params.singular_threshold_m
    lam2 = 0.0
    if sigma_min < threshold:
        lam2 = (1.0 - (sigma_min / threshold) ** 2) * params.damping_m**2
    inverse = scaled.T @ np.linalg.inv(scaled @ scaled.T + lam2 * np.eye(len(scale)))
    return inverse * scale[None, :]


def solve_pose(
    rigid: RigidBodyModel, target: np.ndarray, start: np.ndarray, params: KinematicsParams
) -> np.ndarray:
    """The joint angles [rad] whose task pose is ``target``, by damped Newton steps from
    ``start`` (the last tick's answer: one or two steps converge)."""
    q = np.array(start, dtype=float)
    for _ in range(IK_ITERATIONS):
        error = target - rigid.task_pose(q)
        if np.abs(error).max() < IK_TOLERANCE:
            break
        q = q + damped_inverse(rigid.task_jacobian(q), params) @ error
    return q


def joint_motion(
    rigid: RigidBodyModel,
    q: np.ndarray,
    task_rate: np.ndarray,
    task_acceleration: np.ndarray,
    task_jerk: np.ndarray,
    params: KinematicsParams,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``q̇, q̈, q⃛`` at ``q`` for the task motion: ``q̇ = J⁺ ẋ``, ``q̈ = J⁺ (ẍ - J̇ q̇)``
    (``J̇ q̇`` by a central difference of J along q̇) and ``q⃛ ≈ J⁺ x⃛`` (the jerk feeds only
    the oil's compressibility term of eq. 9, where the J̇ terms are a small share)."""
    jacobian = rigid.task_jacobian(q)
    inverse = damped_inverse(jacobian, params)
    rate = inverse @ task_rate
    h = params.rate_step_s
    jdot = (rigid.task_jacobian(q + h * rate) - rigid.task_jacobian(q - h * rate)) / (2.0 * h)
    acceleration = inverse @ (task_acceleration - jdot @ rate)
    return rate, acceleration, inverse @ task_jerk
