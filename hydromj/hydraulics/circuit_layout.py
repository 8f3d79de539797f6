"""Index layout of a hydraulic circuit's state, inputs and packed parameters.

A circuit is one supply (:class:`~hydromj.circuit_params.SupplyParams`) and any number of
*branches*, each a valve (a 4-way spool valve, or the elbow's jet-pipe servovalve with its
torque motor, ports and lines) driving a double-acting cylinder or a vane. Flat float64 arrays,
as the elbow's :mod:`~hydromj.hydraulics.layout`, so SciPy, the callbacks and numba all run
the same right-hand side.

- state: the supply pressure, then each branch's states: a spool branch's four (spool
  position and rate, cap and rod pressures), a jet-pipe branch's nine (the elbow's
  :mod:`.layout`: torque motor, tip, ports, lines, then the cap and rod sides as its two
  chambers); inside the implicit block
  (:mod:`.circuit_block`) each cylinder's extension follows, moving at its step-start rate;
  then, for each *folded* vane (its rotor and shaft in the block, :mod:`.circuit_rotor`), the
  rotor's rate and the link's position: a folded branch's extension slot is its rotor's;
- inputs: each branch's valve current [A], cylinder extension [m] and its rate [m/s] (a
  folded vane's: its link's);
- parameters: the supply's block, then each branch's block.

A folded vane's MuJoCo activation is its branch's states and then its rotor's position and
rate (:func:`activation_size`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hydromj.circuit_params import (
    CylinderParams,
    JetPipeValveParams,
    SpoolValveParams,
    SupplyParams,
    VaneParams,
)
from hydromj.hydraulics import layout
from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import CHAMBER1_PRESSURE, N_PARAMS, N_STATES
from hydromj.params import RotorParams

# State.
SUPPLY_PRESSURE = 0  # P_s, the supply node (pump outlet, line, accumulator) [Pa]
BRANCH_STATES = 4
"""A spool branch's states."""
SPOOL_POSITION = 0  # per spool branch: spool position, share of its full stroke [1]
SPOOL_VELOCITY = 1  # [1/s]
SPOOL_CAP_PRESSURE = 2  # cylinder chamber 1, cap side [Pa]
SPOOL_ROD_PRESSURE = 3  # chamber 2, rod side [Pa]
SPOOL_ROTOR_POSITION = 4  # a folded vane's activation on a spool valve: its rotor [rad]
SPOOL_ROTOR_RATE = 5  # [rad/s]
BRANCH_STATE_NAMES = ("spool_position", "spool_velocity_1_s", "cap_pressure_pa", "rod_pressure_pa")
JET_BRANCH_STATES = N_STATES
"""A jet-pipe branch's states: the elbow's nine (:data:`~.layout.STATE_NAMES`), its two
chambers the actuator's cap and rod sides."""
JET_CAP = CHAMBER1_PRESSURE
ROTOR_STATES = 2
"""A folded vane's activation after its branch's states: its rotor's angle from the
travel's end [rad] and rate [rad/s]."""

# Inputs, per branch.
BRANCH_INPUTS = 3
VALVE_CURRENT = 0  # [A]
EXTENSION = 1  # the cylinder's extension x, 0 retracted [m]
EXTENSION_RATE = 2  # [m/s]

# The supply's parameters.
CIRCUIT_KIND = -1.0
"""The first packed parameter of a circuit. The elbow's vector starts with its (positive)
supply pressure (:mod:`.layout`), so the integrator tells the two apart by its sign."""
(
    S_KIND,  # CIRCUIT_KIND
    S_IDEAL,  # 1: the supply pressure is held
    S_SUPPLY,  # [Pa]
    S_RETURN,  # tank [Pa]
    S_BULK,  # [Pa]
    S_AIR,  # [1]
    S_PLAM,  # [Pa]
    S_PUMP_FLOW,  # [m^3/s]
    S_PUMP_LEAK,  # [m^3/(s·Pa)]
    S_COMPENSATOR,  # [Pa]; 0: fixed displacement
    S_COMPENSATOR_BAND,  # [Pa]
    S_RELIEF_CRACK,  # [Pa]
    S_RELIEF_GAIN,  # [m^3/(s·Pa)]
    S_ACC_VOLUME,  # [m^3]; 0: no accumulator
    S_ACC_PRECHARGE,  # [Pa]
    S_ACC_EXPONENT,  # [1]
    S_LINE_VOLUME,  # [m^3]
    S_BRANCHES,  # how many branches
) = range(18)
N_SUPPLY_PARAMS = 18

# A branch's parameters (offsets from its block's start).
(
    B_FLOW_GAIN,  # K [m^3/(s·Pa^0.5)]
    B_LAP,  # [1]
    B_LAND_LEAK,  # G [m^3/(s·Pa)]
    B_VALVE_WN,  # [rad/s]
    B_VALVE_ZETA,  # [1]
    B_RATED_CURRENT,  # [A]
    B_CAP_AREA,  # A1 [m^2]
    B_ROD_AREA,  # A2 [m^2]
    B_STROKE,  # [m]
    B_CAP_DEAD,  # [m^3]
    B_ROD_DEAD,  # [m^3]
    B_PISTON_LEAK,  # [m^3/(s·Pa)]
    B_COULOMB,  # [N]
    B_VISCOUS,  # [N·s/m]
    B_FRICTION_VELOCITY,  # [m/s]
    B_STOP_STIFFNESS,  # [N/m]
    B_STOP_DAMPING,  # [N·s/m]
    B_RETRACTED_LENGTH,  # the transmission's length at full retraction [m]
    B_ROTOR_INERTIA,  # a folded vane's rotor [kg·m^2]; 0: not folded
    B_ROTOR_DAMPING,  # the rotor's own drag [N·m·s/rad]
    B_SHAFT_STIFFNESS,  # K_s [N·m/rad]
    B_SHAFT_DAMPING,  # c_s [N·m·s/rad]
    B_VALVE_KIND,  # VALVE_SPOOL or VALVE_JET_PIPE
    B_STATE_BASE,  # where its states start in the circuit's state (pack_circuit counts)
    B_CAP_INDEX,  # where its cap-side pressure sits there (its rod side's next)
) = range(25)
B_JET = 25
"""A jet-pipe branch's valve and lines, packed as the elbow's (:mod:`.layout`'s ``P_*``)."""
N_BRANCH_PARAMS = B_JET + N_PARAMS
VALVE_SPOOL = 0.0
VALVE_JET_PIPE = 1.0


def valve_states(valve_kind: str) -> int:
    """How many states a branch of a valve of ``valve_kind`` (``"spool"`` or
    ``"jet_pipe"``) has."""
    return JET_BRANCH_STATES if valve_kind == "jet_pipe" else BRANCH_STATES


def valve_cap_offset(valve_kind: str) -> int:
    """Where a branch of a valve of ``valve_kind`` holds its cap-side pressure among its
    states (its rod side's next)."""
    return JET_CAP if valve_kind == "jet_pipe" else SPOOL_CAP_PRESSURE


@jitable
def branch_count(p: np.ndarray) -> int:
    """How many branches the packed circuit ``p`` has."""
    return int(p[S_BRANCHES])


@jitable
def is_jet_pipe(p: np.ndarray, branch: int) -> bool:
    """Whether branch ``branch``'s valve is a jet pipe (else a spool valve)."""
    return p[param_base(branch) + B_VALVE_KIND] == VALVE_JET_PIPE


@jitable
def branch_states(p: np.ndarray, branch: int) -> int:
    """How many states branch ``branch`` has: :data:`BRANCH_STATES` or
    :data:`JET_BRANCH_STATES`."""
    return JET_BRANCH_STATES if is_jet_pipe(p, branch) else BRANCH_STATES


@jitable
def cap_offset(p: np.ndarray, branch: int) -> int:
    """Where branch ``branch``'s cap-side pressure sits among its states (its rod side's
    next)."""
    return JET_CAP if is_jet_pipe(p, branch) else SPOOL_CAP_PRESSURE


@jitable
def activation_size(p: np.ndarray, branch: int) -> int:
    """Branch ``branch``'s MuJoCo activation: its states and, folded, its rotor's two."""
    return branch_states(p, branch) + (ROTOR_STATES if is_folded(p, branch) else 0)


@jitable
def state_base(p: np.ndarray, branch: int) -> int:
    """Where branch ``branch``'s states start in the circuit's state (counted once, by
    :func:`pack_circuit`)."""
    return int(p[param_base(branch) + B_STATE_BASE])


@jitable
def cap_index(p: np.ndarray, branch: int) -> int:
    """Where branch ``branch``'s cap-side pressure sits in the circuit's state (its rod
    side's next)."""
    return int(p[param_base(branch) + B_CAP_INDEX])


@jitable
def jet_params(p: np.ndarray, branch: int) -> np.ndarray:
    """A jet-pipe branch's valve and lines, as the elbow's packed parameters (a view)."""
    start = param_base(branch) + B_JET
    return p[start : start + N_PARAMS]


@jitable
def param_base(branch: int) -> int:
    """Where branch ``branch``'s parameters start in the packed vector."""
    return N_SUPPLY_PARAMS + N_BRANCH_PARAMS * branch


@jitable
def input_base(branch: int) -> int:
    """Where branch ``branch``'s inputs start."""
    return BRANCH_INPUTS * branch


@jitable
def circuit_size(p: np.ndarray) -> int:
    """The number of states of the packed circuit ``p``."""
    last = branch_count(p) - 1
    return 1 if last < 0 else state_base(p, last) + branch_states(p, last)


@jitable
def is_folded(p: np.ndarray, branch: int) -> bool:
    """Whether branch ``branch`` carries its rotor and shaft in the block."""
    return p[param_base(branch) + B_ROTOR_INERTIA] > 0.0


@jitable
def folded_count(p: np.ndarray) -> int:
    """How many of the packed circuit's branches are folded."""
    count = 0
    for k in range(branch_count(p)):
        if is_folded(p, k):
            count += 1
    return count


@jitable
def rotor_slot(p: np.ndarray, branch: int) -> int:
    """Where a folded branch's rotor rate sits in the block (its link's position next)."""
    n = branch_count(p)
    before = 0
    for k in range(branch):
        if is_folded(p, k):
            before += 1
    return circuit_size(p) + n + 2 * before


@jitable
def block_size(p: np.ndarray) -> int:
    """The number of states of its implicit block: the circuit's, each extension, and each
    folded branch's rotor rate and link position."""
    n = branch_count(p)
    return circuit_size(p) + n + 2 * folded_count(p)


_BRANCH_KEYS = {
    "cap_area": B_CAP_AREA,
    "rod_area": B_ROD_AREA,
    "stroke": B_STROKE,
    "cap_dead": B_CAP_DEAD,
    "rod_dead": B_ROD_DEAD,
    "piston_leak": B_PISTON_LEAK,
    "coulomb": B_COULOMB,
    "viscous": B_VISCOUS,
    "friction_velocity": B_FRICTION_VELOCITY,
    "stop_stiffness": B_STOP_STIFFNESS,
    "stop_damping": B_STOP_DAMPING,
    "retracted_length": B_RETRACTED_LENGTH,
}
"""What each actuator kind's ``branch_values()`` fills in a branch's block."""


def pack_circuit(
    supply: SupplyParams,
    branches: Sequence[tuple[SpoolValveParams | JetPipeValveParams, CylinderParams | VaneParams]],
    rotors: Sequence[RotorParams | None] | None = None,
) -> np.ndarray:
    """Flat float64 parameter vector of a circuit (see the ``S_*`` and ``B_*`` indices): the
    supply, then each branch's valve and actuator (a cylinder, or a vane: the same block in
    angular units) and, for a folded vane, its rotor and shaft (``rotors``, one per branch,
    None where not folded)."""
    rotors = list(rotors) if rotors is not None else [None] * len(branches)
    if len(rotors) != len(branches):
        raise ValueError(f"{len(branches)} branches need {len(branches)} rotors (or None)")
    head = [0.0] * N_SUPPLY_PARAMS
    head[S_KIND] = CIRCUIT_KIND
    head[S_IDEAL] = 1.0 if supply.ideal else 0.0
    head[S_SUPPLY] = supply.supply_pressure_pa
    head[S_RETURN] = supply.return_pressure_pa
    head[S_BULK] = supply.bulk_modulus_pa
    head[S_AIR] = supply.entrained_air_fraction
    head[S_PLAM] = supply.laminar_transition_pa
    head[S_PUMP_FLOW] = supply.pump_flow_m3_s
    head[S_PUMP_LEAK] = supply.pump_leakage_m3_s_pa
    head[S_COMPENSATOR] = supply.compensator_pressure_pa or 0.0
    head[S_COMPENSATOR_BAND] = supply.compensator_band_pa
    head[S_RELIEF_CRACK] = supply.relief_cracking_pressure_pa
    head[S_RELIEF_GAIN] = supply.relief_gain_m3_s_pa
    head[S_ACC_VOLUME] = supply.accumulator_volume_m3
    head[S_ACC_PRECHARGE] = supply.accumulator_precharge_pa
    head[S_ACC_EXPONENT] = supply.polytropic_exponent
    head[S_LINE_VOLUME] = supply.line_volume_m3
    head[S_BRANCHES] = float(len(branches))
    values = head
    base = 1
    for (valve, actuator), rotor in zip(branches, rotors, strict=True):
        block = [0.0] * N_BRANCH_PARAMS
        block[B_STATE_BASE] = float(base)
        block[B_CAP_INDEX] = float(base + valve_cap_offset(valve.kind))
        base += valve_states(valve.kind)
        block[B_RATED_CURRENT] = valve.rated_current_a
        if valve.kind == "jet_pipe":
            block[B_VALVE_KIND] = VALVE_JET_PIPE
            block[B_VALVE_WN] = valve.valve_natural_frequency_rad_s
            block[B_VALVE_ZETA] = valve.valve_damping_ratio
            block[B_JET : B_JET + N_PARAMS] = jet_pipe_vector(valve, supply)
        else:
            block[B_FLOW_GAIN] = valve.flow_gain
            block[B_LAP] = valve.lap_fraction
            block[B_LAND_LEAK] = valve.land_leakage_m3_s_pa
            block[B_VALVE_WN] = valve.natural_frequency_rad_s
            block[B_VALVE_ZETA] = valve.damping_ratio
        own = actuator.branch_values()
        for key, index in _BRANCH_KEYS.items():
            block[index] = own[key]
        if rotor is not None:
            if actuator.kind != "vane":
                raise ValueError("only a vane folds a rotor into the block")
            block[B_ROTOR_INERTIA] = rotor.inertia_kg_m2
            block[B_ROTOR_DAMPING] = rotor.damping_nm_s_rad
            block[B_SHAFT_STIFFNESS] = rotor.shaft_stiffness_nm_rad
            block[B_SHAFT_DAMPING] = rotor.shaft_damping_nm_s_rad
        values += block
    return np.array(values, dtype=np.float64)


def jet_pipe_vector(valve: JetPipeValveParams, supply: SupplyParams) -> list[float]:
    """A jet-pipe valve's packed parameters in the elbow's layout (:mod:`.layout`), the oil
    (density, bulk modulus, air), tank and supply setting the circuit's; the chambers'
    entries unused (zero): the branch's actuator holds its own."""
    values = [0.0] * N_PARAMS
    values[layout.P_SUPPLY] = supply.supply_pressure_pa
    values[layout.P_RETURN] = supply.return_pressure_pa
    values[layout.P_BULK] = supply.bulk_modulus_pa
    values[layout.P_AIR] = supply.entrained_air_fraction
    values[layout.P_PLAM] = supply.laminar_transition_pa
    values[layout.P_RHO] = supply.oil_density_kg_m3
    values[layout.P_CD] = valve.discharge_coefficient
    values[layout.P_IRATED] = valve.rated_current_a
    values[layout.P_HYST] = valve.hysteresis_half_width_a
    values[layout.P_LAG] = valve.torque_motor_lag_s
    values[layout.P_WN] = valve.valve_natural_frequency_rad_s
    values[layout.P_ZETA] = valve.valve_damping_ratio
    values[layout.P_TIPGAIN] = valve.tip_gain_m_per_a
    values[layout.P_FLOWFORCE] = valve.flow_force_m_per_pa
    values[layout.P_RADIUS] = valve.jet_radius_m
    values[layout.P_OFFSET] = valve.receiver_offset_m
    values[layout.P_SPILL] = valve.spill_ratio
    values[layout.P_CLEAR] = valve.clearance_area_m2
    values[layout.P_VPORT] = valve.port_volume_m3
    values[layout.P_LINE_R] = valve.line_resistance_pa_s_m3()
    values[layout.P_LINE_I] = valve.line_inertance_kg_m4(supply)
    return values


@jitable
def block_scale(p: np.ndarray) -> np.ndarray:
    """Typical magnitude of each state of the circuit's block [its unit], for scaled Newton
    solves: the supply pressure for pressures, the full stroke and one in 10 ms for spools,
    a jet pipe's as the elbow's (:func:`~.layout.state_scale`: its rated current, its jet's
    radius and that at its natural frequency, a line's flow the actuator's area over its
    stroke in 0.1 s), each cylinder's stroke for its extension, a folded rotor's travel in
    one second for its rate (a vane turns its travel in seconds) and its travel for its
    link's position."""
    n = branch_count(p)
    scale = np.full(block_size(p), p[S_SUPPLY])
    circuit = circuit_size(p)
    for k in range(n):
        base = state_base(p, k)
        pb = param_base(k)
        stroke = p[pb + B_STROKE]
        if is_jet_pipe(p, k):
            jet = jet_params(p, k)
            scale[base + layout.MOTOR_CURRENT] = jet[layout.P_IRATED]
            scale[base + layout.TIP_POSITION] = jet[layout.P_RADIUS]
            scale[base + layout.TIP_VELOCITY] = jet[layout.P_RADIUS] * jet[layout.P_WN]
            flow = p[pb + B_CAP_AREA] * stroke * 10.0
            scale[base + layout.LINE1_FLOW] = flow
            scale[base + layout.LINE2_FLOW] = flow
        else:
            scale[base + SPOOL_POSITION] = 1.0
            scale[base + SPOOL_VELOCITY] = 100.0
        scale[circuit + k] = stroke
        if is_folded(p, k):
            slot = rotor_slot(p, k)
            scale[slot] = stroke
            scale[slot + 1] = stroke
    return scale
