"""What a hydraulic circuit carries inside MuJoCo's structs: every member (the supply's
actuator and each cylinder's) has a parameter block in the last
:data:`~hydromj.bridge.blocks.USER_WIDTH` columns of its ``actuator_user`` row, tagged
:data:`CIRCUIT_TAG` and checksummed as the elbow's (:mod:`.blocks`):

- the member's role (supply or branch), its branch index, its activation and control
  addresses, the circuit's *leader* (the member of the highest actuator id: MuJoCo clears
  each actuator's ``act_dot`` just before calling its ``act_dyn``, so the last one called
  integrates the whole circuit and writes every member's rate), the mode and sub-step;
- every member's actuator id (the supply's first), so the leader finds the others' rows;
- the member's packed parameters: the supply's block, or its branch's
  (:mod:`hydromj.hydraulics.circuit_layout`).

The leader gathers the circuit's parameter vector from the rows at each step; any copy of
the model carries them (batches and rollouts as for the elbow).
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from hydromj.bridge import blocks
from hydromj.circuit_params import (
    CylinderParams,
    JetPipeValveParams,
    SpoolValveParams,
    SupplyParams,
    VaneParams,
)
from hydromj.hydraulics.circuit_layout import (
    B_ROTOR_INERTIA,
    B_VALVE_KIND,
    BRANCH_STATES,
    JET_BRANCH_STATES,
    JET_CAP,
    N_BRANCH_PARAMS,
    N_SUPPLY_PARAMS,
    ROTOR_STATES,
    SPOOL_CAP_PRESSURE,
    VALVE_JET_PIPE,
    pack_circuit,
    param_base,
    valve_cap_offset,
    valve_states,
)
from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import PORT1_PRESSURE, PORT2_PRESSURE
from hydromj.hydraulics.steady_state import held_vane_state
from hydromj.params import RotorParams

(
    C_TAG,
    C_CHECK,
    C_ROLE,
    C_INDEX,
    C_LEADER,
    C_MODE,
    C_SUBSTEP,
    C_USERDATA_ADR,
    C_COUNT,
    C_ACT_ADR,
    C_CTRL_ADR,
) = range(11)
C_MEMBERS = 11
MAX_BRANCHES = 8
"""The most actuators one circuit (one supply) may feed."""
C_PARAMS = C_MEMBERS + 1 + MAX_BRANCHES
C_END = C_PARAMS + max(N_SUPPLY_PARAMS, N_BRANCH_PARAMS)
assert C_END <= blocks.USER_WIDTH

CIRCUIT_TAG = -4.450147717014403e-103
"""Marks a circuit member's block (a value no user writes by chance, as :data:`blocks.TAG`)."""
ROLE_SUPPLY = 0.0
ROLE_BRANCH = 1.0
SUPPLY_STATES = 1
"""The supply actuator's activation: the supply pressure [Pa]."""


@jitable
def circuit_check(row: np.ndarray) -> float:
    """The checksum of a member block's integer columns and member list (exact in a double);
    the native callbacks compile this very function."""
    total = 12345.0 + 31.0 * row[C_MODE] + 7.0 * row[C_ROLE]
    total += 7919.0 * row[C_INDEX] + 104729.0 * row[C_LEADER] + 1299709.0 * row[C_USERDATA_ADR]
    total += 15485863.0 * row[C_COUNT] + 179424673.0 * row[C_ACT_ADR] + 13.0 * row[C_CTRL_ADR]
    for k in range(MAX_BRANCHES + 1):
        total += (k + 3.0) * 101.0 * row[C_MEMBERS + k]
    return total


@dataclasses.dataclass(frozen=True)
class CircuitMember:
    """Where one member actuator sits in the compiled model."""

    actuator_id: int
    name: str
    act_adr: int
    ctrl_adr: int  # its one control (MuJoCo's actuator_ctrladr); the supply's is unused


@dataclasses.dataclass(frozen=True)
class Branch:
    """One actuator of a circuit: its place, valve and cylinder or vane, and a folded vane's
    rotor and shaft (:mod:`hydromj.hydraulics.circuit_rotor`; None: the vane turns its hinge
    directly)."""

    member: CircuitMember
    valve: SpoolValveParams | JetPipeValveParams
    actuator: CylinderParams | VaneParams  # a cylinder (linear units) or a vane (angular)
    rotor: RotorParams | None = None

    @property
    def hydraulic_states(self) -> int:
        """Its valve's and chambers' states: a spool valve's four, a jet pipe's nine."""
        return valve_states(self.valve.kind)

    @property
    def cap_offset(self) -> int:
        """Where its cap-side pressure sits in its activation (its rod side's next)."""
        return valve_cap_offset(self.valve.kind)

    @property
    def rotor_offset(self) -> int:
        """Where a folded vane's rotor position sits in its activation (its rate next)."""
        return self.hydraulic_states

    @property
    def states(self) -> int:
        """Its activation's size in MuJoCo."""
        return self.hydraulic_states + (0 if self.rotor is None else ROTOR_STATES)


@dataclasses.dataclass(frozen=True)
class CircuitSpec:
    """A model's circuit: its supply actuator and parameters, and its cylinders in order."""

    supply_member: CircuitMember
    supply: SupplyParams
    branches: tuple[Branch, ...]

    @property
    def members(self) -> tuple[CircuitMember, ...]:
        """The supply's member, then each branch's."""
        return (self.supply_member, *(b.member for b in self.branches))

    @property
    def leader(self) -> int:
        """The actuator id of the member MuJoCo calls last: it integrates the circuit."""
        return max(m.actuator_id for m in self.members)

    def packed(self) -> np.ndarray:
        """The circuit's packed parameter vector (:func:`pack_circuit`)."""
        return pack_circuit(
            self.supply,
            [(b.valve, b.actuator) for b in self.branches],
            [b.rotor for b in self.branches],
        )

    def initial_activation(
        self, positions: np.ndarray, chamber_pa: float | None = None
    ) -> dict[int, np.ndarray]:
        """Each member's activation at rest [act_adr -> states]: the supply at its pressure,
        every spool (or jet) centred, both chambers (and a jet pipe's ports) at
        ``chamber_pa``; by default where a centred valve holds them: a spool valve's
        mid-way between supply and tank (its lands' leakage balanced), a jet pipe's at its
        null point (its receivers' and chambers' pressures with the jet centred and the
        actuator still, :func:`~hydromj.hydraulics.steady_state.held_vane_state`, as the
        elbow starts); a folded vane's rotor at rest where its link is, ``positions`` (each
        branch's, along its travel [m or rad])."""
        s = self.supply
        level = 0.5 * (s.supply_pressure_pa + s.return_pressure_pa)
        level = level if chamber_pa is None else chamber_pa
        states = {self.supply_member.act_adr: np.array([s.supply_pressure_pa])}
        for b, x in zip(self.branches, positions, strict=True):
            own = np.zeros(b.states)
            own[b.cap_offset : b.cap_offset + 2] = level
            if b.valve.kind == "jet_pipe" and chamber_pa is None:
                vane = b.actuator if b.actuator.kind == "vane" else None
                null = held_vane_state(b.valve.hydraulic_params(s, vane), 0.0)
                own[:JET_BRANCH_STATES] = null
            elif b.valve.kind == "jet_pipe":  # its ports too
                own[PORT1_PRESSURE] = own[PORT2_PRESSURE] = level
            if b.rotor is not None:
                own[b.rotor_offset] = float(x)
            states[b.member.act_adr] = own
        return states


def without_play(spec: CircuitSpec) -> CircuitSpec:
    """``spec`` with every jet pipe's torque-motor play at 0 (a relay with no linear twin:
    what a design rule linearises, as the elbow's takes it out)."""
    branches = tuple(
        dataclasses.replace(b, valve=dataclasses.replace(b.valve, hysteresis_half_width_a=0.0))
        if b.valve.kind == "jet_pipe"
        else b
        for b in spec.branches
    )
    return dataclasses.replace(spec, branches=branches)


def write_circuit(model: mujoco.MjModel, spec: CircuitSpec, mode: float, substep_s: float):
    """Fill every member's block of ``spec`` in ``model``."""
    if len(spec.branches) > MAX_BRANCHES:
        raise ValueError(f"a circuit feeds at most {MAX_BRANCHES} cylinders")
    packed = spec.packed()
    members = [float(m.actuator_id) for m in spec.members]
    members += [-1.0] * (MAX_BRANCHES + 1 - len(members))
    for index, member in enumerate(spec.members):
        row = blocks.parameter_block(model, member.actuator_id)
        row[:] = 0.0
        supply = index == 0
        row[C_ROLE] = ROLE_SUPPLY if supply else ROLE_BRANCH
        row[C_INDEX] = -1.0 if supply else float(index - 1)
        row[C_LEADER] = spec.leader
        row[C_MODE] = mode
        row[C_SUBSTEP] = substep_s
        row[C_USERDATA_ADR] = blocks.userdata_adr(model)
        row[C_COUNT] = len(spec.branches)
        row[C_ACT_ADR] = member.act_adr
        row[C_CTRL_ADR] = member.ctrl_adr
        row[C_MEMBERS : C_MEMBERS + MAX_BRANCHES + 1] = members
        if supply:
            row[C_PARAMS : C_PARAMS + N_SUPPLY_PARAMS] = packed[:N_SUPPLY_PARAMS]
        else:
            start = param_base(index - 1)
            row[C_PARAMS : C_PARAMS + N_BRANCH_PARAMS] = packed[start : start + N_BRANCH_PARAMS]
        row[C_CHECK] = circuit_check(row)
        row[C_TAG] = CIRCUIT_TAG


def clear_circuit(model: mujoco.MjModel, spec: CircuitSpec) -> None:
    """Mark every member's block unserved: stepped anyway, they answer NaN."""
    for member in spec.members:
        blocks.clear_block(model, member.actuator_id)


@jitable
def member_is_jet_pipe(row: np.ndarray) -> bool:
    """Whether a branch member's valve is a jet pipe."""
    return row[C_PARAMS + B_VALVE_KIND] == VALVE_JET_PIPE


@jitable
def member_states(row: np.ndarray) -> int:
    """A branch member's valve and chamber states (its folded rotor's follow)."""
    return JET_BRANCH_STATES if member_is_jet_pipe(row) else BRANCH_STATES


@jitable
def member_cap_offset(row: np.ndarray) -> int:
    """Where a branch member's cap-side pressure sits in its activation (its rod's next)."""
    return JET_CAP if member_is_jet_pipe(row) else SPOOL_CAP_PRESSURE


@jitable
def member_size(row: np.ndarray) -> int:
    """A member's activation size by its role, and a branch's by its valve and whether it is
    folded."""
    if row[C_ROLE] == ROLE_SUPPLY:
        return SUPPLY_STATES
    return member_states(row) + (ROTOR_STATES if row[C_PARAMS + B_ROTOR_INERTIA] > 0.0 else 0)
