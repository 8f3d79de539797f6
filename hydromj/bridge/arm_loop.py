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
from hydromj.bridge import machine_tick as tick
from hydromj.bridge.arm_tick import (
    REACH_OK,
    arm_measure,
    arm_reach,
    arm_row_tail,
    arm_update,
    first_unreachable,
)
from hydromj.bridge.compile_cache import cache_is_fresh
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
from hydromj.hydraulics.circuit_step import READING_BRANCH, READING_SUPPLY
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
    for name in ("machine_tick.py", "constraint_rows.py"):
        digest.update(Path(__file__).with_name(name).read_bytes())
    return f"arm loop {layout.describe() if layout else None} {digest.hexdigest()[:16]}"


STAMP = _stamp()
guard_cache(__file__, STAMP, stale="arm_loop.*.nb[ic]")
CACHE = caching()

OK, FAILED, ARENA, REACH, NONFINITE = tick.OK, tick.FAILED, tick.ARENA, 3, 4
"""What :func:`run_arm_ticks` returns beside the ticks it ran: :mod:`.machine_tick`'s
``OK``, ``FAILED``, ``ARENA``, or, no step taken: ``REACH``, the tick's trajectory out of
reach (``found``: what arm_reach found, the tick's time and its code); ``NONFINITE``, a
valve current not finite (``found``: the joint, the current, the time)."""


@numba.njit(nogil=True, cache=CACHE)
def run_arm_ticks(plant, packed, period_s, energy, nom, ctl, sensors, low, high, found, rows):
    """Run ``len(rows)`` ticks of the arm's controller on ``plant`` (:mod:`.machine_tick`'s
    tuple), each row as :meth:`ArmRun._tick` writes it (the tick's start); return the ticks
    run and ``OK``, ``FAILED`` (the failing tick's row written, its state after the steps left
    for Python), ``ARENA`` or :data:`REACH`."""
    ctrl, ctrl_adrs = plant[tick.P_CTRL], plant[tick.P_CTRL_ADRS]
    qpos, qvel, sensordata = plant[tick.P_QPOS], plant[tick.P_QVEL], plant[tick.P_SENSORS]
    n = ctrl_adrs.shape[0]
    readings = np.empty(READING_BRANCH * n + READING_SUPPLY + N_POWERS)
    currents = np.empty(n)
    refs = np.empty((n, 2))
    signals = np.empty(arm_tick.SIGNALS_PER_JOINT * n + arm_tick.TASK_SIGNALS)
    q, qd, p1, p2, wrench = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(3)
    tick.read_circuit(plant, packed, readings)
    arm_measure(nom, qpos, qvel, sensordata, readings, sensors, q, qd, p1, p2, wrench)
    base = READING_BRANCH * n + READING_SUPPLY
    for step in range(rows.shape[0]):
        if tick.arena_full(plant):
            return step, tick.ARENA
        t = tick.time_now(plant)
        arm_update(nom, ctl, t, q, qd, p1, p2, wrench, currents, signals)
        reach = arm_reach(nom, ctl, signals, low, high, found)
        if reach != REACH_OK:
            found[2], found[3] = t, reach
            return step, REACH
        for k in range(n):
            if not np.isfinite(currents[k]):  # the Python loop's set_currents refuses it
                found[0], found[1], found[2] = k, currents[k], t
                return step, NONFINITE
        for k in range(n):
            ctrl[ctrl_adrs[k]] = currents[k]
            refs[k, 0] = signals[arm_tick.SIGNALS_PER_JOINT * k + 1] - low[k]
            refs[k, 1] = signals[arm_tick.SIGNALS_PER_JOINT * k + 2]
        # The row is the tick's start (the state the controller measured), kept before the
        # steps, as the elbow's and a circuit's.
        at = tick.circuit_row(rows[step], plant, readings, refs, currents, energy)
        arm_row_tail(nom, signals, currents, q, p1, p2, wrench, rows[step], at)
        for i in range(N_POWERS):
            energy[i] += readings[base + i] * period_s
        tick.step_plant(plant)
        tick.read_circuit(plant, packed, readings)
        arm_measure(nom, qpos, qvel, sensordata, readings, sensors, q, qd, p1, p2, wrench)
        if not tick.plant_ok(plant):
            return step + 1, tick.FAILED
    return rows.shape[0], tick.OK


LOOP = run_arm_ticks
"""The loop's numba dispatcher (what :func:`hydromj.sim.machine_run.noticed` asks)."""


@numba.njit(nogil=True, cache=CACHE)
def first_unreachable_compiled(nom, targets, start, kinematics, low, high, tolerance, found):
    """:func:`~hydromj.bridge.arm_tick.first_unreachable`, compiled (a run's path check
    before its first step)."""
    return first_unreachable(nom, targets, start, kinematics, low, high, tolerance, found)


def cache_fresh(function: str = "run_arm_ticks") -> bool:
    """Whether ``function``'s compiled code will load from numba's disk cache (no compile)."""
    return cache_is_fresh(Path(__file__).name, (function,), STAMP)
