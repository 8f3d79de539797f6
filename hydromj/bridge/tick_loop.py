"""The compiled tick loop (compiled when this module is imported; cached on disk). Import
through :func:`hydromj.sim.compiled_loop.tick_kernel`, never directly.

:func:`run_ticks` runs a chunk of controller ticks without the GIL: measure (the sensors, τ_e
from the constraint rows), control (the very functions the Python controllers call:
:func:`~hydromj.control.impedance_tick.impedance_tick`, :func:`~hydromj.control.pd_servo.pd_tick`,
the built-in setpoints), write the valve's control, step MuJoCo through its C ``mj_step`` (the
hub's native callbacks integrate the hydraulics inside it, as on every path), check the state,
and write the tick's row. It stops at the first tick whose state fails the check; Python then
names the failure (:meth:`~hydromj.sim.mujoco_plant.MujocoPlant.check`).
"""

from __future__ import annotations

import numba
import numpy as np

from hydromj.bridge.compile_cache import loop_cache_stamp
from hydromj.bridge.constraint_rows import environment_torque as _environment_torque
from hydromj.bridge.mujoco_c import mj_step as _mj_step
from hydromj.bridge.pointers import float_at, word
from hydromj.bridge.readings import state_ok
from hydromj.bridge.structs import loop_layout
from hydromj.control.impedance_tick import impedance_tick as _impedance_tick
from hydromj.control.pd_servo import pd_tick
from hydromj.control.trajectories import setpoint, torque_setpoint
from hydromj.hydraulics.compiled import caching, guard_cache
from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    CHAMBER2_PRESSURE,
    N_STATES,
    ROTOR_ANGLE,
    ROTOR_SPEED,
    TIP_POSITION,
)

_LAYOUT = loop_layout()
if _LAYOUT is None:
    raise ImportError("this MuJoCo build's mjData layout is not recognised for the loop")
TIME = _LAYOUT.time
NARENA, MAXUSE_STACK, MAXUSE_ARENA = _LAYOUT.arena_sizes
guard_cache(__file__, loop_cache_stamp(), stale="tick_loop.*.nb[ic]")
CACHE = caching()

# The index row: where the loop finds the joint, the vane and the actuator.
I_ELBOW_QPOS, I_ELBOW_DOF, I_VANE_QPOS, I_VANE_DOF, I_ACT, I_CTRL = range(6)
I_NV, I_SPARSE, I_STEPS, I_CONTROLLER, I_TRAJECTORY, I_TORQUE = range(6, 12)
I_ARENA_LIMIT = 12  # the arena use [bytes] past which the loop hands the run to Python
I_ACT_SIZE = 13  # the actuator's activation size: N_STATES, or more with a rotor in it
I_SIZE = 14
IMPEDANCE, PD = 0, 1
"""Controller kinds of ``index[I_CONTROLLER]``."""
OK, FAILED, ARENA = 0, 1, 2
"""What :func:`run_ticks` returns beside the ticks it ran: all ran; the last one's state
failed the check; the arena filled past ``index[I_ARENA_LIMIT]`` (MuJoCo's answer to an
overflowing stack is an error that compiled code cannot catch: Python must step on)."""


@numba.njit(cache=CACHE)
def environment_torque(data_address, qfrc_constraint, dof, nv, sparse):
    """τ_e [N·m] as the Python loop measures it (:func:`~hydromj.bridge.constraint_rows.
    environment_torque`, compiled on its own for the tests)."""
    return _environment_torque(data_address, qfrc_constraint, dof, nv, sparse)


@numba.njit(nogil=True, cache=CACHE)
def run_ticks(
    model_address,
    data_address,
    qpos,
    qvel,
    act,
    ctrl,
    qfrc_constraint,
    warnings,
    warnings_at_start,
    failed,
    proof_pa,
    index,
    parameters,
    model_row,
    state,
    trajectory_row,
    torque_row,
    rows,
):
    """Run ``len(rows)`` ticks, writing each tick's row (the plant's traces, the controller's
    signals, qpos) before its MuJoCo steps; return the ticks run and :data:`OK`, or
    :data:`FAILED` with the failing tick's row written and its state left for Python, or
    :data:`ARENA` before a tick that would start with the arena fuller than its limit."""
    elbow_qpos, elbow_dof = index[I_ELBOW_QPOS], index[I_ELBOW_DOF]
    vane_qpos, vane_dof = index[I_VANE_QPOS], index[I_VANE_DOF]
    adr, ctrl_adr, nv = index[I_ACT], index[I_CTRL], index[I_NV]
    act_size, folded = index[I_ACT_SIZE], index[I_ACT_SIZE] > N_STATES
    sparse, steps, kind = index[I_SPARSE] != 0, index[I_STEPS], index[I_CONTROLLER]
    trajectory, torque_kind = index[I_TRAJECTORY], index[I_TORQUE]
    measurement = np.empty(6)
    signals = np.empty(7)
    n_signals = 7 if kind == IMPEDANCE else 3
    arena_limit = index[I_ARENA_LIMIT]
    for tick in range(rows.shape[0]):
        used = word(data_address, MAXUSE_STACK) + word(data_address, MAXUSE_ARENA)
        if used > arena_limit:
            return tick, ARENA
        time = float_at(data_address, TIME)
        p1, p2 = act[adr + CHAMBER1_PRESSURE], act[adr + CHAMBER2_PRESSURE]
        measurement[0], measurement[1], measurement[2] = time, qpos[elbow_qpos], qvel[elbow_dof]
        measurement[3], measurement[4] = p1, p2
        measurement[5] = _environment_torque(data_address, qfrc_constraint, elbow_dof, nv, sparse)
        desired = setpoint(trajectory, trajectory_row, time)
        if kind == IMPEDANCE:
            torque_desired = torque_setpoint(torque_kind, torque_row, time)
            current = _impedance_tick(
                parameters, model_row, state, desired, torque_desired, measurement, signals
            )
        else:
            current = pd_tick(parameters, desired, measurement, signals)
        ctrl[ctrl_adr] = current
        row = rows[tick]
        row[0], row[1], row[2] = time, measurement[1], measurement[2]
        if folded:  # the vane is the rotor inside the actuator's block
            row[3], row[4] = act[adr + ROTOR_ANGLE], act[adr + ROTOR_SPEED]
        else:
            row[3], row[4] = qpos[vane_qpos], qvel[vane_dof]
        row[5] = current
        row[6], row[7], row[8] = p1, p2, p1 - p2
        row[9], row[10] = measurement[5], act[adr + TIP_POSITION]
        for k in range(n_signals):
            row[11 + k] = signals[k]
        for k in range(qpos.shape[0]):
            row[11 + n_signals + k] = qpos[k]
        for _ in range(steps):
            _mj_step(model_address, data_address)
        hydraulic = act[adr : adr + act_size]
        if not state_ok(qpos, qvel, hydraulic, warnings, warnings_at_start, failed[0], proof_pa):
            return tick + 1, FAILED
    return rows.shape[0], OK
