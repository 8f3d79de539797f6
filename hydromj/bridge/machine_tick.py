"""What the compiled loops of a model with a hydraulic circuit share, the servos' and the
arm's: the plant as one tuple (:data:`P_MODEL` ...; built by :meth:`hydromj.sim.machine_run.
MachineRun._loop_arguments`), the arena check before a tick, the circuit's readings, MuJoCo's
steps, the state check after them, and the row a tick writes (the Python loop's
:meth:`~hydromj.sim.machine_run.MachineRun._row`, the same layout)."""

from __future__ import annotations

from hydromj.bridge.constraint_rows import environment_torque
from hydromj.bridge.mujoco_c import mj_step
from hydromj.bridge.pointers import float_at, word
from hydromj.bridge.readings import circuit_state_ok
from hydromj.bridge.structs import loop_layout
from hydromj.hydraulics.circuit import N_POWERS
from hydromj.hydraulics.circuit_step import READING_BRANCH, READING_SUPPLY, circuit_readings
from hydromj.hydraulics.jit import jitable

_LAYOUT = loop_layout()
if _LAYOUT is None:
    raise ImportError("this MuJoCo build's mjData layout is not recognised for the loop")
TIME = _LAYOUT.time
NARENA, MAXUSE_STACK, MAXUSE_ARENA = _LAYOUT.arena_sizes

# The plant's tuple.
(
    P_MODEL,  # the model's address
    P_DATA,  # the data's address
    P_QPOS,
    P_QVEL,
    P_ACT,
    P_CTRL,
    P_LENGTH,  # actuator_length
    P_VELOCITY,  # actuator_velocity
    P_FORCE,  # actuator_force
    P_SENSORS,  # sensordata
    P_USERDATA,
    P_WARNINGS,  # d.warning.number
    P_WARNINGS_AT_START,
    P_PRESSURE_ADRS,  # the activations that are pressures
    P_PROOF_PA,  # and their proof pressures
    P_INDEX,  # int64: the I_* row
    P_ACT_ADRS,  # per branch
    P_CTRL_ADRS,
    P_IDS,  # actuator ids
    P_QFRC_CONSTRAINT,  # qfrc_constraint (an environment's torque on a joint)
) = range(20)

# The index row.
I_SUPPLY_ADR, I_BRANCHES, I_STEPS, I_ARENA_LIMIT, I_FAILED_ADR = 0, 1, 2, 3, 4
I_NV, I_SPARSE, I_SIZE = 5, 6, 7  # the model's nv, and whether its Jacobians are sparse
OK, FAILED, ARENA = 0, 1, 2
"""What a loop returns beside the ticks it ran: all ran, a failing state (its row written,
its state left for Python), MuJoCo's arena past its share before a tick."""


@jitable
def arena_full(plant) -> bool:
    """Whether MuJoCo's arena is fuller than the loop's limit (a tick must not start)."""
    data = plant[P_DATA]
    used = word(data, MAXUSE_STACK) + word(data, MAXUSE_ARENA)
    return used > plant[P_INDEX][I_ARENA_LIMIT]


@jitable
def joint_torque(plant, dof) -> float:
    """The torque the environment applies on ``dof`` [N·m] (:func:`~hydromj.bridge.
    constraint_rows.environment_torque`)."""
    index = plant[P_INDEX]
    sparse = index[I_SPARSE] != 0
    return environment_torque(plant[P_DATA], plant[P_QFRC_CONSTRAINT], dof, index[I_NV], sparse)


@jitable
def time_now(plant) -> float:
    """MuJoCo's ``d.time`` [s]."""
    return float_at(plant[P_DATA], TIME)


@jitable
def read_circuit(plant, packed, readings) -> None:
    """The circuit's readings now (:func:`~hydromj.hydraulics.circuit_step.circuit_readings`)."""
    circuit_readings(
        plant[P_ACT],
        plant[P_CTRL],
        plant[P_LENGTH],
        plant[P_VELOCITY],
        plant[P_INDEX][I_SUPPLY_ADR],
        plant[P_ACT_ADRS],
        plant[P_CTRL_ADRS],
        plant[P_IDS],
        packed,
        readings,
    )


@jitable
def step_plant(plant) -> None:
    """A tick's MuJoCo steps (the hub's native callbacks integrate the circuit inside)."""
    for _ in range(plant[P_INDEX][I_STEPS]):
        mj_step(plant[P_MODEL], plant[P_DATA])


@jitable
def plant_ok(plant) -> bool:
    """The state check after a tick's steps (:func:`~hydromj.bridge.readings.
    circuit_state_ok`)."""
    return circuit_state_ok(
        plant[P_QPOS],
        plant[P_QVEL],
        plant[P_ACT],
        plant[P_PRESSURE_ADRS],
        plant[P_PROOF_PA],
        plant[P_WARNINGS],
        plant[P_WARNINGS_AT_START],
        plant[P_USERDATA][plant[P_INDEX][I_FAILED_ADR]],
    )


@jitable
def circuit_row(row, plant, readings, refs, currents, energy) -> int:
    """``row``: the time, ``qpos``, per branch its position and reference, rate and
    reference rate, pressures, current, spool, force and flows, the supply's readings, the
    energies and MuJoCo's ``sensordata``. Returns where it ends."""
    qpos, ids, sensors, force = plant[P_QPOS], plant[P_IDS], plant[P_SENSORS], plant[P_FORCE]
    n = ids.shape[0]
    nq = qpos.shape[0]
    row[0] = time_now(plant)
    for i in range(nq):
        row[1 + i] = qpos[i]
    at = 1 + nq
    for k in range(n):
        r = READING_BRANCH * k
        row[at], row[at + 1] = readings[r], refs[k, 0]
        row[at + 2], row[at + 3] = readings[r + 1], refs[k, 1]
        row[at + 4], row[at + 5] = readings[r + 2], readings[r + 3]
        row[at + 6], row[at + 7] = currents[k], readings[r + 4]
        row[at + 8] = force[ids[k]]
        row[at + 9], row[at + 10] = readings[r + 5], readings[r + 6]
        at += 11
    for i in range(READING_SUPPLY):
        row[at + i] = readings[READING_BRANCH * n + i]
    at += READING_SUPPLY
    for i in range(N_POWERS):
        row[at + i] = energy[i]
    at += N_POWERS
    for i in range(sensors.shape[0]):
        row[at + i] = sensors[i]
    return at + sensors.shape[0]
