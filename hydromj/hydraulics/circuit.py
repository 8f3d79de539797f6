"""A hydraulic circuit's right-hand side: one supply shared by branches of a valve (a spool
valve, :mod:`.spool_valve`, or the elbow's jet pipe with its lines, :mod:`.truth_model`) and
a cylinder or vane (:mod:`.cylinder`, :mod:`.supply`; layout in :mod:`.circuit_layout`).
Every valve draws from the same supply pressure, so two cylinders moving at once see it sag.
Each cylinder's extension and its rate are inputs (the mechanics belong to MuJoCo, or to a
reference's masses); the chambers follow
``(V / beta_e) dP/dt = net inflow - A dx/dt``, the supply ``C(P_s) dP_s/dt = Q_pump - Q_relief
- sum of what the valves draw`` (held when ideal).

:func:`circuit_powers` splits the power the supply delivers (pressures above tank) into what
the valves (a jet pipe's lines' drag included), the piston seals, the relief valve and the
pump's own leakage turn into heat, the work on the rods and what the oil, the gas and a jet
pipe's lines store: they sum exactly, term by term, to the
pump's power.
"""

from __future__ import annotations

import numpy as np

from hydromj.hydraulics.circuit_layout import (
    B_CAP_AREA,
    B_CAP_DEAD,
    B_COULOMB,
    B_FLOW_GAIN,
    B_FRICTION_VELOCITY,
    B_LAND_LEAK,
    B_LAP,
    B_PISTON_LEAK,
    B_RATED_CURRENT,
    B_ROD_AREA,
    B_ROD_DEAD,
    B_STOP_DAMPING,
    B_STOP_STIFFNESS,
    B_STROKE,
    B_VALVE_WN,
    B_VALVE_ZETA,
    B_VISCOUS,
    EXTENSION,
    EXTENSION_RATE,
    S_AIR,
    S_BULK,
    S_IDEAL,
    S_PLAM,
    S_RETURN,
    S_SUPPLY,
    SPOOL_POSITION,
    SPOOL_VELOCITY,
    SUPPLY_PRESSURE,
    VALVE_CURRENT,
    branch_count,
    branch_states,
    cap_index,
    circuit_size,
    input_base,
    is_folded,
    is_jet_pipe,
    jet_params,
    param_base,
    rotor_slot,
    state_base,
)
from hydromj.hydraulics.cylinder import (
    chamber_volumes,
    end_stop_force,
    friction_force,
    pressure_force,
)
from hydromj.hydraulics.fluid import bulk_modulus
from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import (
    LINE1_FLOW,
    LINE2_FLOW,
    P_LINE_I,
    P_LINE_R,
    P_VPORT,
    PORT1_PRESSURE,
    PORT2_PRESSURE,
)
from hydromj.hydraulics.spool_valve import spool_acceleration, valve_flows
from hydromj.hydraulics.supply import (
    displacement_flow,
    pump_flow,
    pump_leakage,
    relief_flow,
    supply_capacitance,
)
from hydromj.hydraulics.truth_model import orifice_flows, valve_line_rhs

# Terms of circuit_powers [W].
POWER_PUMP = 0  # (P_s - P_R) times the pump's displaced flow: what the supply delivers
POWER_RELIEF = 1  # heat in the relief valve
POWER_VALVES = 2  # heat in the valves' lands (orifices and leakage)
POWER_PISTONS = 3  # heat in the piston seals' leakage
POWER_WORK = 4  # the pressures' work on the rods, above tank pressure
POWER_STORED = 5  # what the oil and the accumulator's gas store
POWER_PUMP_LEAK = 6  # heat in the pump's own leakage back to tank
N_POWERS = 7
POWER_NAMES = (
    "pump_w",
    "relief_w",
    "valves_w",
    "pistons_w",
    "work_w",
    "stored_w",
    "pump_leak_w",
)


@jitable
def supply_pressure(y: np.ndarray, p: np.ndarray) -> float:
    """The pressure every valve draws from [Pa]: an ideal supply's setting (whatever its
    state holds: a reset activation of zeros cannot turn it off), else the state's; both
    read before the choice (:mod:`.jit`: this runs in every branch of every right-hand
    side)."""
    setting, state = p[S_SUPPLY], y[SUPPLY_PRESSURE]
    return setting if p[S_IDEAL] > 0.0 else state


@jitable
def branch_flows(
    y: np.ndarray, p: np.ndarray, branch: int
) -> tuple[float, float, float, float, float]:
    """Spool branch ``branch``'s flows [m^3/s]: its valve's P to A, A to T, P to B, B to T,
    and the leakage across its piston from cap to rod side."""
    cap_i = cap_index(p, branch)
    pb = param_base(branch)
    cap = y[cap_i]
    rod = y[cap_i + 1]
    p_to_a, a_to_t, p_to_b, b_to_t = valve_flows(
        y[state_base(p, branch) + SPOOL_POSITION],
        supply_pressure(y, p),
        p[S_RETURN],
        cap,
        rod,
        p[pb + B_FLOW_GAIN],
        p[pb + B_LAP],
        p[pb + B_LAND_LEAK],
        p[S_PLAM],
    )
    return p_to_a, a_to_t, p_to_b, b_to_t, piston_leak(y, p, branch)


@jitable
def piston_leak(y: np.ndarray, p: np.ndarray, branch: int) -> float:
    """The leakage across branch ``branch``'s piston (or vane), cap to rod side [m^3/s]."""
    cap_i = cap_index(p, branch)
    return p[param_base(branch) + B_PISTON_LEAK] * (y[cap_i] - y[cap_i + 1])


@jitable
def jet_orifice_flows(
    y: np.ndarray, p: np.ndarray, branch: int
) -> tuple[float, float, float, float]:
    """Jet-pipe branch ``branch``'s four orifice flows [m^3/s] at the circuit's supply
    pressure (:func:`~.truth_model.orifice_flows`: supply to port 1, port 1 to return,
    supply to port 2, port 2 to return)."""
    sb = state_base(p, branch)
    return orifice_flows(
        y[sb : sb + branch_states(p, branch)], supply_pressure(y, p), jet_params(p, branch)
    )


@jitable
def branch_inflows(y: np.ndarray, p: np.ndarray, branch: int) -> tuple[float, float, float]:
    """What branch ``branch``'s valve sends into the cap and the rod side [m^3/s] (a jet
    pipe's: its lines'), and what it draws from supply [m^3/s]."""
    if is_jet_pipe(p, branch):
        sb = state_base(p, branch)
        g1, _, g2, _ = jet_orifice_flows(y, p, branch)
        return y[sb + LINE1_FLOW], y[sb + LINE2_FLOW], g1 + g2
    p_to_a, a_to_t, p_to_b, b_to_t, _ = branch_flows(y, p, branch)
    return p_to_a - a_to_t, p_to_b - b_to_t, p_to_a + p_to_b


@jitable
def branch_volumes(u: np.ndarray, p: np.ndarray, branch: int) -> tuple[float, float]:
    """Branch ``branch``'s chamber volumes, cap then rod side [m^3]."""
    pb = param_base(branch)
    return chamber_volumes(
        u[input_base(branch) + EXTENSION],
        p[pb + B_CAP_AREA],
        p[pb + B_ROD_AREA],
        p[pb + B_STROKE],
        p[pb + B_CAP_DEAD],
        p[pb + B_ROD_DEAD],
    )


@jitable
def circuit_rhs(y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Write dy/dt of the circuit's state into ``out`` (units of ``y`` per second)."""
    circuit_rates(y, u, p, out, False)


@jitable
def circuit_rates(
    y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray, in_block: bool
) -> None:
    """:func:`circuit_rhs`; ``in_block``: ``y`` is the implicit block's
    (:mod:`.circuit_block`), whose extensions and folded vanes' rotor rates the chambers see
    in place of ``u``'s (read where they are, no copy of the inputs made)."""
    drawn = 0.0
    ideal = p[S_IDEAL] > 0.0
    size_of_circuit = circuit_size(p)
    for k in range(branch_count(p)):
        sb = state_base(p, k)
        pb = param_base(k)
        ib = input_base(k)
        extension = y[size_of_circuit + k] if in_block else u[ib + EXTENSION]
        if in_block and is_folded(p, k):
            rate = y[rotor_slot(p, k)]
        else:
            rate = u[ib + EXTENSION_RATE]
        if is_jet_pipe(p, k):
            size = branch_states(p, k)
            valve_line_rhs(
                y[sb : sb + size],
                u[ib + VALVE_CURRENT],
                supply_pressure(y, p),
                jet_params(p, k),
                out[sb : sb + size],
            )
            # its lines feed the chambers; what it draws matters to a supply with a state
            # alone (its orifices' flows a second time: an ideal supply's step skips them)
            into_cap, into_rod = y[sb + LINE1_FLOW], y[sb + LINE2_FLOW]
            draw = 0.0 if ideal else branch_inflows(y, p, k)[2]
            leak = piston_leak(y, p, k)
        else:
            out[sb + SPOOL_POSITION] = y[sb + SPOOL_VELOCITY]
            out[sb + SPOOL_VELOCITY] = spool_acceleration(
                y[sb + SPOOL_POSITION],
                y[sb + SPOOL_VELOCITY],
                u[ib + VALVE_CURRENT],
                p[pb + B_RATED_CURRENT],
                p[pb + B_VALVE_WN],
                p[pb + B_VALVE_ZETA],
            )
            p_to_a, a_to_t, p_to_b, b_to_t, leak = branch_flows(y, p, k)
            into_cap, into_rod, draw = p_to_a - a_to_t, p_to_b - b_to_t, p_to_a + p_to_b
        cap_volume, rod_volume = chamber_volumes(
            extension,
            p[pb + B_CAP_AREA],
            p[pb + B_ROD_AREA],
            p[pb + B_STROKE],
            p[pb + B_CAP_DEAD],
            p[pb + B_ROD_DEAD],
        )
        cap_i = cap_index(p, k)
        cap = y[cap_i]
        rod = y[cap_i + 1]
        out[cap_i] = (
            bulk_modulus(cap, p[S_BULK], p[S_AIR])
            / cap_volume
            * (into_cap - leak - p[pb + B_CAP_AREA] * rate)
        )
        out[cap_i + 1] = (
            bulk_modulus(rod, p[S_BULK], p[S_AIR])
            / rod_volume
            * (into_rod + leak + p[pb + B_ROD_AREA] * rate)
        )
        drawn += draw
    supply = y[SUPPLY_PRESSURE]
    if ideal:
        out[SUPPLY_PRESSURE] = 0.0
    else:
        out[SUPPLY_PRESSURE] = (
            pump_flow(supply, p) - relief_flow(supply, p) - drawn
        ) / supply_capacitance(supply, p)


@jitable
def rod_force(y: np.ndarray, u: np.ndarray, p: np.ndarray, branch: int) -> float:
    """The force on branch ``branch``'s rod, pushing it out [N] (:func:`branch_force`)."""
    cap_i = cap_index(p, branch)
    ib = input_base(branch)
    return branch_force(
        y[cap_i],
        y[cap_i + 1],
        u[ib + EXTENSION],
        u[ib + EXTENSION_RATE],
        p,
        param_base(branch),
    )


@jitable
def branch_force(
    cap_pa: float, rod_pa: float, extension_m: float, rate_m_s: float, p: np.ndarray, pb: int
) -> float:
    """The force on a rod, pushing it out [N]: the pressures', less the seal's friction,
    plus the end stops' (:mod:`.cylinder`); ``p[pb:]`` holds the branch's parameters (read
    before the terms that branch: :mod:`.jit`)."""
    cap_area, rod_area = p[pb + B_CAP_AREA], p[pb + B_ROD_AREA]
    coulomb, viscous, slip = p[pb + B_COULOMB], p[pb + B_VISCOUS], p[pb + B_FRICTION_VELOCITY]
    stroke, stiffness, damping = p[pb + B_STROKE], p[pb + B_STOP_STIFFNESS], p[pb + B_STOP_DAMPING]
    return (
        pressure_force(cap_pa, rod_pa, cap_area, rod_area)
        - friction_force(rate_m_s, coulomb, viscous, slip)
        + end_stop_force(extension_m, rate_m_s, stroke, stiffness, damping)
    )


@jitable
def circuit_powers(y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Write the power terms (``POWER_*``) [W] into ``out``, every pressure taken above the
    tank's: ``pump = relief + pump_leak + valves + pistons + work + stored``."""
    tank = p[S_RETURN]
    supply = supply_pressure(y, p) - tank
    rates = np.empty(len(y))
    circuit_rhs(y, u, p, rates)
    drawn = 0.0
    valves = 0.0
    pistons = 0.0
    work = 0.0
    stored = 0.0
    for k in range(branch_count(p)):
        sb = state_base(p, k)
        pb = param_base(k)
        cap_i = cap_index(p, k)
        cap = y[cap_i] - tank
        rod = y[cap_i + 1] - tank
        leak = piston_leak(y, p, k)
        if is_jet_pipe(p, k):  # the orifices, then the lines' drag and what ports and lines hold
            jet = jet_params(p, k)
            g1, g4, g2, g3 = jet_orifice_flows(y, p, k)
            port1 = y[sb + PORT1_PRESSURE] - tank
            port2 = y[sb + PORT2_PRESSURE] - tank
            line1 = y[sb + LINE1_FLOW]
            line2 = y[sb + LINE2_FLOW]
            drawn += g1 + g2
            valves += (supply - port1) * g1 + port1 * g4 + (supply - port2) * g2 + port2 * g3
            valves += jet[P_LINE_R] * (line1 * line1 + line2 * line2)
            for port, at in ((port1, sb + PORT1_PRESSURE), (port2, sb + PORT2_PRESSURE)):
                stored += port * jet[P_VPORT] / bulk_modulus(y[at], p[S_BULK], p[S_AIR]) * rates[at]
            stored += jet[P_LINE_I] * (
                line1 * rates[sb + LINE1_FLOW] + line2 * rates[sb + LINE2_FLOW]
            )
        else:
            p_to_a, a_to_t, p_to_b, b_to_t, _ = branch_flows(y, p, k)
            drawn += p_to_a + p_to_b
            valves += (
                (supply - cap) * p_to_a + cap * a_to_t + (supply - rod) * p_to_b + rod * b_to_t
            )
        pistons += (cap - rod) * leak
        work += (cap * p[pb + B_CAP_AREA] - rod * p[pb + B_ROD_AREA]) * u[
            input_base(k) + EXTENSION_RATE
        ]
        cap_volume, rod_volume = branch_volumes(u, p, k)
        stored += cap * cap_volume / bulk_modulus(y[cap_i], p[S_BULK], p[S_AIR]) * rates[cap_i]
        stored += (
            rod * rod_volume / bulk_modulus(y[cap_i + 1], p[S_BULK], p[S_AIR]) * rates[cap_i + 1]
        )
    if p[S_IDEAL] > 0.0:
        out[POWER_PUMP] = supply * drawn
        out[POWER_RELIEF] = 0.0
        out[POWER_PUMP_LEAK] = 0.0
    else:
        out[POWER_PUMP] = supply * displacement_flow(y[SUPPLY_PRESSURE], p)
        out[POWER_RELIEF] = supply * relief_flow(y[SUPPLY_PRESSURE], p)
        out[POWER_PUMP_LEAK] = supply * pump_leakage(y[SUPPLY_PRESSURE], p)
        stored += supply * supply_capacitance(y[SUPPLY_PRESSURE], p) * rates[SUPPLY_PRESSURE]
    out[POWER_VALVES] = valves
    out[POWER_PISTONS] = pistons
    out[POWER_WORK] = work
    out[POWER_STORED] = stored
