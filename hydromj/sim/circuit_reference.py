"""A hydraulic circuit driving point masses, as one ODE for SciPy's stiff solvers: the very
same circuit right-hand side (:mod:`hydromj.hydraulics.circuit`), each cylinder's rod a mass
pushed back by a constant load (or held still), and running integrals of the power terms and
of the flows, so that energy and volume balances can be checked against the states alone.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from hydromj.circuit_params import (
    CylinderParams,
    JetPipeValveParams,
    SpoolValveParams,
    SupplyParams,
    VaneParams,
)
from hydromj.errors import DivergenceError
from hydromj.hydraulics.circuit import (
    N_POWERS,
    branch_inflows,
    circuit_powers,
    circuit_rhs,
    piston_leak,
    rod_force,
)
from hydromj.hydraulics.circuit_layout import (
    BRANCH_INPUTS,
    EXTENSION,
    EXTENSION_RATE,
    SUPPLY_PRESSURE,
    VALVE_CURRENT,
    block_scale,
    branch_count,
    branch_states,
    cap_index,
    circuit_size,
    is_jet_pipe,
    pack_circuit,
    state_base,
)
from hydromj.hydraulics.layout import PORT1_PRESSURE, PORT2_PRESSURE


@dataclasses.dataclass(frozen=True)
class RodLoad:
    """What a cylinder's rod drives: a mass [kg] (None: the rod is held still at its
    extension) pushed back by a constant force [N], from an extension [m] at rest."""

    extension_m: float
    mass_kg: float | None = None
    force_n: float = 0.0


@dataclasses.dataclass(frozen=True)
class CircuitTrace:
    """A reference run, sampled: times [s], the circuit's states, each rod's extension [m]
    and rate [m/s], the running integrals of the power terms [J] (``POWER_*`` order), of
    each valve's net flow into the cap side and into the rod side [m^3], of each piston's
    leakage and of what each valve draws from the supply [m^3]."""

    time_s: np.ndarray
    states: np.ndarray  # (samples, circuit states)
    extension_m: np.ndarray  # (samples, branches)
    rate_m_s: np.ndarray
    energy_j: np.ndarray  # (samples, N_POWERS)
    cap_inflow_m3: np.ndarray  # (samples, branches)
    rod_inflow_m3: np.ndarray
    piston_leak_m3: np.ndarray
    supply_draw_m3: np.ndarray


def simulate_circuit(
    supply: SupplyParams,
    branches: Sequence[tuple[SpoolValveParams | JetPipeValveParams, CylinderParams | VaneParams]],
    loads: Sequence[RodLoad],
    currents: Callable[[float], Sequence[float]],
    duration_s: float,
    initial_state: np.ndarray,
    samples: int = 2001,
    rtol: float = 1e-9,
) -> CircuitTrace:
    """Integrate the circuit and its rods with SciPy's BDF from ``initial_state`` (the
    circuit's states) over ``duration_s`` [s], the valve currents [A] from ``currents(t)``."""
    p = pack_circuit(supply, branches)
    n = len(branches)
    size = circuit_size(p)
    if len(loads) != n or len(initial_state) != size:
        raise ValueError(f"{n} branches need {n} loads and {size} initial states")
    mech = size  # each branch: extension, rate
    quad = mech + 2 * n  # powers, then cap inflow, rod inflow, leakage and draw per branch
    total = quad + N_POWERS + 4 * n
    inputs = np.empty(BRANCH_INPUTS * n)
    rates = np.empty(size)
    powers = np.empty(N_POWERS)

    def fill_inputs(t: float, x: np.ndarray) -> None:
        command = currents(t)
        for k in range(n):
            inputs[BRANCH_INPUTS * k + VALVE_CURRENT] = command[k]
            inputs[BRANCH_INPUTS * k + EXTENSION] = x[mech + 2 * k]
            inputs[BRANCH_INPUTS * k + EXTENSION_RATE] = x[mech + 2 * k + 1]

    def f(t: float, x: np.ndarray) -> np.ndarray:
        y = x[:size]
        fill_inputs(t, x)
        circuit_rhs(y, inputs, p, rates)
        circuit_powers(y, inputs, p, powers)
        dx = np.zeros(total)
        dx[:size] = rates
        dx[quad : quad + N_POWERS] = powers
        for k, load in enumerate(loads):
            dx[mech + 2 * k] = x[mech + 2 * k + 1]
            if load.mass_kg is not None:
                dx[mech + 2 * k + 1] = (rod_force(y, inputs, p, k) - load.force_n) / load.mass_kg
            into_cap, into_rod, drawn = branch_inflows(y, p, k)
            base = quad + N_POWERS + 4 * k
            dx[base] = into_cap
            dx[base + 1] = into_rod
            dx[base + 2] = piston_leak(y, p, k)
            dx[base + 3] = drawn
        return dx

    x0 = np.zeros(total)
    x0[:size] = initial_state
    for k, load in enumerate(loads):
        x0[mech + 2 * k] = load.extension_m
    times = np.linspace(0.0, duration_s, samples)
    # The integrals feed nothing back: their columns are empty (differenced, SciPy would
    # grow their step without bound looking for an effect).
    sparsity = np.ones((total, total))
    sparsity[:, quad:] = 0.0
    solution = solve_ivp(
        f,
        (0.0, duration_s),
        x0,
        method="BDF",
        t_eval=times,
        rtol=rtol,
        atol=_atol(x0, p),
        jac_sparsity=sparsity,
    )
    if not solution.success:
        raise DivergenceError(f"the circuit reference failed: {solution.message}", solution.t[-1])
    x = solution.y.T
    ext = x[:, mech : mech + 2 * n : 2]
    flows = x[:, quad + N_POWERS :]
    return CircuitTrace(
        time_s=solution.t,
        states=x[:, :size],
        extension_m=ext,
        rate_m_s=x[:, mech + 1 : mech + 2 * n : 2],
        energy_j=x[:, quad : quad + N_POWERS],
        cap_inflow_m3=flows[:, 0::4],
        rod_inflow_m3=flows[:, 1::4],
        piston_leak_m3=flows[:, 2::4],
        supply_draw_m3=flows[:, 3::4],
    )


def _atol(x0: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Absolute tolerances per state: 1 Pa on pressures, 1e-9 on spools, 1e-9 of its scale
    on a jet pipe's torque motor, tip and lines (:func:`~.circuit_layout.block_scale`),
    1e-12 m and m/s on the rods, 1e-6 J and 1e-15 m^3 on the integrals."""
    n = branch_count(p)
    size = circuit_size(p)
    scale = block_scale(p)
    atol = np.full(len(x0), 1e-6)
    atol[SUPPLY_PRESSURE] = 1.0
    for k in range(n):
        base = state_base(p, k)
        states = branch_states(p, k)
        atol[base : base + states] = 1e-9 * scale[base : base + states]
        if is_jet_pipe(p, k):
            atol[base + PORT1_PRESSURE] = atol[base + PORT2_PRESSURE] = 1.0
        else:
            atol[base : base + 2] = 1e-9
        cap_i = cap_index(p, k)
        atol[cap_i] = atol[cap_i + 1] = 1.0
    atol[size : size + 2 * n] = 1e-12
    atol[size + 2 * n + N_POWERS :] = 1e-15
    return atol


@dataclasses.dataclass(frozen=True)
class MachineTrace:
    """A reference run of a whole circuit model, sampled: times [s], MuJoCo's ``qpos`` and
    ``qvel``, the circuit's states (supply, then each branch's four) and each folded vane's
    rotor position and rate (columns in branch order; none without a folded vane)."""

    time_s: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    states: np.ndarray
    rotors: np.ndarray  # (samples, 2 per folded branch)


def simulate_machine(
    model,
    spec,
    currents: Callable[[float], Sequence[float]],
    duration_s: float,
    samples: int = 501,
    rtol: float = 1e-8,
) -> MachineTrace:
    """A circuit model (``spec``: its :class:`~hydromj.bridge.circuit_blocks.CircuitSpec`)
    as one ODE for SciPy's BDF, in continuous time: MuJoCo's rigid-body functions for the
    mechanics (mass matrix, bias and passive forces, each cylinder's moment along its
    transmission: no contacts), the circuit block's right-hand side for the hydraulics and a
    folded vane's rotor (:func:`~hydromj.hydraulics.circuit_block.circuit_block_rhs`), each
    rod's force from the pressures of the moment (not a step's end, as inside MuJoCo's step),
    a folded vane's its shaft's. From the run's start pose at rest (the ``home`` keyframe's,
    if any), the activation as the spec says."""
    import mujoco

    from hydromj.bridge.blocks import unactuated
    from hydromj.hydraulics.circuit_block import circuit_block_rhs
    from hydromj.hydraulics.circuit_layout import (
        block_size,
        param_base,
        rotor_slot,
    )
    from hydromj.hydraulics.circuit_rotor import circuit_shaft_torque
    from hydromj.model.mjcf import start_pose
    from hydromj.sim.circuit_scene import extensions

    model = unactuated(model)
    data = mujoco.MjData(model)
    start_pose(model, data)
    mujoco.mj_forward(model, data)
    p = spec.packed()
    n = len(spec.branches)
    size = circuit_size(p)
    folded = [k for k, b in enumerate(spec.branches) if b.rotor is not None]
    slots = {k: (j, rotor_slot(p, k)) for j, k in enumerate(folded)}  # its rotor's, the block's
    nq, nv = model.nq, model.nv
    y0 = np.zeros(size)
    rotors0 = np.zeros(2 * len(folded))
    activation = spec.initial_activation(extensions(model, data, spec))
    y0[SUPPLY_PRESSURE] = activation[spec.supply_member.act_adr][0]
    for k, b in enumerate(spec.branches):
        states = activation[b.member.act_adr]
        own = b.hydraulic_states
        y0[state_base(p, k) : state_base(p, k) + own] = states[:own]
        if k in slots:
            j = slots[k][0]
            rotors0[2 * j : 2 * j + 2] = states[own : own + 2]
    ids = [b.member.actuator_id for b in spec.branches]
    retracted = np.array([b.actuator.branch_values()["retracted_length"] for b in spec.branches])
    inputs = np.empty(BRANCH_INPUTS * n)
    block = np.empty(block_size(p))
    rates = np.empty(block_size(p))
    moment = np.zeros((model.nu, nv))
    top = nq + nv + size

    def f(t: float, x: np.ndarray) -> np.ndarray:
        data.qpos[:] = x[:nq]
        data.qvel[:] = x[nq : nq + nv]
        mujoco.mj_forward(model, data)  # actuation off: bias, passive, M, moments
        mujoco.mju_sparse2dense(
            moment,
            data.actuator_moment,
            data.moment_rownnz,
            data.moment_rowadr,
            data.moment_colind,
        )
        block[:size] = x[nq + nv : top]
        command = currents(t)
        for k, i in enumerate(ids):
            position = data.actuator_length[i] - retracted[k]
            inputs[BRANCH_INPUTS * k + VALVE_CURRENT] = command[k]
            inputs[BRANCH_INPUTS * k + EXTENSION] = position
            inputs[BRANCH_INPUTS * k + EXTENSION_RATE] = moment[i] @ data.qvel
            block[size + k] = position
            if k in slots:
                j, slot = slots[k]
                block[size + k] = x[top + 2 * j]
                block[slot] = x[top + 2 * j + 1]
                block[slot + 1] = position
        circuit_block_rhs(block, inputs, p, rates)
        force = np.zeros(nv)
        d_rotors = np.empty(2 * len(folded))
        for k, i in enumerate(ids):
            rate = inputs[BRANCH_INPUTS * k + EXTENSION_RATE]
            if k in slots:
                j, slot = slots[k]
                torque = circuit_shaft_torque(
                    block[size + k], block[slot], block[slot + 1], rate, p, param_base(k)
                )
                d_rotors[2 * j], d_rotors[2 * j + 1] = rates[size + k], rates[slot]
            else:
                torque = rod_force(block, inputs, p, k)
            force += moment[i] * torque
        acc = np.zeros((1, nv))
        mujoco.mj_solveM(model, data, acc, (force + data.qfrc_passive - data.qfrc_bias)[None, :])
        return np.concatenate([data.qvel.copy(), acc[0], rates[:size], d_rotors])

    x0 = np.concatenate([data.qpos.copy(), data.qvel.copy(), y0, rotors0])
    atol = np.concatenate(
        [np.full(nq + nv, 1e-10), _atol(y0, p)[:size], np.full(len(rotors0), 1e-10)]
    )
    times = np.linspace(0.0, duration_s, samples)
    # A folded rotor's stiff row dwarfs what some columns change: SciPy's finite-difference
    # Jacobian then grows those columns' step factors until they overflow (a warning from
    # its step adaptation, not the solution, which converges as the step shrinks).
    with np.errstate(over="ignore"):
        solution = solve_ivp(
            f, (0.0, duration_s), x0, method="BDF", t_eval=times, rtol=rtol, atol=atol
        )
    if not solution.success:
        raise DivergenceError(f"the machine reference failed: {solution.message}", solution.t[-1])
    x = solution.y.T
    return MachineTrace(solution.t, x[:, :nq], x[:, nq : nq + nv], x[:, nq + nv : top], x[:, top:])
