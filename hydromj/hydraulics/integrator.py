"""An L-stable implicit integrator for the stiff hydraulic state over one MuJoCo step.

MuJoCo advances activations by explicit Euler, which is unstable for the pressure dynamics
(receiver ports and the orifice law near zero drop have time constants of microseconds).
The actuator callback therefore integrates the hydraulic state itself with Alexander's
two-stage SDIRK method (order 2, L-stable, stiffly accurate), the valve current held over the
step, and hands MuJoCo the increment. The vane's angle and speed are held too; or, for a
folded actuator, the block carries the rotor and the link's angle (:mod:`.rotor`).

Newton iterations run in scaled coordinates ``z = y / scale`` with the analytic Jacobian
(:func:`~hydromj.hydraulics.truth_model.rhs_jacobian`, or
:func:`~hydromj.hydraulics.rotor.block_jacobian`) taken and LU-factored once per sub-step
(simplified Newton); a sub-step whose Newton iteration fails is halved. Every function here
is :func:`jitable`: the fast path compiles these very functions.
"""

from __future__ import annotations

import math

import numpy as np

from hydromj.hydraulics.circuit_block import circuit_block_jacobian, circuit_block_rhs
from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import (
    LINK_ANGLE,
    N_BLOCK_STATES,
    N_STATES,
    activation_size,
)
from hydromj.hydraulics.linalg import lu_factor, lu_solve
from hydromj.hydraulics.rotor import block_jacobian, block_rhs
from hydromj.hydraulics.truth_model import rhs, rhs_jacobian

GAMMA = 1.0 - 1.0 / math.sqrt(2.0)
NEWTON_TOLERANCE = 1e-10
"""Convergence threshold on the scaled Newton update (state scale x 1e-10)."""
NEWTON_MAX_ITERATIONS = 10
MAX_HALVINGS = 8
MAX_SUBSTEPS_PER_TICK = 20_000
"""The most implicit sub-steps a controller tick may take (about 0.1 s of compute): a run
asking for more is refused (:class:`~hydromj.sim.RunConfig`), and a step asked for more
inside MuJoCo fails loudly rather than hang where no signal reaches it."""
_FD_STEP = 1e-7


@jitable
def derivative(y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """dy/dt of a block: the hydraulics alone (:data:`N_STATES` states), a folded
    actuator's (:data:`~hydromj.hydraulics.layout.N_BLOCK_STATES`, :mod:`.rotor`), or a
    circuit's (packed parameters that start negative, :mod:`.circuit_block`)."""
    if p[0] < 0.0:
        circuit_block_rhs(y, u, p, out)
    elif len(y) == N_STATES:
        rhs(y, u, p, out)
    else:
        block_rhs(y, u, p, out)


@jitable
def scaled_jacobian(y: np.ndarray, u: np.ndarray, p: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """The analytic Jacobian of ``f(y)/scale`` with respect to ``y/scale``."""
    n = len(y)
    jac = np.empty((n, n))
    if p[0] < 0.0:
        circuit_block_jacobian(y, u, p, jac)
    elif n == N_STATES:
        rhs_jacobian(y, u, p, jac)
    else:
        block_jacobian(y, u, p, jac)
    for i in range(n):
        for j in range(n):
            jac[i, j] *= scale[j] / scale[i]
    return jac


@jitable
def finite_difference_jacobian(
    y: np.ndarray, u: np.ndarray, p: np.ndarray, scale: np.ndarray
) -> np.ndarray:
    """Forward-difference Jacobian of ``f(y)/scale`` with respect to ``y/scale`` (the check
    of the analytic one, and what the step used before it)."""
    n = len(y)
    f0 = np.empty(n)
    f1 = np.empty(n)
    derivative(y, u, p, f0)
    work = y.copy()
    jac = np.empty((n, n))
    for j in range(n):
        dz = _FD_STEP * max(1.0, abs(y[j] / scale[j]))
        work[j] = y[j] + dz * scale[j]
        derivative(work, u, p, f1)
        for i in range(n):
            jac[i, j] = (f1[i] - f0[i]) / (scale[i] * dz)
        work[j] = y[j]
    return jac


@jitable
def _solve_stage(
    base: np.ndarray,
    guess: np.ndarray,
    u: np.ndarray,
    p: np.ndarray,
    scale: np.ndarray,
    hg: float,
    lu: np.ndarray,
    pivots: np.ndarray,
    out: np.ndarray,
) -> bool:
    """Solve ``Y = base + hg f(Y)`` by simplified Newton into ``out`` (``lu``, ``pivots``: the
    factored iteration matrix); True if converged."""
    n = len(guess)
    out[:] = guess
    f = np.empty(n)
    delta = np.empty(n)
    for _ in range(NEWTON_MAX_ITERATIONS):
        derivative(out, u, p, f)
        for i in range(n):
            delta[i] = (base[i] + hg * f[i] - out[i]) / scale[i]
        lu_solve(lu, pivots, delta)
        largest = 0.0
        for i in range(n):
            out[i] += delta[i] * scale[i]
            largest = max(largest, abs(delta[i]))
        if not math.isfinite(largest):
            return False
        if largest < NEWTON_TOLERANCE:
            return True
    return False


@jitable
def sdirk2_step(
    y: np.ndarray, u: np.ndarray, p: np.ndarray, scale: np.ndarray, h: float, out: np.ndarray
) -> bool:
    """One SDIRK2 step of length ``h`` [s] from ``y`` into ``out``; False if Newton failed."""
    n = len(y)
    hg = h * GAMMA
    lu = np.eye(n) - hg * scaled_jacobian(y, u, p, scale)
    pivots = np.empty(n, dtype=np.int64)
    if not lu_factor(lu, pivots):
        return False
    stage1 = np.empty(n)
    if not _solve_stage(y, y, u, p, scale, hg, lu, pivots, stage1):
        return False
    f1 = np.empty(n)
    derivative(stage1, u, p, f1)
    base = np.empty(n)
    for i in range(n):
        base[i] = y[i] + h * (1.0 - GAMMA) * f1[i]
    return _solve_stage(base, stage1, u, p, scale, hg, lu, pivots, out)


@jitable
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


@jitable
def _step_halving(
    y: np.ndarray,
    u: np.ndarray,
    p: np.ndarray,
    scale: np.ndarray,
    h: float,
    depth: int,
    out: np.ndarray,
) -> bool:
    """One step of ``h``, split into halves (again and again, up to ``depth`` times) wherever
    Newton fails. Iterative, with a stack of the segments still to go (numba compiles no
    recursion here): the same attempts in the same order as the recursive definition."""
    pending_h = np.empty(depth + 2)
    pending_depth = np.empty(depth + 2, dtype=np.int64)
    pending_h[0] = h
    pending_depth[0] = depth
    top = 1
    current = y.copy()
    while top > 0:
        top -= 1
        length = pending_h[top]
        level = pending_depth[top]
        if sdirk2_step(current, u, p, scale, length, out):
            current[:] = out
            continue
        if level == 0:
            return False
        for _ in range(2):  # both halves, from the current state, one after the other
            pending_h[top] = 0.5 * length
            pending_depth[top] = level - 1
            top += 1
    out[:] = current
    return True


@jitable
def step_activation(
    act: np.ndarray,
    act_dot: np.ndarray,
    ctrl: np.ndarray,
    qpos: np.ndarray,
    qvel: np.ndarray,
    ctrl_adr: int,
    act_adr: int,
    qpos_adr: int,
    dof_adr: int,
    p: np.ndarray,
    scale: np.ndarray,
    dt: float,
    max_substep_s: float,
    inputs: np.ndarray,
    next_state: np.ndarray,
) -> bool:
    """One MuJoCo step of an actuator's implicit block, on MuJoCo's own flat arrays: take
    the current (``ctrl[ctrl_adr]``) and the driven joint's angle and speed, integrate over
    ``dt`` and write ``act_dot`` so that MuJoCo's Euler update lands on the implicit
    solution. The joint is the vane, held over the step; or, for a folded actuator (a rotor
    in ``p``), the link, moving at its speed while the block carries the rotor
    (:mod:`.rotor`). NaN and False if Newton failed, or the step ``dt`` [s] and sub-step
    are not positive or would take more than :data:`MAX_SUBSTEPS_PER_TICK` sub-steps (never
    an exception: this runs inside MuJoCo). ``inputs`` (5: current, angle, speed, ``dt``,
    ``max_substep_s``, kept for the error message) and ``next_state``
    (:data:`~hydromj.hydraulics.layout.N_BLOCK_STATES` long) are work arrays."""
    inputs[0] = ctrl[ctrl_adr]
    inputs[1] = qpos[qpos_adr]
    inputs[2] = qvel[dof_adr]
    inputs[3] = dt
    inputs[4] = max_substep_s
    n = activation_size(p)
    if n == N_STATES:
        state = act[act_adr : act_adr + N_STATES]
        end = next_state[:N_STATES]
    else:  # the rotor's block: the activation, then the link's angle
        state = np.empty(N_BLOCK_STATES)
        state[:n] = act[act_adr : act_adr + n]
        state[LINK_ANGLE] = inputs[1]
        end = next_state[:N_BLOCK_STATES]
    sane = dt > 0.0 and max_substep_s > 0.0 and dt < math.inf
    if (
        not sane
        or dt > MAX_SUBSTEPS_PER_TICK * max_substep_s
        or not advance(state, inputs, p, scale, dt, max_substep_s, end)
    ):
        for i in range(n):
            act_dot[act_adr + i] = math.nan
        return False
    for i in range(n):
        act_dot[act_adr + i] = (end[i] - state[i]) / dt
    return True
