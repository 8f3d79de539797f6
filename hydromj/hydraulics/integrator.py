"""An L-stable implicit integrator for the stiff hydraulic state over one MuJoCo step.

MuJoCo advances activations by explicit Euler, which is unstable for the pressure dynamics
(receiver ports and the orifice law near zero drop have time constants of microseconds).
The actuator callback therefore integrates the hydraulic state itself with Alexander's
two-stage SDIRK method (order 2, L-stable, stiffly accurate), holding the vane's angle and
speed and the valve current fixed over the step, and hands MuJoCo the increment.

Newton iterations run in scaled coordinates ``z = y / scale`` with a finite-difference
Jacobian taken once per sub-step; a sub-step whose Newton iteration fails is halved.
"""

from __future__ import annotations

import math

import numpy as np

from hydromj.hydraulics.layout import N_STATES
from hydromj.hydraulics.truth_model import rhs

GAMMA = 1.0 - 1.0 / math.sqrt(2.0)
NEWTON_TOLERANCE = 1e-10
"""Convergence threshold on the scaled Newton update (state scale x 1e-10)."""
NEWTON_MAX_ITERATIONS = 10
MAX_HALVINGS = 8
_FD_STEP = 1e-7


def scaled_jacobian(y: np.ndarray, u: np.ndarray, p: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Forward-difference Jacobian of ``f(y)/scale`` with respect to ``y/scale``."""
    n = N_STATES
    f0 = np.empty(n)
    f1 = np.empty(n)
    rhs(y, u, p, f0)
    work = y.copy()
    jac = np.empty((n, n))
    for j in range(n):
        dz = _FD_STEP * max(1.0, abs(y[j] / scale[j]))
        work[j] = y[j] + dz * scale[j]
        rhs(work, u, p, f1)
        for i in range(n):
            jac[i, j] = (f1[i] - f0[i]) / (scale[i] * dz)
        work[j] = y[j]
    return jac


def _solve_stage(
    base: np.ndarray,
    guess: np.ndarray,
    u: np.ndarray,
    p: np.ndarray,
    scale: np.ndarray,
    hg: float,
    matrix: np.ndarray,
    out: np.ndarray,
) -> bool:
    """Solve ``Y = base + hg f(Y)`` by simplified Newton into ``out``; True if converged."""
    n = N_STATES
    out[:] = guess
    f = np.empty(n)
    residual = np.empty(n)
    for _ in range(NEWTON_MAX_ITERATIONS):
        rhs(out, u, p, f)
        for i in range(n):
            residual[i] = (base[i] + hg * f[i] - out[i]) / scale[i]
        delta = np.linalg.solve(matrix, residual)
        largest = 0.0
        for i in range(n):
            out[i] += delta[i] * scale[i]
            largest = max(largest, abs(delta[i]))
        if not math.isfinite(largest):
            return False
        if largest < NEWTON_TOLERANCE:
            return True
    return False


def sdirk2_step(
    y: np.ndarray, u: np.ndarray, p: np.ndarray, scale: np.ndarray, h: float, out: np.ndarray
) -> bool:
    """One SDIRK2 step of length ``h`` [s] from ``y`` into ``out``; False if Newton failed."""
    n = N_STATES
    hg = h * GAMMA
    matrix = np.eye(n) - hg * scaled_jacobian(y, u, p, scale)
    stage1 = np.empty(n)
    if not _solve_stage(y, y, u, p, scale, hg, matrix, stage1):
        return False
    f1 = np.empty(n)
    rhs(stage1, u, p, f1)
    base = np.empty(n)
    for i in range(n):
        base[i] = y[i] + h * (1.0 - GAMMA) * f1[i]
    return _solve_stage(base, stage1, u, p, scale, hg, matrix, out)


def advance(
    y: np.ndarray,
    u: np.ndarray,
    p: np.ndarray,
    scale: np.ndarray,
    duration_s: float,
    max_substep_s: float,
    out: np.ndarray,
) -> bool:
    """Integrate the hydraulic state over ``duration_s`` [s] with sub-steps of at most
    ``max_substep_s`` [s]; write the end state into ``out``. False if it could not converge."""
    substeps = max(1, math.ceil(duration_s / max_substep_s - 1e-9))
    h = duration_s / substeps
    current = y.copy()
    for _ in range(substeps):
        if not _step_halving(current, u, p, scale, h, MAX_HALVINGS, out):
            return False
        current[:] = out
    return True


def _step_halving(
    y: np.ndarray,
    u: np.ndarray,
    p: np.ndarray,
    scale: np.ndarray,
    h: float,
    depth: int,
    out: np.ndarray,
) -> bool:
    """One step of ``h``, split into halves (recursively) wherever Newton fails."""
    if sdirk2_step(y, u, p, scale, h, out):
        return True
    if depth == 0:
        return False
    middle = np.empty(N_STATES)
    if not _step_halving(y, u, p, scale, 0.5 * h, depth - 1, middle):
        return False
    return _step_halving(middle, u, p, scale, 0.5 * h, depth - 1, out)
