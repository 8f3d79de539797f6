"""Index layout of a hydraulic circuit's state, inputs and packed parameters.

A circuit is one supply (:class:`~hydromj.circuit_params.SupplyParams`) and any number of
*branches*, each a 4-way spool valve driving a double-acting cylinder. Flat float64 arrays,
as the elbow's :mod:`~hydromj.hydraulics.layout`, so SciPy, the callbacks and numba all run
the same right-hand side.

- state: the supply pressure, then each branch's four states; inside the implicit block
  (:mod:`.circuit_block`) each cylinder's extension follows, moving at its step-start rate;
  then, for each *folded* vane (its rotor and shaft in the block, :mod:`.circuit_rotor`), the
  rotor's rate and the link's position: a folded branch's extension slot is its rotor's;
- inputs: each branch's valve current [A], cylinder extension [m] and its rate [m/s] (a
  folded vane's: its link's);
- parameters: the supply's block, then each branch's block.

A folded vane's MuJoCo activation is its four states and then its rotor's position and rate
(:data:`FOLDED_BRANCH_STATES`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from hydromj.circuit_params import CylinderParams, SpoolValveParams, SupplyParams, VaneParams
from hydromj.hydraulics.jit import jitable
from hydromj.params import RotorParams

# State.
SUPPLY_PRESSURE = 0  # P_s, the supply node (pump outlet, line, accumulator) [Pa]
BRANCH_STATES = 4
SPOOL_POSITION = 0  # per branch: spool position, share of its full stroke [1]
SPOOL_VELOCITY = 1  # [1/s]
CAP_PRESSURE = 2  # cylinder chamber 1, cap side [Pa]
ROD_PRESSURE = 3  # chamber 2, rod side [Pa]
BRANCH_STATE_NAMES = ("spool_position", "spool_velocity_1_s", "cap_pressure_pa", "rod_pressure_pa")
ROTOR_POSITION = 4  # a folded vane's activation: its rotor's angle from the travel's end [rad]
ROTOR_RATE = 5  # [rad/s]
FOLDED_BRANCH_STATES = 6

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
) = range(22)
N_BRANCH_PARAMS = 22


@jitable
def branch_count(p: np.ndarray) -> int:
    """How many branches the packed circuit ``p`` has."""
    return int(p[S_BRANCHES])


@jitable
def state_base(branch: int) -> int:
    """Where branch ``branch``'s states start in the circuit's state."""
    return 1 + BRANCH_STATES * branch


@jitable
def param_base(branch: int) -> int:
    """Where branch ``branch``'s parameters start in the packed vector."""
    return N_SUPPLY_PARAMS + N_BRANCH_PARAMS * branch


@jitable
def input_base(branch: int) -> int:
    """Where branch ``branch``'s inputs start."""
    return BRANCH_INPUTS * branch


@jitable
def circuit_size(branches: int) -> int:
    """The number of states of a circuit of ``branches`` branches."""
    return 1 + BRANCH_STATES * branches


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
    return circuit_size(n) + n + 2 * before


@jitable
def block_size(p: np.ndarray) -> int:
    """The number of states of its implicit block: the circuit's, each extension, and each
    folded branch's rotor rate and link position."""
    n = branch_count(p)
    return circuit_size(n) + n + 2 * folded_count(p)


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
    branches: Sequence[tuple[SpoolValveParams, CylinderParams | VaneParams]],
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
    for (valve, actuator), rotor in zip(branches, rotors, strict=True):
        block = [0.0] * N_BRANCH_PARAMS
        block[B_FLOW_GAIN] = valve.flow_gain
        block[B_LAP] = valve.lap_fraction
        block[B_LAND_LEAK] = valve.land_leakage_m3_s_pa
        block[B_VALVE_WN] = valve.natural_frequency_rad_s
        block[B_VALVE_ZETA] = valve.damping_ratio
        block[B_RATED_CURRENT] = valve.rated_current_a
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


@jitable
def block_scale(p: np.ndarray) -> np.ndarray:
    """Typical magnitude of each state of the circuit's block [its unit], for scaled Newton
    solves: the supply pressure for pressures, the full stroke and one in 10 ms for spools,
    each cylinder's stroke for its extension, a folded rotor's travel in one second for its
    rate (a vane turns its travel in seconds) and its travel for its link's position."""
    n = branch_count(p)
    scale = np.full(block_size(p), p[S_SUPPLY])
    for k in range(n):
        base = state_base(k)
        stroke = p[param_base(k) + B_STROKE]
        scale[base + SPOOL_POSITION] = 1.0
        scale[base + SPOOL_VELOCITY] = 100.0
        scale[circuit_size(n) + k] = stroke
        if is_folded(p, k):
            slot = rotor_slot(p, k)
            scale[slot] = stroke
            scale[slot + 1] = stroke
    return scale
