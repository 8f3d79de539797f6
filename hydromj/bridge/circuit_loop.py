"""The compiled tick loop of a circuit run (compiled when this module is imported; cached on
disk). Import through :func:`hydromj.sim.machine_run.circuit_kernel`, never directly.

:func:`run_circuit_ticks` runs a chunk of servo ticks without the GIL: read the circuit
(:func:`~hydromj.hydraulics.circuit_step.circuit_readings`), each actuator's reference and
current (:mod:`hydromj.control.waypoints`), write the valves' controls, step MuJoCo through
its C ``mj_step`` (the hub's native callbacks integrate the circuit inside it), check the
state (:func:`~hydromj.bridge.readings.circuit_state_ok`) and write the tick's row: the very
functions, in the very order, of :meth:`hydromj.sim.machine_run.MachineRun._tick`, so the
rows are the same bits. It stops at the first tick whose state fails the check, or before a
tick that would start with MuJoCo's arena fuller than its limit; Python then names the
failure, or steps on.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numba
import numpy as np

from hydromj.bridge.machine_rows import circuit_row
from hydromj.bridge.mujoco_c import mj_step as _mj_step
from hydromj.bridge.pointers import float_at, word
from hydromj.bridge.readings import circuit_state_ok
from hydromj.bridge.structs import loop_layout
from hydromj.control import waypoints
from hydromj.control.waypoints import minimum_jerk, servo_current
from hydromj.hydraulics.circuit import N_POWERS
from hydromj.hydraulics.circuit_step import READING_BRANCH, READING_SUPPLY, circuit_readings
from hydromj.hydraulics.compiled import caching, guard_cache


def _stamp() -> str:
    """What the loop's cache is keyed on beyond the hydraulics' sources: the servo's and the
    readers' sources and this build's offsets."""
    layout = loop_layout()
    digest = hashlib.sha256()
    digest.update(Path(waypoints.__file__).read_bytes())
    for name in ("pointers.py", "mujoco_c.py", "readings.py", "machine_rows.py"):
        digest.update(Path(__file__).with_name(name).read_bytes())
    return f"circuit loop {layout.describe() if layout else None} {digest.hexdigest()[:16]}"


_LAYOUT = loop_layout()
if _LAYOUT is None:
    raise ImportError("this MuJoCo build's mjData layout is not recognised for the loop")
TIME = _LAYOUT.time
NARENA, MAXUSE_STACK, MAXUSE_ARENA = _LAYOUT.arena_sizes
guard_cache(__file__, _stamp(), stale="circuit_loop.*.nb[ic]")
CACHE = caching()

# The index row.
I_SUPPLY_ADR, I_BRANCHES, I_STEPS, I_ARENA_LIMIT, I_FAILED_ADR, I_SIZE = 0, 1, 2, 3, 4, 5
OK, FAILED, ARENA = 0, 1, 2
"""What :func:`run_circuit_ticks` returns beside the ticks it ran (as the elbow's loop)."""


@numba.njit(nogil=True, cache=CACHE)
def run_circuit_ticks(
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
    gains,
    limits,
    points,
    point_starts,
    packed,
    period_s,
    energy,
    rows,
):
    """Run ``len(rows)`` ticks, each row as :meth:`MachineRun._row` writes it; return the
    ticks run and :data:`OK`, :data:`FAILED` (the failing tick's row written, its state left
    for Python) or :data:`ARENA`."""
    n = index[I_BRANCHES]
    steps = index[I_STEPS]
    supply_adr = index[I_SUPPLY_ADR]
    failed_adr = index[I_FAILED_ADR]
    readings = np.empty(READING_BRANCH * n + READING_SUPPLY + N_POWERS)
    currents = np.empty(n)
    refs = np.empty((n, 2))
    # The readings of the state the tick starts from: the last tick's end (the powers do not
    # depend on the currents the servo is about to set; the positions and flows neither).
    circuit_readings(
        act, ctrl, length, velocity, supply_adr, act_adrs, ctrl_adrs, actuator_ids, packed, readings
    )
    base = READING_BRANCH * n + READING_SUPPLY
    for tick in range(rows.shape[0]):
        used = word(data_address, MAXUSE_STACK) + word(data_address, MAXUSE_ARENA)
        if used > index[I_ARENA_LIMIT]:
            return tick, ARENA
        t = float_at(data_address, TIME)
        for k in range(n):
            table = points[point_starts[k] : point_starts[k + 1]]
            x_ref, v_ref = minimum_jerk(table, t)
            refs[k, 0], refs[k, 1] = x_ref, v_ref
            x, v = readings[READING_BRANCH * k], readings[READING_BRANCH * k + 1]
            currents[k] = servo_current(gains[k, 0], gains[k, 1], x_ref, x, v_ref, v, limits[k])
            ctrl[ctrl_adrs[k]] = currents[k]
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
        circuit_row(
            rows[tick],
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
