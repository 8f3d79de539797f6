"""The one compiled tick loop of every machine with a hydraulic circuit (compiled when this
module is imported; cached on disk). Import through :func:`hydromj.sim.machine_run.
machine_kernel`, never directly.

:func:`run_machine_ticks` runs a chunk of ticks without the GIL, the same for every
controller: read the circuit (:func:`~hydromj.hydraulics.circuit_step.circuit_readings`),
the controller's tick (its currents and each actuator's reference), the valves' controls,
the tick's row, MuJoCo's steps through its C ``mj_step`` (the hub's native callbacks
integrate the circuit inside), the readings after them and the state check
(:func:`~hydromj.bridge.readings.circuit_state_ok`). The controller is the context it is
handed, and numba compiles the loop once for each kind of context (its stages picked by
the context's type when the loop compiles, never per tick):

- :class:`ServoContext`: every actuator's position servo along its waypoints
  (:mod:`hydromj.control.waypoints`), the paper's impedance controller on the vanes it names
  (:func:`~hydromj.control.impedance_tick.impedance_tick` on its hinge's angle and rate,
  its chambers' pressures and the environment's torque on the hinge, its built-in
  setpoints): :meth:`hydromj.sim.machine_run.MachineRun._tick`'s functions in its order;
- :class:`ArmContext`: the arm's impedance controller for N joints in joint or task space
  (:mod:`.arm_tick`: its nominal model's kinematics and inverse dynamics through MuJoCo's C
  functions), the reach check: :meth:`hydromj.sim.arm_run.ArmRun._tick`'s.

Each kind enters by its own thin function (:func:`run_servo_ticks`, :func:`run_arm_ticks`)
that makes its context inside the compiled code: so whether a kind's loop is compiled in this
process, or will load from the disk cache, is asked of its own entry. The rows are
the Python loop's bits. It stops at the first tick whose state fails the
check, before a tick that would start with MuJoCo's arena fuller than its limit, or where the
controller refuses its tick (an arm's trajectory out of reach); Python then names the
failure, or steps on.
"""

from __future__ import annotations

import hashlib
from collections import namedtuple
from pathlib import Path

import numba
import numpy as np
from numba import types
from numba.extending import overload

from hydromj.bridge import arm_tick, nominal
from hydromj.bridge.arm_tick import (
    REACH_OK,
    arm_measure,
    arm_reach,
    arm_row_tail,
    arm_update,
    first_unreachable,
)
from hydromj.bridge.compile_cache import cache_is_fresh, loop_cache_stamp
from hydromj.bridge.machine_tick import (
    ARENA,
    FAILED,
    OK,
    P_CTRL,
    P_CTRL_ADRS,
    P_QPOS,
    P_QVEL,
    P_SENSORS,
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
from hydromj.control import task_space, waypoints
from hydromj.control.impedance_tick import SIGNAL_NAMES, impedance_tick
from hydromj.control.trajectories import setpoint, torque_setpoint
from hydromj.control.waypoints import minimum_jerk, servo_current
from hydromj.hydraulics.circuit import N_POWERS
from hydromj.hydraulics.circuit_step import READING_BRANCH, READING_SUPPLY
from hydromj.hydraulics.compiled import caching, guard_cache
from hydromj.hydraulics.jit import jitable


def _stamp() -> str:
    """What the loop's cache is keyed on beyond the hydraulics' sources: every controller's
    and reader's source it inlines and this build's offsets."""
    layout = loop_layout()
    digest = hashlib.sha256()
    for module in (arm_tick, nominal, task_space, waypoints):
        digest.update(Path(module.__file__).read_bytes())
    for name in ("mujoco_calls.py", "machine_tick.py", "vane_index.py"):
        digest.update(Path(__file__).with_name(name).read_bytes())
    # the impedance controller's sources and the readers', as the elbow's loop keys on them
    digest.update(loop_cache_stamp().encode())
    return f"machine loop {layout.describe() if layout else None} {digest.hexdigest()[:16]}"


STAMP = _stamp()
guard_cache(__file__, STAMP, stale="machine_ticks.*.nb[ic]")
CACHE = caching()

REACH, NONFINITE = 3, 4
"""What :func:`run_machine_ticks` returns beside the ticks it ran, past
:mod:`.machine_tick`'s ``OK``, ``FAILED`` and ``ARENA``, where an arm's controller refused
its tick, no step taken: ``REACH``, the tick's trajectory out of reach (``found``: what
arm_reach found, the tick's time and its code); ``NONFINITE``, a valve current not finite
(``found``: the joint, the current, the time)."""

VANE_TRACES = len(SIGNAL_NAMES) + 3
"""What a servo tick records of each impedance-controlled vane, after MuJoCo's sensors: the
controller's signals, the environment's torque on the hinge and the hinge's angle and rate it
measured (:data:`~hydromj.sim.machine_control.IMPEDANCE_TRACES`)."""

ServoContext = namedtuple("ServoContext", "gains limits points point_starts vanes")
"""Every actuator's position servo and the impedance-controlled vanes: the servos' gains
(n × 2) and current limits [A], their waypoints (``points`` from ``point_starts``); ``vanes``
(index rows, ``V_*``; parameter rows; reduced-model rows; state rows, advanced in place;
trajectory rows; desired-torque rows; each hinge's angle at its travel's origin [rad]), a row
per vane (none: servos alone)."""

ArmContext = namedtuple("ArmContext", "nom ctl sensors low high found")
"""The arm's impedance controller: its nominal model's and its own arrays
(:mod:`.nominal`, :mod:`.arm_tick`), the sensors' addresses, each vane's travel [rad]
(``low``, ``high``) and what a refused tick found."""


def _is(context, kind) -> bool:
    return isinstance(context, types.BaseNamedTuple) and context.instance_class is kind


# --- the stages of a servo tick ---------------------------------------------------------------
@jitable
def _servo_scratch(context, n):
    """A vane's measurement (6), its signals, and what the row records of each vane."""
    vanes = context.vanes[0].shape[0]
    return np.empty(6), np.empty(len(SIGNAL_NAMES)), np.empty((vanes, VANE_TRACES))


@jitable
def _servo_control(context, work, plant, readings, t, currents, refs) -> int:
    """The servos' currents along their waypoints, then the impedance-controlled vanes'."""
    qpos, qvel = plant[P_QPOS], plant[P_QVEL]
    index, parameters, models, states, trajectories, torques, retracted = context.vanes
    measurement, signals, extra = work
    gains, limits, points, starts = (
        context.gains,
        context.limits,
        context.points,
        context.point_starts,
    )
    for k in range(currents.shape[0]):
        table = points[starts[k] : starts[k + 1]]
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
    return OK


@jitable
def _servo_tail(context, work, row, at, currents) -> None:
    """What the row records of each impedance-controlled vane, from ``at``."""
    extra = work[2]
    for j in range(extra.shape[0]):
        for i in range(VANE_TRACES):
            row[at + VANE_TRACES * j + i] = extra[j, i]


# --- the stages of an arm's tick --------------------------------------------------------------
@jitable
def _arm_scratch(context, n):
    """The controller's signals and what it measures: joint angles [rad] and rates [rad/s],
    chamber pressures [Pa], the wrench on the tool [N, N, N·m], the supply pressure [Pa]."""
    signals = np.empty(arm_tick.SIGNALS_PER_JOINT * n + arm_tick.TASK_SIGNALS)
    return signals, np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(3), np.empty(1)


@jitable
def _arm_measured(context, work, plant, readings) -> None:
    """What the arm's controller reads of the plant now (:func:`~.arm_tick.arm_measure`)."""
    _, q, qd, p1, p2, wrench, supply = work
    qpos, qvel, sensors = plant[P_QPOS], plant[P_QVEL], plant[P_SENSORS]
    arm_measure(
        context.nom, qpos, qvel, sensors, readings, context.sensors, q, qd, p1, p2, wrench, supply
    )


@jitable
def _arm_control(context, work, plant, readings, t, currents, refs) -> int:
    """The arm's controller's tick, refused where its trajectory leaves the arm's reach or a
    current is not finite (as the Python loop's ``set_currents`` refuses it)."""
    signals, q, qd, p1, p2, wrench, supply = work
    arm_update(context.nom, context.ctl, t, q, qd, p1, p2, wrench, supply[0], currents, signals)
    reach = arm_reach(context.nom, context.ctl, signals, context.low, context.high, context.found)
    if reach != REACH_OK:
        context.found[2], context.found[3] = t, reach
        return REACH
    for k in range(currents.shape[0]):
        if not np.isfinite(currents[k]):
            context.found[0], context.found[1], context.found[2] = k, currents[k], t
            return NONFINITE
    references = context.ctl[arm_tick.C_REFERENCES]
    for k in range(currents.shape[0]):
        refs[k, 0], refs[k, 1] = references[k, 0], references[k, 1]
    return OK


@jitable
def _arm_tail(context, work, row, at, currents) -> None:
    """The arm's controller's part of the row, from ``at`` (:func:`~.arm_tick.arm_row_tail`)."""
    signals, q, _, p1, p2, wrench, _ = work
    arm_row_tail(context.nom, context.ctl, signals, currents, q, p1, p2, wrench, row, at)


# --- the stages by the context's kind, picked when the loop compiles ---------------------------
def scratch(context, n):
    """The controller's work arrays for ``n`` actuators, made once per chunk (compiled
    only)."""
    raise NotImplementedError


def measured(context, work, plant, readings) -> None:
    """What the controller reads of the plant after the circuit's readings (compiled only)."""
    raise NotImplementedError


def control(context, work, plant, readings, t, currents, refs) -> int:
    """The controller's tick at ``t`` [s]: ``currents`` [A] and ``refs`` (each actuator's
    reference and its rate); :data:`~.machine_tick.OK` or why it refused (compiled only)."""
    raise NotImplementedError


def row_tail(context, work, row, at, currents) -> None:
    """The controller's part of the tick's row, from ``at`` (compiled only)."""
    raise NotImplementedError


def _pick(context, servo, arm):
    """A stage's implementation for the context's kind (None: no stage for it)."""
    if _is(context, ServoContext):
        return servo
    if _is(context, ArmContext):
        return arm
    return None


def _no_reading(context, work, plant, readings):
    return None


_STAGE = {"inline": "always", "jit_options": {"cache": CACHE}}


@overload(scratch, **_STAGE)
def _scratch(context, n):
    return _pick(context, _servo_scratch, _arm_scratch)


@overload(measured, **_STAGE)
def _measured(context, work, plant, readings):
    return _pick(context, _no_reading, _arm_measured)


@overload(control, **_STAGE)
def _control(context, work, plant, readings, t, currents, refs):
    return _pick(context, _servo_control, _arm_control)


@overload(row_tail, **_STAGE)
def _row_tail(context, work, row, at, currents):
    return _pick(context, _servo_tail, _arm_tail)


@jitable
def run_machine_ticks(context, plant, packed, period_s, energy, rows):
    """Run ``len(rows)`` ticks of the controller ``context`` on ``plant``
    (:mod:`.machine_tick`'s tuple), each row as the Python loop writes it (the tick's start:
    the state the controller read, what it set, the energies so far [J], kept before the
    steps that may fail); return the ticks run and :data:`~.machine_tick.OK`, ``FAILED``
    (the failing tick's row written, its state after the steps left for Python), ``ARENA``,
    or the controller's refusal (:data:`REACH`, :data:`NONFINITE`)."""
    ctrl, ctrl_adrs = plant[P_CTRL], plant[P_CTRL_ADRS]
    n = ctrl_adrs.shape[0]
    readings = np.empty(READING_BRANCH * n + READING_SUPPLY + N_POWERS)
    currents = np.empty(n)
    refs = np.empty((n, 2))
    work = scratch(context, n)
    # The readings of the state the tick starts from: the last tick's end (the powers do not
    # depend on the currents the controller is about to set; the positions and flows neither).
    read_circuit(plant, packed, readings)
    measured(context, work, plant, readings)
    base = READING_BRANCH * n + READING_SUPPLY
    for tick in range(rows.shape[0]):
        if arena_full(plant):
            return tick, ARENA
        t = time_now(plant)
        status = control(context, work, plant, readings, t, currents, refs)
        if status != OK:
            return tick, status
        for k in range(n):
            ctrl[ctrl_adrs[k]] = currents[k]
        at = circuit_row(rows[tick], plant, readings, refs, currents, energy)
        row_tail(context, work, rows[tick], at, currents)
        for i in range(N_POWERS):
            energy[i] += readings[base + i] * period_s
        step_plant(plant)
        read_circuit(plant, packed, readings)
        measured(context, work, plant, readings)
        if not plant_ok(plant):
            return tick + 1, FAILED
    return rows.shape[0], OK


@numba.njit(nogil=True, cache=CACHE)
def run_servo_ticks(
    gains, limits, points, point_starts, vanes, plant, packed, period_s, energy, rows
):
    """:func:`run_machine_ticks` under a :class:`ServoContext` of these."""
    context = ServoContext(gains, limits, points, point_starts, vanes)
    return run_machine_ticks(context, plant, packed, period_s, energy, rows)


@numba.njit(nogil=True, cache=CACHE)
def run_arm_ticks(nom, ctl, sensors, low, high, found, plant, packed, period_s, energy, rows):
    """:func:`run_machine_ticks` under an :class:`ArmContext` of these."""
    context = ArmContext(nom, ctl, sensors, low, high, found)
    return run_machine_ticks(context, plant, packed, period_s, energy, rows)


@numba.njit(nogil=True, cache=CACHE)
def first_unreachable_compiled(nom, targets, start, kinematics, low, high, tolerance, found):
    """:func:`~hydromj.bridge.arm_tick.first_unreachable`, compiled (an arm run's path check
    before its first step)."""
    return first_unreachable(nom, targets, start, kinematics, low, high, tolerance, found)


def cache_fresh(function: str) -> bool:
    """Whether ``function``'s compiled code will load from numba's disk cache (no compile)."""
    return cache_is_fresh(Path(__file__).name, (function,), STAMP)
