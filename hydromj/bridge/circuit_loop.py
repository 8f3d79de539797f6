"""The compiled tick loop of a circuit run (compiled when this module is imported; cached on
disk). Import through :func:`hydromj.sim.machine_run.circuit_kernel`, never directly.

:func:`run_circuit_ticks` runs a chunk of ticks without the GIL: read the circuit
(:func:`~hydromj.hydraulics.circuit_step.circuit_readings`), each actuator's reference and
servo current (:mod:`hydromj.control.waypoints`), then on each impedance-controlled vane the
paper's controller (:func:`~hydromj.control.impedance_tick.impedance_tick` on its hinge's
angle and rate, its chambers' pressures and the environment's torque on the hinge, its
built-in setpoints), write the valves' controls, step MuJoCo through its C ``mj_step`` (the
hub's native callbacks integrate the circuit inside it), check the state
(:func:`~hydromj.bridge.readings.circuit_state_ok`) and write the tick's row: the very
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

from hydromj.bridge.compile_cache import cache_is_fresh, loop_cache_stamp
from hydromj.bridge.machine_tick import (
    ARENA,
    FAILED,
    OK,
    P_CTRL,
    P_CTRL_ADRS,
    P_QPOS,
    P_QVEL,
    arena_full,
    circuit_row,
    joint_torque,
    plant_ok,
    read_circuit,
    step_plant,
    time_now,
)
from hydromj.bridge.structs import loop_layout
from hydromj.bridge.vane_index import V_BRANCH, V_DOF, V_QPOS, V_TORQUE, V_TRAJECTORY
from hydromj.control import waypoints
from hydromj.control.impedance_tick import SIGNAL_NAMES, impedance_tick
from hydromj.control.trajectories import setpoint, torque_setpoint
from hydromj.control.waypoints import minimum_jerk, servo_current
from hydromj.hydraulics.circuit import N_POWERS
from hydromj.hydraulics.circuit_step import READING_BRANCH, READING_SUPPLY
from hydromj.hydraulics.compiled import caching, guard_cache


def _stamp() -> str:
    """What the loop's cache is keyed on beyond the hydraulics' sources: the servo's, the
    impedance controller's and the readers' sources and this build's offsets."""
    layout = loop_layout()
    digest = hashlib.sha256()
    digest.update(Path(waypoints.__file__).read_bytes())
    for name in ("machine_tick.py", "constraint_rows.py", "vane_index.py"):
        digest.update(Path(__file__).with_name(name).read_bytes())
    # the impedance controller's sources and the readers', as the elbow's loop keys on them
    digest.update(loop_cache_stamp().encode())
    return f"circuit loop {layout.describe() if layout else None} {digest.hexdigest()[:16]}"


STAMP = _stamp()
guard_cache(__file__, STAMP, stale="circuit_loop.*.nb[ic]")
CACHE = caching()


VANE_TRACES = len(SIGNAL_NAMES) + 3
"""What a tick records of each impedance-controlled vane, after MuJoCo's sensors: the
controller's signals, the environment's torque on the hinge and the hinge's angle and rate it
measured (:data:`~hydromj.sim.machine_control.IMPEDANCE_TRACES`)."""


@numba.njit(nogil=True, cache=CACHE)
def run_circuit_ticks(
    plant, gains, limits, points, point_starts, vanes, packed, period_s, energy, rows
):
    """Run ``len(rows)`` ticks on ``plant`` (:mod:`.machine_tick`'s tuple), each row as
    :meth:`MachineRun._tick` writes it (the tick's start); return the ticks run and
    :data:`~.machine_tick.OK`, :data:`~.machine_tick.FAILED` (the failing tick's row written,
    its state after the steps left for Python) or :data:`~.machine_tick.ARENA`.

    Every actuator's servo runs along its waypoints (``points`` from ``point_starts``); the
    vanes of ``vanes`` replace theirs with the paper's controller. ``vanes`` is (index rows,
    ``V_*``; parameter rows; reduced-model rows; state rows, advanced in place; trajectory
    rows; desired-torque rows; each hinge's angle at its travel's origin [rad]), a row per
    vane (none: servos alone)."""
    ctrl, ctrl_adrs, qpos, qvel = plant[P_CTRL], plant[P_CTRL_ADRS], plant[P_QPOS], plant[P_QVEL]
    index, parameters, models, states, trajectories, torques, retracted = vanes
    n = ctrl_adrs.shape[0]
    readings = np.empty(READING_BRANCH * n + READING_SUPPLY + N_POWERS)
    currents = np.empty(n)
    refs = np.empty((n, 2))
    measurement = np.empty(6)
    signals = np.empty(len(SIGNAL_NAMES))
    extra = np.empty((index.shape[0], VANE_TRACES))
    # The readings of the state the tick starts from: the last tick's end (the powers do not
    # depend on the currents the servo is about to set; the positions and flows neither).
    read_circuit(plant, packed, readings)
    base = READING_BRANCH * n + READING_SUPPLY
    for tick in range(rows.shape[0]):
        if arena_full(plant):
            return tick, ARENA
        t = time_now(plant)
        for k in range(n):
            table = points[point_starts[k] : point_starts[k + 1]]
            x_ref, v_ref = minimum_jerk(table, t)
            refs[k, 0], refs[k, 1] = x_ref, v_ref
            x, v = readings[READING_BRANCH * k], readings[READING_BRANCH * k + 1]
            currents[k] = servo_current(gains[k, 0], gains[k, 1], x_ref, x, v_ref, v, limits[k])
        for j in range(index.shape[0]):
            k, dof = index[j, V_BRANCH], index[j, V_DOF]
            measurement[0], measurement[1], measurement[2] = t, qpos[index[j, V_QPOS]], qvel[dof]
            r = READING_BRANCH * k
            measurement[3], measurement[4] = readings[r + 2], readings[r + 3]
            measurement[5] = joint_torque(plant, dof)
            desired = setpoint(index[j, V_TRAJECTORY], trajectories[j], t)
            torque_desired = torque_setpoint(index[j, V_TORQUE], torques[j], t)
            currents[k] = impedance_tick(
                parameters[j], models[j], states[j], desired, torque_desired, measurement, signals
            )
            refs[k, 0], refs[k, 1] = desired[0] - retracted[j], desired[1]
            for i in range(len(SIGNAL_NAMES)):
                extra[j, i] = signals[i]
            extra[j, len(SIGNAL_NAMES)] = measurement[5]
            extra[j, len(SIGNAL_NAMES) + 1] = measurement[1]
            extra[j, len(SIGNAL_NAMES) + 2] = measurement[2]
        for k in range(n):
            ctrl[ctrl_adrs[k]] = currents[k]
        # The row is the tick's start, as the elbow's: the state the controller read, what
        # it set for the tick, the energies so far; kept before a step that may fail.
        at = circuit_row(rows[tick], plant, readings, refs, currents, energy)
        for j in range(index.shape[0]):
            for i in range(VANE_TRACES):
                rows[tick, at + VANE_TRACES * j + i] = extra[j, i]
        for i in range(N_POWERS):
            energy[i] += readings[base + i] * period_s
        step_plant(plant)
        read_circuit(plant, packed, readings)
        if not plant_ok(plant):
            return tick + 1, FAILED
    return rows.shape[0], OK


LOOP = run_circuit_ticks
"""The loop's numba dispatcher (what :func:`hydromj.sim.machine_run.noticed` asks)."""


def cache_fresh(function: str = "run_circuit_ticks") -> bool:
    """Whether ``function``'s compiled code will load from numba's disk cache (no compile)."""
    return cache_is_fresh(Path(__file__).name, (function,), STAMP)
