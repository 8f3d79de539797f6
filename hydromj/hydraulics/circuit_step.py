"""One MuJoCo step of a whole circuit, on MuJoCo's own flat arrays: the supply's and every
branch's activation, each valve's current, each cylinder's actuator length and velocity
(MuJoCo's transmission: a slide joint, or a spatial tendon between two bodies). The
native callback of the circuit's last actuator runs it (the one MuJoCo calls last, after it
has cleared every member's ``act_dot``) and writes every member's rate."""

from __future__ import annotations

import math

import numpy as np

from hydromj.hydraulics.circuit_layout import (
    B_RETRACTED_LENGTH,
    BRANCH_INPUTS,
    BRANCH_STATES,
    EXTENSION,
    EXTENSION_RATE,
    SUPPLY_PRESSURE,
    VALVE_CURRENT,
    block_scale,
    block_size,
    branch_count,
    circuit_size,
    param_base,
    state_base,
)
from hydromj.hydraulics.integrator import MAX_SUBSTEPS_PER_TICK, advance
from hydromj.hydraulics.jit import jitable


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
    branch's, and each extension (the actuator's length less the retracted length)."""
    n = branch_count(p)
    size = circuit_size(n)
    out[SUPPLY_PRESSURE] = act[supply_act_adr]
    for k in range(n):
        base = state_base(k)
        for i in range(BRANCH_STATES):
            out[base + i] = act[act_adrs[k] + i]
        out[size + k] = length[actuator_ids[k]] - p[param_base(k) + B_RETRACTED_LENGTH]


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
    size = block_size(n)
    state = np.empty(size)
    gather_block(act, length, supply_act_adr, act_adrs, actuator_ids, p, state)
    inputs = np.zeros(BRANCH_INPUTS * n)
    for k in range(n):
        inputs[BRANCH_INPUTS * k + VALVE_CURRENT] = ctrl[ctrl_adrs[k]]
        inputs[BRANCH_INPUTS * k + EXTENSION] = state[circuit_size(n) + k]
        inputs[BRANCH_INPUTS * k + EXTENSION_RATE] = velocity[actuator_ids[k]]
    end = np.empty(size)
    sane = dt > 0.0 and max_substep_s > 0.0 and dt < math.inf
    ok = (
        sane
        and dt <= MAX_SUBSTEPS_PER_TICK * max_substep_s
        and advance(state, inputs, p, block_scale(p), dt, max_substep_s, end)
    )
    rate = (end[SUPPLY_PRESSURE] - state[SUPPLY_PRESSURE]) / dt if ok else math.nan
    act_dot[supply_act_adr] = rate
    for k in range(n):
        base = state_base(k)
        for i in range(BRANCH_STATES):
            act_dot[act_adrs[k] + i] = (end[base + i] - state[base + i]) / dt if ok else math.nan
    return ok
