"""A circuit's implicit block: its states (:mod:`.circuit_layout`) and each cylinder's
extension, moving over the step at its step-start rate (as the folded elbow's link angle,
:mod:`.rotor`), so that the chambers' volumes follow the rods within the step; a folded
vane's rotor instead, driven by its chambers and pulled by its shaft, and its link's position
moving at the link's step-start rate (:mod:`.circuit_rotor`)."""

from __future__ import annotations

import numpy as np

from hydromj.hydraulics.circuit import (
    branch_flows,
    branch_inflows,
    circuit_rates,
    piston_leak,
    supply_pressure,
)
from hydromj.hydraulics.circuit_layout import (
    B_CAP_AREA,
    B_CAP_DEAD,
    B_FLOW_GAIN,
    B_LAND_LEAK,
    B_LAP,
    B_PISTON_LEAK,
    B_ROD_AREA,
    B_ROD_DEAD,
    B_STROKE,
    B_VALVE_WN,
    B_VALVE_ZETA,
    EXTENSION,
    EXTENSION_RATE,
    S_ACC_EXPONENT,
    S_ACC_PRECHARGE,
    S_ACC_VOLUME,
    S_AIR,
    S_BULK,
    S_COMPENSATOR,
    S_COMPENSATOR_BAND,
    S_IDEAL,
    S_LINE_VOLUME,
    S_PLAM,
    S_PUMP_FLOW,
    S_PUMP_LEAK,
    S_RELIEF_CRACK,
    S_RELIEF_GAIN,
    S_RETURN,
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
from hydromj.hydraulics.circuit_rotor import rotor_acceleration, rotor_slopes
from hydromj.hydraulics.cylinder import chamber_volumes
from hydromj.hydraulics.fluid import (
    bulk_modulus,
    bulk_modulus_slope,
    orifice_root,
    orifice_root_slope,
)
from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import (
    LINE1_FLOW,
    LINE2_FLOW,
    P_VPORT,
    PORT1_PRESSURE,
    PORT2_PRESSURE,
    TIP_POSITION,
)
from hydromj.hydraulics.spool_valve import land_openings
from hydromj.hydraulics.supply import gas_volume, pump_flow, relief_flow, supply_capacitance
from hydromj.hydraulics.truth_model import supply_draw_slopes, valve_line_jacobian


@jitable
def chamber_inputs(y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """The inputs the chambers see, into ``out``: ``u`` with each extension the block's and,
    for a folded vane, its rotor's rate (``u``'s is its link's)."""
    out[:] = u
    size = circuit_size(p)
    for k in range(branch_count(p)):
        out[input_base(k) + EXTENSION] = y[size + k]
        if is_folded(p, k):
            out[input_base(k) + EXTENSION_RATE] = y[rotor_slot(p, k)]


@jitable
def circuit_block_rhs(y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """dy/dt of the block: the circuit's right-hand side at the block's extensions (``u``'s
    are ignored) and each extension's rate, ``u``'s; a folded vane's rotor
    (:func:`~.circuit_rotor.rotor_acceleration`) and its link, moving at ``u``'s rate."""
    n = branch_count(p)
    size = circuit_size(p)
    for k in range(n):
        ib = input_base(k)
        if not is_folded(p, k):  # an extension moves at its step-start rate
            out[size + k] = u[ib + EXTENSION_RATE]
        else:  # a folded vane's at its rotor's, the rotor driven, its link at the link's rate
            slot = rotor_slot(p, k)
            out[size + k] = y[slot]
            cap_i = cap_index(p, k)
            out[slot] = rotor_acceleration(
                y[cap_i],
                y[cap_i + 1],
                y[size + k],
                y[slot],
                y[slot + 1],
                u[ib + EXTENSION_RATE],
                p,
                param_base(k),
            )
            out[slot + 1] = u[ib + EXTENSION_RATE]
    circuit_rates(y, u, p, out, True)


@jitable
def _opening_slopes(position: float, lap: float) -> tuple[float, float]:
    """d(opening)/d(spool) of the forward (P-A, B-T) and reverse (P-B, A-T) lands: the side
    the spool is on (:func:`~.spool_valve.land_openings`)."""
    if position <= -1.0 or position >= 1.0:
        return 0.0, 0.0
    forward = 1.0 if position - lap > 0.0 else 0.0
    reverse = -1.0 if -position - lap > 0.0 else 0.0
    return forward, reverse


@jitable
def circuit_block_jacobian(y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Write d(:func:`circuit_block_rhs`)/dy, analytic, into ``out`` (zeroed here). Where
    the right-hand side has a kink (a land opening, the relief cracking, the accumulator at
    its pre-charge, the compensator's band), the slope of the side the state is on."""
    out[:, :] = 0.0
    n = branch_count(p)
    size = circuit_size(p)
    supply = supply_pressure(y, p)
    bulk, air = p[S_BULK], p[S_AIR]
    ideal = p[S_IDEAL] > 0.0
    capacitance = 1.0 if ideal else supply_capacitance(supply, p)
    net_supply = 0.0 if ideal else pump_flow(supply, p) - relief_flow(supply, p)
    d_net_supply = 0.0
    for k in range(n):
        pb = param_base(k)
        ib = input_base(k)
        row1 = cap_index(p, k)
        row2 = row1 + 1
        cap = y[row1]
        rod = y[row2]
        if is_jet_pipe(p, k):  # its lines feed the chambers; its draw, a supply's with a state
            sb = state_base(p, k)
            into_cap, into_rod = y[sb + LINE1_FLOW], y[sb + LINE2_FLOW]
            draw = 0.0 if ideal else branch_inflows(y, p, k)[2]
            piston = piston_leak(y, p, k)
        else:
            p_to_a, a_to_t, p_to_b, b_to_t, piston = branch_flows(y, p, k)
            into_cap, into_rod, draw = p_to_a - a_to_t, p_to_b - b_to_t, p_to_a + p_to_b
        seal = p[pb + B_PISTON_LEAK]
        folded = is_folded(p, k)
        slot = rotor_slot(p, k) if folded else -1
        rate = y[slot] if folded else u[ib + EXTENSION_RATE]
        x = y[size + k]
        cap_area, rod_area = p[pb + B_CAP_AREA], p[pb + B_ROD_AREA]
        cap_volume, rod_volume = chamber_volumes(
            x, cap_area, rod_area, p[pb + B_STROKE], p[pb + B_CAP_DEAD], p[pb + B_ROD_DEAD]
        )
        beta1 = bulk_modulus(cap, bulk, air)
        beta2 = bulk_modulus(rod, bulk, air)
        net1 = into_cap - piston - cap_area * rate
        net2 = into_rod + piston + rod_area * rate
        # the valve's rows, and its entries in the chambers' rows but their own pressures'
        # (d_cap, d_rod: d(inflow)/d(own pressure)), and the supply's own slope (d_supply)
        if is_jet_pipe(p, k):
            d_cap, d_rod, d_supply = _jet_slopes(
                y, u, p, k, supply, capacitance, ideal, beta1, cap_volume, beta2, rod_volume, out
            )
        else:
            d_cap, d_rod, d_supply = _spool_slopes(
                y, p, k, supply, capacitance, ideal, beta1, cap_volume, beta2, rod_volume, out
            )
        out[row1, row1] = (
            bulk_modulus_slope(cap, bulk, air) * net1 + beta1 * (d_cap - seal)
        ) / cap_volume
        out[row1, row2] = beta1 * seal / cap_volume
        out[row1, size + k] = -beta1 * net1 * cap_area / (cap_volume * cap_volume)
        out[row2, row2] = (
            bulk_modulus_slope(rod, bulk, air) * net2 + beta2 * (d_rod - seal)
        ) / rod_volume
        out[row2, row1] = beta2 * seal / rod_volume
        out[row2, size + k] = beta2 * net2 * rod_area / (rod_volume * rod_volume)
        if folded:  # the displaced flows follow the rotor, the rotor the chambers and shaft
            out[row1, slot] = -beta1 * cap_area / cap_volume
            out[row2, slot] = beta2 * rod_area / rod_volume
            out[size + k, slot] = 1.0
            r_cap, r_rod, r_x, r_v, r_link = rotor_slopes(x, rate, p, pb)
            out[slot, row1] = r_cap
            out[slot, row2] = r_rod
            out[slot, size + k] = r_x
            out[slot, slot] = r_v
            out[slot, slot + 1] = r_link
        if not ideal:
            net_supply -= draw
            d_net_supply -= d_supply
    if not ideal:
        d_net_supply += _supply_slope(supply, p)
        out[SUPPLY_PRESSURE, SUPPLY_PRESSURE] = (
            d_net_supply / capacitance
            - net_supply * _capacitance_slope(supply, p) / (capacitance * capacitance)
        )


@jitable
def _spool_slopes(
    y: np.ndarray,
    p: np.ndarray,
    k: int,
    supply: float,
    capacitance: float,
    ideal: bool,
    beta1: float,
    cap_volume: float,
    beta2: float,
    rod_volume: float,
    out: np.ndarray,
) -> tuple[float, float, float]:
    """A spool branch's part of the Jacobian into ``out``: its spool's rows, the chambers'
    entries in the spool and the supply pressure (``beta1``, ``beta2`` [Pa] the chambers'
    bulk moduli, the volumes [m^3] theirs), the supply row's in its states; returns what the
    caller sums: each side's inflow's slope in its own pressure [m^3/(s·Pa)] and the
    supply's own slope of what the valve draws (0 on an ideal supply)."""
    sb = state_base(p, k)
    pb = param_base(k)
    row1 = cap_index(p, k)
    row2 = row1 + 1
    tank = p[S_RETURN]
    lam = p[S_PLAM]
    wn = p[pb + B_VALVE_WN]
    out[sb + SPOOL_POSITION, sb + SPOOL_VELOCITY] = 1.0
    out[sb + SPOOL_VELOCITY, sb + SPOOL_POSITION] = -wn * wn
    out[sb + SPOOL_VELOCITY, sb + SPOOL_VELOCITY] = -2.0 * p[pb + B_VALVE_ZETA] * wn
    spool = y[sb + SPOOL_POSITION]
    cap = y[row1]
    rod = y[row2]
    gain = p[pb + B_FLOW_GAIN]
    leak = p[pb + B_LAND_LEAK]
    forward, reverse = land_openings(spool, p[pb + B_LAP])
    d_forward, d_reverse = _opening_slopes(spool, p[pb + B_LAP])
    # each land's flow: its slopes in the spool and in its upstream pressure (a closed
    # land's roots not taken: two of the four are closed at any spool off its centre)
    pa_s = gain * d_forward * orifice_root(supply - cap, lam) if d_forward else 0.0
    pa_p = (gain * forward * orifice_root_slope(supply - cap, lam) if forward else 0.0) + leak
    at_s = gain * d_reverse * orifice_root(cap - tank, lam) if d_reverse else 0.0
    at_p = (gain * reverse * orifice_root_slope(cap - tank, lam) if reverse else 0.0) + leak
    pb_s = gain * d_reverse * orifice_root(supply - rod, lam) if d_reverse else 0.0
    pb_p = (gain * reverse * orifice_root_slope(supply - rod, lam) if reverse else 0.0) + leak
    bt_s = gain * d_forward * orifice_root(rod - tank, lam) if d_forward else 0.0
    bt_p = (gain * forward * orifice_root_slope(rod - tank, lam) if forward else 0.0) + leak
    out[row1, sb + SPOOL_POSITION] = beta1 * (pa_s - at_s) / cap_volume
    out[row2, sb + SPOOL_POSITION] = beta2 * (pb_s - bt_s) / rod_volume
    if ideal:  # an ideal supply's pressure is its setting, not a state
        return -pa_p - at_p, -pb_p - bt_p, 0.0
    out[row1, SUPPLY_PRESSURE] = beta1 * pa_p / cap_volume
    out[row2, SUPPLY_PRESSURE] = beta2 * pb_p / rod_volume
    out[SUPPLY_PRESSURE, sb + SPOOL_POSITION] = -(pa_s + pb_s) / capacitance
    out[SUPPLY_PRESSURE, row1] = pa_p / capacitance
    out[SUPPLY_PRESSURE, row2] = pb_p / capacitance
    return -pa_p - at_p, -pb_p - bt_p, pa_p + pb_p


@jitable
def _jet_slopes(
    y: np.ndarray,
    u: np.ndarray,
    p: np.ndarray,
    k: int,
    supply: float,
    capacitance: float,
    ideal: bool,
    beta1: float,
    cap_volume: float,
    beta2: float,
    rod_volume: float,
    out: np.ndarray,
) -> tuple[float, float, float]:
    """A jet-pipe branch's part of the Jacobian, as :func:`_spool_slopes`: its torque
    motor's, tip's, ports' and lines' rows (:func:`~.truth_model.valve_line_jacobian`), the
    ports' slopes in the supply pressure; its lines feed the chambers (no slope in their
    own pressures)."""
    sb = state_base(p, k)
    size = branch_states(p, k)
    jet = jet_params(p, k)
    states = y[sb : sb + size]
    valve_line_jacobian(
        states, u[input_base(k) + VALVE_CURRENT], supply, jet, out[sb : sb + size, sb : sb + size]
    )
    row1 = cap_index(p, k)
    out[row1, sb + LINE1_FLOW] = beta1 / cap_volume
    out[row1 + 1, sb + LINE2_FLOW] = beta2 / rod_volume
    if ideal:
        return 0.0, 0.0, 0.0
    d_tip, d_port1, d_port2, d_supply1, d_supply2 = supply_draw_slopes(states, supply, jet)
    for port, d_supply in ((PORT1_PRESSURE, d_supply1), (PORT2_PRESSURE, d_supply2)):
        out[sb + port, SUPPLY_PRESSURE] = (
            bulk_modulus(y[sb + port], p[S_BULK], p[S_AIR]) * d_supply / jet[P_VPORT]
        )
    out[SUPPLY_PRESSURE, sb + TIP_POSITION] = -d_tip / capacitance
    out[SUPPLY_PRESSURE, sb + PORT1_PRESSURE] = -d_port1 / capacitance
    out[SUPPLY_PRESSURE, sb + PORT2_PRESSURE] = -d_port2 / capacitance
    return 0.0, 0.0, d_supply1 + d_supply2


@jitable
def _supply_slope(supply_pa: float, p: np.ndarray) -> float:
    """d(pump flow - relief flow)/dP_s [m^3/(s·Pa)] (:mod:`.supply`)."""
    slope = -p[S_PUMP_LEAK]
    if p[S_COMPENSATOR] > 0.0:
        share = (p[S_COMPENSATOR] + p[S_COMPENSATOR_BAND] - supply_pa) / p[S_COMPENSATOR_BAND]
        if 0.0 < share < 1.0:
            slope -= p[S_PUMP_FLOW] / p[S_COMPENSATOR_BAND]
    if supply_pa > p[S_RELIEF_CRACK]:
        slope -= p[S_RELIEF_GAIN]
    return slope


@jitable
def _capacitance_slope(supply_pa: float, p: np.ndarray) -> float:
    """d(supply_capacitance)/dP_s [m^3/Pa^2]: the line's ``-V_l beta'/beta^2`` and the
    accumulator's ``-V_g (1 + n) / (n^2 P^2)`` above its pre-charge."""
    beta = bulk_modulus(supply_pa, p[S_BULK], p[S_AIR])
    slope = -p[S_LINE_VOLUME] * bulk_modulus_slope(supply_pa, p[S_BULK], p[S_AIR]) / (beta * beta)
    if p[S_ACC_VOLUME] > 0.0 and supply_pa > p[S_ACC_PRECHARGE]:
        n = p[S_ACC_EXPONENT]
        slope -= gas_volume(supply_pa, p) * (1.0 + n) / (n * n * supply_pa * supply_pa)
    return slope
