"""The compiled tick loop of an arm's run (compiled when this module is imported; cached on
disk). Import through :func:`hydromj.sim.arm_run.arm_kernel`, never directly.

:func:`run_arm_ticks` runs a chunk of the impedance controller's ticks without the GIL:
measure (:func:`~hydromj.bridge.arm_tick.arm_measure`), the controller's tick
(:func:`~hydromj.bridge.arm_tick.arm_update`: its nominal model's kinematics and inverse
dynamics through MuJoCo's C functions), the reach check, the valves' controls, MuJoCo's
``mj_step`` (the hub's native callbacks integrate the circuit inside it), the state check and
the tick's row: the very functions, in the very order, of
:meth:`hydromj.sim.arm_run.ArmRun._tick`, so the rows are the same bits. It stops at the
first tick whose state fails the check or whose trajectory leaves the arm's reach, or before
a tick that would start with MuJoCo's arena fuller than its limit; Python then names the
failure, or steps on.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numba
import numpy as np

from hydromj.bridge import arm_tick, nominal
from hydromj.bridge.arm_tick import (
    REACH_OK,
    arm_measure,
    arm_reach,
    arm_row_tail,
    arm_update,
    first_unreachable,
)
from hydromj.bridge.machine_rows import circuit_row
from hydromj.bridge.mujoco_c import mj_step as _mj_step
from hydromj.bridge.pointers import float_at, word
from hydromj.bridge.readings import circuit_state_ok
from hydromj.bridge.structs import loop_layout
from hydromj.control import (
    base,
    feedback,
    impedance_filter,
    impedance_tick,
    reduced_model,
    second_order,
    task_space,
    waypoints,
)
from hydromj.hydraulics.circuit import N_POWERS
from hydromj.hydraulics.circuit_step import READING_BRANCH, READING_SUPPLY, circuit_readings
from hydromj.hydraulics.compiled import caching, guard_cache


def _stamp() -> str:
    """What the loop's cache is keyed on beyond the hydraulics' sources: the controller's
    and the readers' sources and this build's offsets."""
    layout = loop_layout()
    digest = hashlib.sha256()
    for module in (arm_tick, nominal, base, feedback, impedance_filter, impedance_tick):
        digest.update(Path(module.__file__).read_bytes())
    for module in (reduced_model, second_order, task_space, waypoints):
        digest.update(Path(module.__file__).read_bytes())
    for name in ("pointers.py", "mujoco_c.py", "mujoco_calls.py", "readings.py"):
        digest.update(Path(__file__).with_name(name).read_bytes())
    digest.update(Path(__file__).with_name("machine_rows.py").read_bytes())
    return f"arm loop {layout.describe() if layout else None} {digest.hexdigest()[:16]}"


_LAYOUT = loop_layout()
if _LAYOUT is None:
    raise ImportError("this MuJoCo build's mjData layout is not recognised for the loop")
TIME = _LAYOUT.time
NARENA, MAXUSE_STACK, MAXUSE_ARENA = _LAYOUT.arena_sizes
guard_cache(__file__, _stamp(), stale="arm_loop.*.nb[ic]")
CACHE = caching()

# The index row.
I_SUPPLY_ADR, I_BRANCHES, I_STEPS, I_ARENA_LIMIT, I_FAILED_ADR, I_SIZE = 0, 1, 2, 3, 4, 5
OK, FAILED, ARENA, REACH = 0, 1, 2, 3
"""What :func:`run_arm_ticks` returns beside the ticks it ran: as the servo's loop, and
:data:`REACH` (the tick's trajectory out of reach: no step taken; ``found``: what
arm_reach found, the tick's time and its code)."""


@numba.njit(nogil=True, cache=CACHE)
def run_arm_ticks(
    model_address,
    data_address,
    qpos,
    qvel,
    act,
    ctrl,
    length,
    velocity,
    actuator_force,
    sensordata,
    userdata,
    warnings,
    warnings_at_start,
    pressure_adrs,
    proof_pa,
    index,
    act_adrs,
    ctrl_adrs,
    actuator_ids,
    packed,
    period_s,
    energy,
    nom,
    ctl,
    sensors,
    low,
    high,
    found,
    rows,
):
    """Run ``len(rows)`` ticks, each row as :meth:`ArmRun._tick` writes it; return the ticks
    run and :data:`OK`, :data:`FAILED` (the failing tick's row written, its state left for
    Python), :data:`ARENA` or :data:`REACH`."""
    n = index[I_BRANCHES]
    steps = index[I_STEPS]
    supply_adr = index[I_SUPPLY_ADR]
    failed_adr = index[I_FAILED_ADR]
    readings = np.empty(READING_BRANCH * n + READING_SUPPLY + N_POWERS)
    currents = np.empty(n)
    refs = np.empty((n, 2))
    signals = np.empty(arm_tick.SIGNALS_PER_JOINT * n + arm_tick.TASK_SIGNALS)
    q, qd, p1, p2, wrench = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(3)
    circuit_readings(
        act, ctrl, length, velocity, supply_adr, act_adrs, ctrl_adrs, actuator_ids, packed, readings
    )
    arm_measure(nom, qpos, qvel, sensordata, readings, sensors, q, qd, p1, p2, wrench)
    base = READING_BRANCH * n + READING_SUPPLY
    for tick in range(rows.shape[0]):
        used = word(data_address, MAXUSE_STACK) + word(data_address, MAXUSE_ARENA)
        if used > index[I_ARENA_LIMIT]:
            return tick, ARENA
        t = float_at(data_address, TIME)
        arm_update(nom, ctl, t, q, qd, p1, p2, wrench, currents, signals)
        reach = arm_reach(nom, ctl, signals, low, high, found)
        if reach != REACH_OK:
            found[2], found[3] = t, reach
            return tick, REACH
        for k in range(n):
            ctrl[ctrl_adrs[k]] = currents[k]
            refs[k, 0] = signals[arm_tick.SIGNALS_PER_JOINT * k + 1] - low[k]
            refs[k, 1] = signals[arm_tick.SIGNALS_PER_JOINT * k + 2]
        for i in range(N_POWERS):
            energy[i] += readings[base + i] * period_s
        for _ in range(steps):
            _mj_step(model_address, data_address)
        circuit_readings(
            act,
            ctrl,
            length,
            velocity,
            supply_adr,
            act_adrs,
            ctrl_adrs,
            actuator_ids,
            packed,
            readings,
        )
        row = rows[tick]
        at = circuit_row(
            row,
            float_at(data_address, TIME),
            qpos,
            readings,
            refs,
            currents,
            actuator_force,
            actuator_ids,
            energy,
            sensordata,
        )
        arm_measure(nom, qpos, qvel, sensordata, readings, sensors, q, qd, p1, p2, wrench)
        arm_row_tail(nom, signals, currents, q, p1, p2, wrench, row, at)
        if not circuit_state_ok(
            qpos,
            qvel,
            act,
            pressure_adrs,
            proof_pa,
            warnings,
            warnings_at_start,
            userdata[failed_adr],
        ):
            return tick + 1, FAILED
    return rows.shape[0], OK


@numba.njit(nogil=True, cache=CACHE)
def first_unreachable_compiled(nom, targets, start, kinematics, low, high, tolerance, found):
    """:func:`~hydromj.bridge.arm_tick.first_unreachable`, compiled (a run's path check
    before its first step)."""
    return first_unreachable(nom, targets, start, kinematics, low, high, tolerance, found)
