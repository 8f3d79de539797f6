"""Task-space kinematics for the arm's controller: the damped least-squares inverse near
singular poses, as jitable functions of arrays (the inverse kinematics that turns the task
impedance's trajectory into joint references runs it on MuJoCo's pose and Jacobian,
:mod:`hydromj.bridge.nominal`).

The task coordinates are the tool point's ``x``, ``z`` [m] and the pitch ``φ`` [rad] about
``-y`` (the arm's pitch plane). Singular values mix metres and radians, so the pitch row is
scaled by a length (``orientation_length_m``) before the damping is chosen: all in metres.
The damping follows Maciejewski and Klein: none while the smallest singular value is above
``singular_threshold_m``, rising to ``damping_m`` as it falls to zero.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from hydromj.hydraulics.jit import jitable
from hydromj.params import param, validate

IK_ITERATIONS = 3
"""Damped Newton steps of the inverse kinematics per call: from the last tick's answer the
task pose moves a fraction of a millimetre, and three steps meet it to rounding."""
IK_TOLERANCE = 1e-13
"""A pose this near its target [m, rad] is met: the steps stop."""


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


JACOBI_SWEEPS = 30
"""The most cyclic Jacobi sweeps :func:`smallest_eigenvalue` takes (a 3 × 3 converges in
four or five to rounding)."""


@jitable
def smallest_eigenvalue(matrix: np.ndarray) -> float:
    """The smallest eigenvalue of a small symmetric matrix, by cyclic Jacobi rotations
    (Golub and Van Loan, §8.5): every operation written out, so the plain and the compiled
    paths round alike (LAPACK's SVD, numpy's and numba's, differ in the last bits)."""
    k = matrix.shape[0]
    b = matrix.copy()
    for _ in range(JACOBI_SWEEPS):
        off, diagonal = 0.0, 0.0
        for i in range(k):
            diagonal += b[i, i] * b[i, i]
            for j in range(i + 1, k):
                off += b[i, j] * b[i, j]
        if off <= 1e-36 * diagonal:
            break
        for p in range(k - 1):
            for q in range(p + 1, k):
                if b[p, q] == 0.0:
                    continue
                theta = (b[q, q] - b[p, p]) / (2.0 * b[p, q])
                if abs(theta) > 1e150:
                    t = 0.5 / theta
                else:
                    t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                    if theta < 0.0:
                        t = -t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for r in range(k):
                    rp, rq = b[r, p], b[r, q]
                    b[r, p], b[r, q] = c * rp - s * rq, s * rp + c * rq
                for r in range(k):
                    pr, qr = b[p, r], b[q, r]
                    b[p, r], b[q, r] = c * pr - s * qr, s * pr + c * qr
    smallest = b[0, 0]
    for i in range(1, k):
        smallest = min(smallest, b[i, i])
    return smallest


@jitable
def invert_into(matrix: np.ndarray, out: np.ndarray) -> None:
    """``out = matrix⁻¹`` by Gauss-Jordan elimination with partial pivoting (NaN where the
    matrix is singular), every operation written out."""
    k = matrix.shape[0]
    w = matrix.copy()
    for i in range(k):
        for j in range(k):
            out[i, j] = 1.0 if i == j else 0.0
    for col in range(k):
        pivot = col
        for r in range(col + 1, k):
            if abs(w[r, col]) > abs(w[pivot, col]):
                pivot = r
        if w[pivot, col] == 0.0:
            out[:, :] = np.nan
            return
        if pivot != col:
            for j in range(k):
                w[col, j], w[pivot, j] = w[pivot, j], w[col, j]
                out[col, j], out[pivot, j] = out[pivot, j], out[col, j]
        d = w[col, col]
        for j in range(k):
            w[col, j] = w[col, j] / d
            out[col, j] = out[col, j] / d
        for r in range(k):
            if r == col:
                continue
            f = w[r, col]
            if f == 0.0:
                continue
            for j in range(k):
                w[r, j] = w[r, j] - f * w[col, j]
                out[r, j] = out[r, j] - f * out[col, j]


@jitable
def damped_inverse_into(
    jacobian: np.ndarray, damping_m: float, threshold_m: float, length_m: float, out: np.ndarray
) -> None:
    """``out = J^T (J J^T + λ² I)^-1`` (n × 3) in the scaled task coordinates (the pitch row
    times ``length_m``), mapped back; ``λ`` from the smallest singular value (see the
    module's text)."""
    n = jacobian.shape[1]
    scaled = np.empty((3, n))
    for k in range(n):
        scaled[0, k] = jacobian[0, k]
        scaled[1, k] = jacobian[1, k]
        scaled[2, k] = jacobian[2, k] * length_m
    gram = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            total = 0.0
            for k in range(n):
                total += scaled[i, k] * scaled[j, k]
            gram[i, j] = total
    if n >= 3:
        lowest = smallest_eigenvalue(gram)
    else:  # the singular values of a 3 × n matrix, n < 3: those of its n × n Gram matrix
        small = np.empty((n, n))
        for i in range(n):
            for j in range(n):
                small[i, j] = scaled[0, i] * scaled[0, j] + scaled[1, i] * scaled[1, j]
                small[i, j] += scaled[2, i] * scaled[2, j]
        lowest = smallest_eigenvalue(small)
    sigma_min = math.sqrt(max(lowest, 0.0))
    lam2 = 0.0
    if sigma_min < threshold_m:
        ratio = sigma_min / threshold_m
        lam2 = (1.0 - ratio * ratio) * (damping_m * damping_m)
    for i in range(3):
        gram[i, i] += lam2
    inverse = np.empty((3, 3))
    invert_into(gram, inverse)
    for j in range(n):
        for i in range(3):
            total = 0.0
            for k in range(3):
                total += scaled[k, j] * inverse[k, i]
            out[j, i] = total * (length_m if i == 2 else 1.0)


def damped_inverse(jacobian: np.ndarray, params: KinematicsParams) -> np.ndarray:
    """``J^T (J J^T + λ² I)^-1`` in the scaled task coordinates, mapped back (n × 3)."""
    jacobian = np.asarray(jacobian, dtype=float)
    out = np.empty((jacobian.shape[1], 3))
    damped_inverse_into(
        jacobian, params.damping_m, params.singular_threshold_m, params.orientation_length_m, out
    )
    return out
