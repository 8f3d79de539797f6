"""The detailed ("truth") servovalve and vane-actuator model: the plant's hydraulics.

State, inputs and parameters are flat float64 arrays laid out in :mod:`layout`. Every
function here uses floats, ``math`` and array indexing only, so SciPy can integrate the very
same right-hand side and a compiler (numba) can compile it unchanged.

Model (paper §2.1; Somashekhar et al. 2007; Merritt 1967), all pressures absolute:

- torque motor: the effective current ``i_m`` follows the command through a play operator of
  half-width ``h`` (hysteresis) with first-order lag ``tau``:
  ``di_m/dt = deadzone(i - i_m, h) / tau``;
- jet-pipe tip: ``x'' + 2 zeta w x' + w^2 x = w^2 (k_x i_m - c_f (p_r1 - p_r2))`` (eq. 1 is
  its static limit; ``c_f`` is the jet's flow-force reaction);
- four orifices from the jet geometry: the overlap of the jet circle with each receiver mouth
  feeds that port from supply (g1, g2); the uncovered part of each mouth, times a spill ratio,
  plus the tip-to-receiver clearance drains it to return (g4, g3); eq. 4 with a square root
  regularised below ``laminar_transition_pa``;
- ports of small volume, lines with laminar resistance and inertance, chambers of volume
  ``V_0 ± D_v theta`` (eqs. 2-3) with cross-port leakage ``R_v``;
- an effective bulk modulus with entrained air (isothermal): it falls to zero as the absolute
  pressure does, so pressures stay positive without clamping.
"""

from __future__ import annotations

import math

import numpy as np

from hydromj.hydraulics.fluid import (
    bulk_modulus,
    bulk_modulus_slope,
    orifice_root,
    orifice_root_slope,
)
from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    CHAMBER2_PRESSURE,
    CURRENT,
    LINE1_FLOW,
    LINE2_FLOW,
    MOTOR_CURRENT,
    P_AIR,
    P_BULK,
    P_CD,
    P_CLEAR,
    P_DV,
    P_FLOWFORCE,
    P_HYST,
    P_IRATED,
    P_LAG,
    P_LEAK,
    P_LINE_I,
    P_LINE_R,
    P_OFFSET,
    P_PLAM,
    P_RADIUS,
    P_RETURN,
    P_RHO,
    P_SPILL,
    P_SUPPLY,
    P_TIPGAIN,
    P_VCHAMBER,
    P_VPORT,
    P_WN,
    P_ZETA,
    PORT1_PRESSURE,
    PORT2_PRESSURE,
    TIP_POSITION,
    TIP_VELOCITY,
    VANE_ANGLE,
    VANE_SPEED,
)


@jitable
def overlap_area(distance_m: float, radius_m: float) -> float:
    """Area where two circles of equal radius overlap, centres ``distance_m`` apart [m^2]."""
    d = abs(distance_m)
    if d >= 2.0 * radius_m:
        return 0.0
    return 2.0 * radius_m * radius_m * math.acos(d / (2.0 * radius_m)) - 0.5 * d * math.sqrt(
        4.0 * radius_m * radius_m - d * d
    )


@jitable
def orifice_flow(area_m2: float, drop_pa: float, p: np.ndarray) -> float:
    """Turbulent orifice flow ``C_d A sqrt(2 dp / rho)`` (eq. 4), signed, regularised [m^3/s].

    ``dp (dp^2 + p_lam^2)^(-1/4)`` equals ``sign(dp) sqrt(|dp|)`` for ``|dp| >> p_lam`` and is
    linear (laminar) below it, smooth everywhere.
    """
    return p[P_CD] * area_m2 * math.sqrt(2.0 / p[P_RHO]) * orifice_root(drop_pa, p[P_PLAM])


@jitable
def effective_bulk_modulus(pressure_pa: float, p: np.ndarray) -> float:
    """Bulk modulus of oil with entrained air [Pa] (:func:`~.fluid.bulk_modulus`)."""
    return bulk_modulus(pressure_pa, p[P_BULK], p[P_AIR])


@jitable
def valve_areas(tip_position_m: float, p: np.ndarray) -> tuple[float, float, float, float]:
    """Orifice areas (supply->1, supply->2, 2->return, 1->return) at a tip position [m^2]."""
    radius, offset, spill, clearance = p[P_RADIUS], p[P_OFFSET], p[P_SPILL], p[P_CLEAR]
    mouth = math.pi * radius * radius  # parameters read first (:mod:`.jit`)
    a1 = overlap_area(tip_position_m - offset, radius)
    a2 = overlap_area(tip_position_m + offset, radius)
    a3 = spill * (mouth - a2) + clearance
    a4 = spill * (mouth - a1) + clearance
    return a1, a2, a3, a4


@jitable
def deadzone(error: float, half_width: float) -> float:
    """Play-operator drive: ``error`` shrunk towards zero by ``half_width``."""
    if error > half_width:
        return error - half_width
    if error < -half_width:
        return error + half_width
    return 0.0


@jitable
def port_flows(y: np.ndarray, p: np.ndarray) -> tuple[float, float]:
    """Net valve flow into port 1 and port 2, ``g1 - g4`` and ``g2 - g3`` [m^3/s]."""
    g1, g4, g2, g3 = orifice_flows(y, p[P_SUPPLY], p)
    return g1 - g4, g2 - g3


@jitable
def orifice_flows(
    y: np.ndarray, supply_pa: float, p: np.ndarray
) -> tuple[float, float, float, float]:
    """The four orifices' flows [m^3/s] at supply pressure ``supply_pa`` [Pa]: supply to
    port 1 (g1), port 1 to return (g4), supply to port 2 (g2), port 2 to return (g3)."""
    a1, a2, a3, a4 = valve_areas(y[TIP_POSITION], p)
    pr1 = y[PORT1_PRESSURE]
    pr2 = y[PORT2_PRESSURE]
    return (
        orifice_flow(a1, supply_pa - pr1, p),
        orifice_flow(a4, pr1 - p[P_RETURN], p),
        orifice_flow(a2, supply_pa - pr2, p),
        orifice_flow(a3, pr2 - p[P_RETURN], p),
    )


@jitable
def rhs(y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Write dy/dt of the hydraulic state into ``out`` (units of ``y`` per second)."""
    hydraulic_rhs(y, u[CURRENT], u[VANE_ANGLE], u[VANE_SPEED], p, out)


@jitable
def hydraulic_rhs(
    y: np.ndarray,
    current_a: float,
    vane_angle: float,
    vane_speed: float,
    p: np.ndarray,
    out: np.ndarray,
) -> None:
    """:func:`rhs` with its inputs as numbers: the current [A], the vane's angle [rad] and
    speed [rad/s]."""
    valve_line_rhs(y, current_a, p[P_SUPPLY], p, out)
    p1 = y[CHAMBER1_PRESSURE]
    p2 = y[CHAMBER2_PRESSURE]
    line1 = y[LINE1_FLOW]
    line2 = y[LINE2_FLOW]
    swept = p[P_DV] * vane_angle
    displaced = p[P_DV] * vane_speed
    leak = p[P_LEAK] * (p1 - p2)
    out[CHAMBER1_PRESSURE] = (
        effective_bulk_modulus(p1, p) / (p[P_VCHAMBER] + swept) * (line1 - displaced - leak)
    )
    out[CHAMBER2_PRESSURE] = (
        effective_bulk_modulus(p2, p) / (p[P_VCHAMBER] - swept) * (line2 + displaced + leak)
    )


@jitable
def valve_line_rhs(
    y: np.ndarray, current_a: float, supply_pa: float, p: np.ndarray, out: np.ndarray
) -> None:
    """The torque motor's, the tip's, the ports' and the lines' rates (the first seven states
    of ``out``) at supply pressure ``supply_pa`` [Pa]: what a jet-pipe valve does whatever
    chambers its lines feed (:data:`CHAMBER1_PRESSURE` and :data:`CHAMBER2_PRESSURE` of
    ``y``)."""
    current = min(max(current_a, -p[P_IRATED]), p[P_IRATED])  # amplifier limit
    lag = p[P_LAG]  # read before the branching dead zone (:mod:`.jit`)
    out[MOTOR_CURRENT] = deadzone(current - y[MOTOR_CURRENT], p[P_HYST]) / lag

    wn = p[P_WN]
    pr1 = y[PORT1_PRESSURE]
    pr2 = y[PORT2_PRESSURE]
    tip_target = p[P_TIPGAIN] * y[MOTOR_CURRENT] - p[P_FLOWFORCE] * (pr1 - pr2)
    out[TIP_POSITION] = y[TIP_VELOCITY]
    out[TIP_VELOCITY] = (
        wn * wn * (tip_target - y[TIP_POSITION]) - 2.0 * p[P_ZETA] * wn * y[TIP_VELOCITY]
    )

    g1, g4, g2, g3 = orifice_flows(y, supply_pa, p)
    line1 = y[LINE1_FLOW]
    line2 = y[LINE2_FLOW]
    out[PORT1_PRESSURE] = effective_bulk_modulus(pr1, p) / p[P_VPORT] * (g1 - g4 - line1)
    out[PORT2_PRESSURE] = effective_bulk_modulus(pr2, p) / p[P_VPORT] * (g2 - g3 - line2)

    p1 = y[CHAMBER1_PRESSURE]
    p2 = y[CHAMBER2_PRESSURE]
    out[LINE1_FLOW] = (pr1 - p1 - p[P_LINE_R] * line1) / p[P_LINE_I]
    out[LINE2_FLOW] = (pr2 - p2 - p[P_LINE_R] * line2) / p[P_LINE_I]


@jitable
def _overlap_slope(distance_m: float, radius_m: float) -> float:
    """d(overlap_area)/d(distance) [m]: minus the chord, ``-sign(d) sqrt(4 r^2 - d^2)``."""
    d = abs(distance_m)
    if d >= 2.0 * radius_m:
        return 0.0
    chord = math.sqrt(4.0 * radius_m * radius_m - d * d)
    return -chord if distance_m >= 0.0 else chord


@jitable
def _orifice_root(drop_pa: float, p: np.ndarray) -> float:
    """The regularised square root of :func:`orifice_flow` (:func:`~.fluid.orifice_root`)."""
    return orifice_root(drop_pa, p[P_PLAM])


@jitable
def _orifice_root_slope(drop_pa: float, p: np.ndarray) -> float:
    """d(_orifice_root)/d(dp) (:func:`~.fluid.orifice_root_slope`)."""
    return orifice_root_slope(drop_pa, p[P_PLAM])


@jitable
def _bulk_modulus_slope(pressure_pa: float, p: np.ndarray) -> float:
    """d(effective_bulk_modulus)/dP [1]."""
    return bulk_modulus_slope(pressure_pa, p[P_BULK], p[P_AIR])


@jitable
def chamber_terms(
    y: np.ndarray, vane_angle: float, vane_speed: float, p: np.ndarray
) -> tuple[float, float, float, float, float, float]:
    """The chambers' volumes [m^3], effective bulk moduli [Pa] and net inflows [m^3/s]
    (lines in, less the vane's displacement and the cross-port leakage), side 1 then 2."""
    swept = p[P_DV] * vane_angle
    displaced = p[P_DV] * vane_speed
    p1 = y[CHAMBER1_PRESSURE]
    p2 = y[CHAMBER2_PRESSURE]
    leak = p[P_LEAK] * (p1 - p2)
    volume1 = p[P_VCHAMBER] + swept
    volume2 = p[P_VCHAMBER] - swept
    beta1 = effective_bulk_modulus(p1, p)
    beta2 = effective_bulk_modulus(p2, p)
    flow1 = y[LINE1_FLOW] - displaced - leak
    flow2 = y[LINE2_FLOW] + displaced + leak
    return volume1, volume2, beta1, beta2, flow1, flow2


@jitable
def rhs_jacobian(y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """Write d(rhs)/dy, the analytic Jacobian of :func:`rhs`, into ``out`` (n x n, row i the
    derivatives of dy_i/dt). Where :func:`rhs` has a kink (the play operator's edges, the
    jet leaving a receiver), the slope of the side the state is on."""
    out[:, :] = 0.0
    hydraulic_jacobian(y, u[CURRENT], u[VANE_ANGLE], u[VANE_SPEED], p, out)


@jitable
def hydraulic_jacobian(
    y: np.ndarray,
    current_a: float,
    vane_angle: float,
    vane_speed: float,
    p: np.ndarray,
    out: np.ndarray,
) -> None:
    """:func:`rhs_jacobian` with its inputs as numbers (as :func:`hydraulic_rhs`): writes the
    nonzero entries of the first :data:`N_STATES` rows and columns of ``out``, which the caller
    has zeroed."""
    valve_line_jacobian(y, current_a, p[P_SUPPLY], p, out)

    volume1, volume2, beta1, beta2, flow1, flow2 = chamber_terms(y, vane_angle, vane_speed, p)
    out[CHAMBER1_PRESSURE, LINE1_FLOW] = beta1 / volume1
    out[CHAMBER1_PRESSURE, CHAMBER1_PRESSURE] = (
        _bulk_modulus_slope(y[CHAMBER1_PRESSURE], p) * flow1 - beta1 * p[P_LEAK]
    ) / volume1
    out[CHAMBER1_PRESSURE, CHAMBER2_PRESSURE] = beta1 * p[P_LEAK] / volume1
    out[CHAMBER2_PRESSURE, LINE2_FLOW] = beta2 / volume2
    out[CHAMBER2_PRESSURE, CHAMBER2_PRESSURE] = (
        _bulk_modulus_slope(y[CHAMBER2_PRESSURE], p) * flow2 - beta2 * p[P_LEAK]
    ) / volume2
    out[CHAMBER2_PRESSURE, CHAMBER1_PRESSURE] = beta2 * p[P_LEAK] / volume2


@jitable
def valve_line_jacobian(
    y: np.ndarray, current_a: float, supply_pa: float, p: np.ndarray, out: np.ndarray
) -> None:
    """d(:func:`valve_line_rhs`)/dy: the nonzero entries of the first seven rows of ``out``
    (zeroed by the caller), the lines' in the chambers' columns too."""
    current = min(max(current_a, -p[P_IRATED]), p[P_IRATED])
    if abs(current - y[MOTOR_CURRENT]) > p[P_HYST]:
        out[MOTOR_CURRENT, MOTOR_CURRENT] = -1.0 / p[P_LAG]

    wn2 = p[P_WN] * p[P_WN]
    out[TIP_POSITION, TIP_VELOCITY] = 1.0
    out[TIP_VELOCITY, MOTOR_CURRENT] = wn2 * p[P_TIPGAIN]
    out[TIP_VELOCITY, TIP_POSITION] = -wn2
    out[TIP_VELOCITY, TIP_VELOCITY] = -2.0 * p[P_ZETA] * p[P_WN]
    out[TIP_VELOCITY, PORT1_PRESSURE] = -wn2 * p[P_FLOWFORCE]
    out[TIP_VELOCITY, PORT2_PRESSURE] = wn2 * p[P_FLOWFORCE]

    gain = p[P_CD] * math.sqrt(2.0 / p[P_RHO])
    tip = y[TIP_POSITION]
    a1, a2, a3, a4 = valve_areas(tip, p)
    slope1 = _overlap_slope(tip - p[P_OFFSET], p[P_RADIUS])
    slope2 = _overlap_slope(tip + p[P_OFFSET], p[P_RADIUS])
    g1, g4, g2, g3 = orifice_flows(y, supply_pa, p)
    valve1, valve2 = g1 - g4, g2 - g3
    for port, line, area_in, area_out, slope, net in (
        (PORT1_PRESSURE, LINE1_FLOW, a1, a4, slope1, valve1),
        (PORT2_PRESSURE, LINE2_FLOW, a2, a3, slope2, valve2),
    ):
        pr = y[port]
        supply_drop = supply_pa - pr
        return_drop = pr - p[P_RETURN]
        # d(net)/d(pr) and d(net)/d(tip): the mouth's uncovered part drains what it loses
        d_pressure = -gain * (
            area_in * _orifice_root_slope(supply_drop, p)
            + area_out * _orifice_root_slope(return_drop, p)
        )
        d_tip = (
            gain
            * slope
            * (_orifice_root(supply_drop, p) + p[P_SPILL] * _orifice_root(return_drop, p))
        )
        beta = effective_bulk_modulus(pr, p)
        out[port, port] = (_bulk_modulus_slope(pr, p) * (net - y[line]) + beta * d_pressure) / p[
            P_VPORT
        ]
        out[port, TIP_POSITION] = beta * d_tip / p[P_VPORT]
        out[port, line] = -beta / p[P_VPORT]

    for line, port, chamber in (
        (LINE1_FLOW, PORT1_PRESSURE, CHAMBER1_PRESSURE),
        (LINE2_FLOW, PORT2_PRESSURE, CHAMBER2_PRESSURE),
    ):
        out[line, port] = 1.0 / p[P_LINE_I]
        out[line, chamber] = -1.0 / p[P_LINE_I]
        out[line, line] = -p[P_LINE_R] / p[P_LINE_I]


@jitable
def actuator_torque(y: np.ndarray, p: np.ndarray) -> float:
    """Vane torque ``D_v (P1 - P2)`` [N·m]."""
    return p[P_DV] * (y[CHAMBER1_PRESSURE] - y[CHAMBER2_PRESSURE])


@jitable
def supply_draw_slopes(
    y: np.ndarray, supply_pa: float, p: np.ndarray
) -> tuple[float, float, float, float, float]:
    """How the flows the valve draws from supply (g1 into port 1, g2 into port 2) change
    [m^3/s per unit]: d(g1 + g2)/d(tip), /d(port 1), /d(port 2) pressures; d(g1)/d(supply)
    and d(g2)/d(supply) pressure."""
    gain = p[P_CD] * math.sqrt(2.0 / p[P_RHO])
    tip = y[TIP_POSITION]
    a1, a2, _, _ = valve_areas(tip, p)
    drop1 = supply_pa - y[PORT1_PRESSURE]
    drop2 = supply_pa - y[PORT2_PRESSURE]
    d_tip = gain * (
        _overlap_slope(tip - p[P_OFFSET], p[P_RADIUS]) * _orifice_root(drop1, p)
        + _overlap_slope(tip + p[P_OFFSET], p[P_RADIUS]) * _orifice_root(drop2, p)
    )
    d_supply1 = gain * a1 * _orifice_root_slope(drop1, p)
    d_supply2 = gain * a2 * _orifice_root_slope(drop2, p)
    return d_tip, -d_supply1, -d_supply2, d_supply1, d_supply2
