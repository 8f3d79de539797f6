"""One MuJoCo step of a whole circuit, on MuJoCo's own flat arrays: the supply's and every
branch's activation, each valve's current, each cylinder's actuator length and velocity
(MuJoCo's transmission: a slide joint, or a spatial tendon between two bodies). The
native callback of the circuit's last actuator runs it (the one MuJoCo calls last, after it
has cleared every member's ``act_dot``) and writes every member's rate."""

from __future__ import annotations

import math

import numpy as np

from hydromj.hydraulics.circuit import N_POWERS, branch_inflows, circuit_powers, supply_pressure
from hydromj.hydraulics.circuit_block import chamber_inputs
from hydromj.hydraulics.circuit_layout import (
    B_RETRACTED_LENGTH,
    BRANCH_INPUTS,
    EXTENSION,
    EXTENSION_RATE,
    S_IDEAL,
    SPOOL_POSITION,
    SUPPLY_PRESSURE,
    VALVE_CURRENT,
    block_scale,
    block_size,
    branch_count,
    branch_states,
    cap_index,
    circuit_size,
    is_folded,
    is_jet_pipe,
    jet_params,
    param_base,
    rotor_slot,
    state_base,
)
from hydromj.hydraulics.integrator import MAX_SUBSTEPS_PER_TICK, advance
from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import P_RADIUS, TIP_POSITION
from hydromj.hydraulics.supply import pump_flow, relief_flow


@jitable
def gather_block(
    act: np.ndarray,
    length: np.ndarray,
    supply_act_adr: int,
    act_adrs: np.ndarray,
    actuator_ids: np.ndarray,
    p: np.ndarray,
    out: np.ndarray,
) -> None:
    """The block's state from MuJoCo's arrays into ``out``: the supply's activation, each
    branch's, and each extension (the actuator's length less the retracted length); a folded
    vane's rotor position and rate from its activation, its link's position its length's."""
    n = branch_count(p)
    size = circuit_size(p)
    out[SUPPLY_PRESSURE] = act[supply_act_adr]
    for k in range(n):
        base = state_base(p, k)
        states = branch_states(p, k)
        for i in range(states):
            out[base + i] = act[act_adrs[k] + i]
        position = length[actuator_ids[k]] - p[param_base(k) + B_RETRACTED_LENGTH]
        if is_folded(p, k):
            slot = rotor_slot(p, k)
            out[size + k] = act[act_adrs[k] + states]
            out[slot] = act[act_adrs[k] + states + 1]
            out[slot + 1] = position
        else:
            out[size + k] = position


@jitable
def gather_inputs(
    ctrl: np.ndarray,
    velocity: np.ndarray,
    ctrl_adrs: np.ndarray,
    actuator_ids: np.ndarray,
    state: np.ndarray,
    p: np.ndarray,
    out: np.ndarray,
) -> None:
    """The block's inputs into ``out``: each valve's current, each actuator's position (the
    block's) and rate (MuJoCo's actuator velocity: a folded vane's link's)."""
    n = branch_count(p)
    size = circuit_size(p)
    for k in range(n):
        out[BRANCH_INPUTS * k + VALVE_CURRENT] = ctrl[ctrl_adrs[k]]
        out[BRANCH_INPUTS * k + EXTENSION] = state[size + k]
        out[BRANCH_INPUTS * k + EXTENSION_RATE] = velocity[actuator_ids[k]]


@jitable
def step_circuit(
    act: np.ndarray,
    act_dot: np.ndarray,
    ctrl: np.ndarray,
    length: np.ndarray,
    velocity: np.ndarray,
    supply_act_adr: int,
    act_adrs: np.ndarray,
    ctrl_adrs: np.ndarray,
    actuator_ids: np.ndarray,
    p: np.ndarray,
    dt: float,
    max_substep_s: float,
) -> bool:
    """Integrate the circuit of packed parameters ``p`` over MuJoCo's step ``dt`` [s] (the
    currents and rod rates held, the extensions moving at them) and write every member's
    ``act_dot`` so that MuJoCo's Euler update lands on the implicit solution. NaN rates and
    False if Newton failed or the steps are not sane (never an exception: this runs inside
    MuJoCo)."""
    n = branch_count(p)
    size = block_size(p)
    state = np.empty(size)
    gather_block(act, length, supply_act_adr, act_adrs, actuator_ids, p, state)
    inputs = np.zeros(BRANCH_INPUTS * n)
    gather_inputs(ctrl, velocity, ctrl_adrs, actuator_ids, state, p, inputs)
    end = np.empty(size)
    sane = dt > 0.0 and max_substep_s > 0.0 and dt < math.inf
    ok = (
        sane
        and dt <= MAX_SUBSTEPS_PER_TICK * max_substep_s
        and advance(state, inputs, p, block_scale(p), dt, max_substep_s, end)
    )
    rate = (end[SUPPLY_PRESSURE] - state[SUPPLY_PRESSURE]) / dt if ok else math.nan
    act_dot[supply_act_adr] = rate
    circuit = circuit_size(p)
    for k in range(n):
        base = state_base(p, k)
        states = branch_states(p, k)
        for i in range(states):
            act_dot[act_adrs[k] + i] = (end[base + i] - state[base + i]) / dt if ok else math.nan
        if is_folded(p, k):
            slot = rotor_slot(p, k)
            adr = act_adrs[k] + states
            moved = (end[circuit + k] - state[circuit + k]) / dt
            act_dot[adr] = moved if ok else math.nan
            act_dot[adr + 1] = (end[slot] - state[slot]) / dt if ok else math.nan
    return ok


READING_BRANCH = 7
"""Per branch in :func:`circuit_readings`: extension [m], rate [m/s] (a folded vane's link's),
cap and rod pressures [Pa], spool [1] (a jet pipe's tip over its jet's radius), the valve's
net flows into the cap and the rod side [m^3/s] (a jet pipe's: its lines')."""
READING_SUPPLY = 4
"""Then the supply: pressure [Pa], the pump's, the relief's and the valves' drawn flows
[m^3/s]; then the ``POWER_*`` terms [W] of :func:`~.circuit.circuit_powers`."""


@jitable
def circuit_readings(
    act: np.ndarray,
    ctrl: np.ndarray,
    length: np.ndarray,
    velocity: np.ndarray,
    supply_act_adr: int,
    act_adrs: np.ndarray,
    ctrl_adrs: np.ndarray,
    actuator_ids: np.ndarray,
    p: np.ndarray,
    out: np.ndarray,
) -> None:
    """What a run records of a circuit now, from MuJoCo's arrays, into ``out`` (the layout
    of :data:`READING_BRANCH` and :data:`READING_SUPPLY`, then the powers)."""
    n = branch_count(p)
    size = circuit_size(p)
    state = np.empty(block_size(p))
    gather_block(act, length, supply_act_adr, act_adrs, actuator_ids, p, state)
    inputs = np.zeros(BRANCH_INPUTS * n)
    gather_inputs(ctrl, velocity, ctrl_adrs, actuator_ids, state, p, inputs)
    seen = np.empty(BRANCH_INPUTS * n)  # the powers' work is on the rotor, where folded
    chamber_inputs(state, inputs, p, seen)
    drawn = 0.0
    for k in range(n):
        rate = velocity[actuator_ids[k]]
        into_cap, into_rod, draw = branch_inflows(state, p, k)
        drawn += draw
        base = READING_BRANCH * k
        sb = state_base(p, k)
        cap_i = cap_index(p, k)
        out[base] = state[rotor_slot(p, k) + 1] if is_folded(p, k) else state[size + k]
        out[base + 1] = rate
        out[base + 2] = state[cap_i]
        out[base + 3] = state[cap_i + 1]
        if is_jet_pipe(p, k):
            out[base + 4] = state[sb + TIP_POSITION] / jet_params(p, k)[P_RADIUS]
        else:
            out[base + 4] = state[sb + SPOOL_POSITION]
        out[base + 5] = into_cap
        out[base + 6] = into_rod
    base = READING_BRANCH * n
    supply = supply_pressure(state, p)
    ideal = p[S_IDEAL] > 0.0
    out[base] = supply
    out[base + 1] = drawn if ideal else pump_flow(supply, p)
    out[base + 2] = 0.0 if ideal else relief_flow(supply, p)
    out[base + 3] = drawn
    powers = np.empty(N_POWERS)
    circuit_powers(state, seen, p, powers)
    for i in range(N_POWERS):
        out[base + READING_SUPPLY + i] = powers[i]


def readings_size(branches: int) -> int:
    """How long :func:`circuit_readings`' row is for ``branches`` branches."""
    return READING_BRANCH * branches + READING_SUPPLY + N_POWERS
