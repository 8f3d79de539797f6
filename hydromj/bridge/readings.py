"""What the tick loops read of MuJoCo's data, as jitable functions of its arrays: the torque
the environment applies to a joint, from the constraint rows, and the per-tick state check.
The Python loop calls them on the bindings' arrays (:mod:`hydromj.sim.measure`,
:meth:`~hydromj.sim.mujoco_plant.MujocoPlant.check`); the compiled loop calls the very same
functions on the arrays it reads at their offsets (:mod:`hydromj.bridge.tick_loop`)."""

from __future__ import annotations

import math

import mujoco

from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import PRESSURE_STATES

FRICTION_DOF = int(mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF)
FRICTION_TENDON = int(mujoco.mjtConstraint.mjCNSTR_FRICTION_TENDON)


@jitable
def constraint_torque(
    qfrc_constraint, efc_type, efc_force, efc_j, rownnz, rowadr, colind, nefc, dof, nv, sparse
) -> float:
    """τ_e on ``dof`` [N·m]: MuJoCo's constraint forces projected on the joint (contacts,
    limits, equalities), less the dry-friction rows, which belong to the joint itself. The
    ``efc_*`` rows as MuJoCo stores them (``efc_j``: the Jacobian, dense ``nefc × nv`` or
    sparse by ``rownnz``, ``rowadr``, ``colind``)."""
    torque = qfrc_constraint[dof]
    for row in range(nefc):
        if efc_type[row] != FRICTION_DOF and efc_type[row] != FRICTION_TENDON:
            continue
        if sparse:
            start = rowadr[row]
            for k in range(start, start + rownnz[row]):
                if colind[k] == dof:
                    torque -= efc_j[k] * efc_force[row]
        else:
            torque -= efc_j[row * nv + dof] * efc_force[row]
    return torque


@jitable
def _finite_and_quiet(qpos, qvel, states, warnings, warnings_at_start, failed) -> bool:
    """Every position, speed and actuator state finite (their sum is, short of an overflow
    only a runaway reaches), no MuJoCo warning since the start, no failed implicit step
    (``failed`` nonzero): the part of the per-tick check every loop shares."""
    total = 0.0
    for value in qpos:
        total += value
    for value in qvel:
        total += value
    for value in states:
        total += value
    if not math.isfinite(total) or failed != 0.0:
        return False
    for k in range(len(warnings)):
        if warnings[k] != warnings_at_start[k]:
            return False
    return True


@jitable
def state_ok(qpos, qvel, hydraulic, warnings, warnings_at_start, failed, proof_pa) -> bool:
    """The elbow's per-tick check: :func:`_finite_and_quiet`, and every pressure positive
    (an absolute pressure of zero is a state never set, or cleared by ``mj_resetData``: the
    oil law keeps them above it) and within the actuator's proof pressure ``proof_pa`` [Pa]
    (past it the part is taken as failed)."""
    if not _finite_and_quiet(qpos, qvel, hydraulic, warnings, warnings_at_start, failed):
        return False
    for k in PRESSURE_STATES:
        if hydraulic[k] <= 0.0 or hydraulic[k] > proof_pa:
            return False
    return True


def proof_problem(
    pressures_pa: list[float], names: list[str], proofs: list[tuple[float, str]]
) -> str | None:
    """The first pressure of ``pressures_pa`` [Pa] (named ``names``) past its part's proof
    pressure (``proofs``: the lowest proof pressure each one loads [Pa] and whose it is), for
    the check's message; None when none is."""
    for value, name, (proof, part) in zip(pressures_pa, names, proofs, strict=True):
        if value > proof:
            return (
                f"pressure {name} = {value / 1e5:.1f} bar passes the {proof / 1e5:.1f} bar "
                f"proof pressure of {part}: the part would fail (the flow into it or the load "
                "on it is beyond what it holds, or the step too long for a stable run)"
            )
    return None


def pressure_problem(pressures_pa: list[float], names: list[str]) -> str:
    """Why the absolute pressures ``pressures_pa`` [Pa] (named ``names``) fail the check, for
    its message: exactly zero is a state cleared (the oil law never reaches it), below zero
    an oil column torn."""
    k = next(k for k, p in enumerate(pressures_pa) if not p > 0.0)
    if pressures_pa[k] == 0.0:
        return (
            f"pressure {names[k]} is exactly 0 Pa: the hydraulic state was cleared (MuJoCo's "
            "mj_resetData, or a keyframe without act); reset() or a run without resume sets it"
        )
    return (
        f"pressure {names[k]} = {pressures_pa[k]:.4g} Pa is not positive: the oil column tore "
        "(a load beyond what the actuator holds at its supply, or a step too long for it)"
    )


@jitable
def circuit_state_ok(
    qpos, qvel, act, pressure_adrs, proof_pa, warnings, warnings_at_start, failed
) -> bool:
    """A circuit's per-tick check: :func:`_finite_and_quiet` over its whole activation, and
    every pressure (at ``pressure_adrs`` in ``act``) positive (an absolute pressure of zero
    is an activation never set: the oil law keeps them above it) and within the proof
    pressure of the parts it loads (``proof_pa``, one per pressure [Pa])."""
    if not _finite_and_quiet(qpos, qvel, act, warnings, warnings_at_start, failed):
        return False
    for i in range(pressure_adrs.shape[0]):
        value = act[pressure_adrs[i]]
        if value <= 0.0 or value > proof_pa[i]:
            return False
    return True
