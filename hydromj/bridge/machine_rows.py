"""The row a circuit's tick writes (:meth:`hydromj.sim.machine_run.MachineRun._row`), as one
jitable function: the compiled loops of the servo and the arm, and so the Python loop's
rows, share its layout."""

from __future__ import annotations

from hydromj.hydraulics.circuit import N_POWERS
from hydromj.hydraulics.circuit_step import READING_BRANCH, READING_SUPPLY
from hydromj.hydraulics.jit import jitable


@jitable
def circuit_row(row, time_s, qpos, readings, refs, currents, actuator_force, ids, energy, sensors):
    """``row``: the time, ``qpos``, per branch its position and reference, rate and
    reference rate, pressures, current, spool, force and flows, the supply's readings, the
    energies and ``sensors`` (MuJoCo's ``sensordata``). Returns where it ends."""
    n = ids.shape[0]
    nq = qpos.shape[0]
    row[0] = time_s
    for i in range(nq):
        row[1 + i] = qpos[i]
    at = 1 + nq
    for k in range(n):
        r = READING_BRANCH * k
        row[at], row[at + 1] = readings[r], refs[k, 0]
        row[at + 2], row[at + 3] = readings[r + 1], refs[k, 1]
        row[at + 4], row[at + 5] = readings[r + 2], readings[r + 3]
        row[at + 6], row[at + 7] = currents[k], readings[r + 4]
        row[at + 8] = actuator_force[ids[k]]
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
