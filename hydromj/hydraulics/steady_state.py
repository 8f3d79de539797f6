"""Algebraic steady states of the truth model (orifice, line and leakage laws at rest).

These solve ``f(y) = 0`` with SciPy instead of integrating, so they are an independent check
of the dynamics' settling points and give the datasheet numbers of a parameter set.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.optimize import root

from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    CHAMBER2_PRESSURE,
    LINE1_FLOW,
    LINE2_FLOW,
    MOTOR_CURRENT,
    N_STATES,
    P_LINE_I,
    P_VCHAMBER,
    P_VPORT,
    PORT1_PRESSURE,
    PORT2_PRESSURE,
    PRESSURE_STATES,
    TIP_POSITION,
    pack_parameters,
    state_scale,
)
from hydromj.hydraulics.truth_model import effective_bulk_modulus, rhs
from hydromj.params import HydraulicParams

_FREE = [i for i in range(N_STATES) if i != MOTOR_CURRENT]


def _balance(y: np.ndarray, dydt: np.ndarray, p: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Steady residual: pressure rows as net volume flow (``dP/dt V / beta_e``), so that the
    vanishing bulk modulus near zero pressure cannot fake a root; line rows as the pressure
    drop they leave unbalanced (``dQ/dt I``), so that a short, wide line (tiny inertance)
    does not swamp the others; all rows scaled."""
    res = dydt / scale
    for k in (LINE1_FLOW, LINE2_FLOW):
        res[k] = dydt[k] * p[P_LINE_I] / scale[PORT1_PRESSURE]
    volumes = {
        PORT1_PRESSURE: p[P_VPORT],
        PORT2_PRESSURE: p[P_VPORT],
        CHAMBER1_PRESSURE: p[P_VCHAMBER],
        CHAMBER2_PRESSURE: p[P_VCHAMBER],
    }
    for k in PRESSURE_STATES:
        res[k] = dydt[k] * volumes[k] / effective_bulk_modulus(y[k], p) / scale[LINE1_FLOW]
    return res[_FREE]


def _solve(residual, guess: np.ndarray) -> np.ndarray:
    sol = root(residual, guess, method="hybr", tol=1e-14)
    if not sol.success and np.max(np.abs(residual(sol.x))) > 1e-9:
        raise ArithmeticError(f"no steady state found: {sol.message}")
    return sol.x


def _jet_flow_m3_s(params: HydraulicParams) -> float:
    """The jet's flow at full supply drop, ``C_d π r² sqrt(2 ΔP / ρ)`` [m^3/s]: the size of
    any valve flow, whatever the vane's displacement."""
    drop = params.supply_pressure_pa - params.return_pressure_pa
    area = np.pi * params.jet_radius_m**2
    return float(params.discharge_coefficient * area * np.sqrt(2 * drop / params.oil_density_kg_m3))


def _scale(params: HydraulicParams) -> np.ndarray:
    """The integrator's state scale with the line flows sized by the jet's flow (the
    integrator sizes them by a fast vane motion, which misjudges very small or very large
    vanes in a steady solve)."""
    scale = state_scale(params)
    scale[[LINE1_FLOW, LINE2_FLOW]] = _jet_flow_m3_s(params)
    return scale


def _guess(params: HydraulicParams, effective_current_a: float) -> np.ndarray:
    y = np.zeros(N_STATES)
    y[MOTOR_CURRENT] = effective_current_a
    y[TIP_POSITION] = params.tip_gain_m_per_a * effective_current_a
    mid = 0.5 * (params.supply_pressure_pa + params.return_pressure_pa)
    y[[PORT1_PRESSURE, PORT2_PRESSURE, CHAMBER1_PRESSURE, CHAMBER2_PRESSURE]] = mid
    return y


def held_vane_state(params: HydraulicParams, effective_current_a: float) -> np.ndarray:
    """Steady hydraulic state with the vane held still and the torque motor at
    ``effective_current_a`` [A] (the current after the hysteresis band). Solved once per
    parameter set and current (a root solve of ~1 ms, paid by every plant's reset and every
    nominal model before: a batch's per-run cost); a fresh array each call."""
    return np.array(_held_vane_state(params, float(effective_current_a)))


@functools.lru_cache(maxsize=256)
def _held_vane_state(params: HydraulicParams, effective_current_a: float) -> tuple[float, ...]:
    p = pack_parameters(params)
    scale = state_scale(params)
    y = _guess(params, effective_current_a)
    u = np.array([effective_current_a, 0.0, 0.0])
    out = np.empty(N_STATES)

    def residual(z: np.ndarray) -> np.ndarray:
        y[_FREE] = z * scale[_FREE]
        rhs(y, u, p, out)
        return _balance(y, out, p, scale)

    y[_FREE] = _solve(residual, y[_FREE] / scale[_FREE]) * scale[_FREE]
    return tuple(y.tolist())


def no_load_speed(
    params: HydraulicParams, effective_current_a: float, damping_nm_s_rad: float = 0.0
) -> tuple[float, np.ndarray]:
    """Steady vane speed [rad/s] at a current with only viscous load ``b omega``
    (torque balance ``D_v (P1 - P2) = b omega``), and the hydraulic state there."""
    p = pack_parameters(params)
    scale = _scale(params)
    y = _guess(params, effective_current_a)
    out = np.empty(N_STATES)
    dv = params.displacement_m3_per_rad
    speed_scale = _jet_flow_m3_s(params) / dv  # the no-load speed of a wide-open valve

    def residual(z: np.ndarray) -> np.ndarray:
        y[_FREE] = z[:-1] * scale[_FREE]
        speed = z[-1] * speed_scale
        rhs(y, np.array([effective_current_a, 0.0, speed]), p, out)
        torque = dv * (y[CHAMBER1_PRESSURE] - y[CHAMBER2_PRESSURE]) - damping_nm_s_rad * speed
        return np.append(_balance(y, out, p, scale), torque / params.stall_torque_nm)

    guess_speed = np.clip(effective_current_a / params.rated_current_a, -1.0, 1.0) * 0.5
    z = _solve(residual, np.append(y[_FREE] / scale[_FREE], guess_speed))
    y[_FREE] = z[:-1] * scale[_FREE]
    return float(z[-1] * speed_scale), y.copy()


def no_load_flow_m3_s(params: HydraulicParams, current_a: float) -> float:
    """Valve load flow with no load at ``current_a`` [A] (hysteresis approached from zero)."""
    effective = np.sign(current_a) * max(abs(current_a) - params.hysteresis_half_width_a, 0.0)
    _, y = no_load_speed(params, float(effective))
    return float(y[LINE1_FLOW] - y[LINE2_FLOW]) / 2.0


def valve_flow_gain(params: HydraulicParams, currents_a: np.ndarray | None = None) -> float:
    """K [m^3/(s·A·Pa^0.5)] of the ideal valve ``Q_L = K i sqrt(P_S - P_R)`` fitted by least
    squares (through the origin) to the truth valve's no-load flow at ``currents_a`` [A]
    (default: ten points from 10 % to 100 % of rated current, fitted once per parameter
    set)."""
    if currents_a is None:
        return _default_flow_gain(params)
    return _fitted_flow_gain(params, np.asarray(currents_a, dtype=float))


@functools.lru_cache(maxsize=256)
def _default_flow_gain(params: HydraulicParams) -> float:
    return _fitted_flow_gain(params, np.linspace(0.1, 1.0, 10) * params.rated_current_a)


def _fitted_flow_gain(params: HydraulicParams, currents_a: np.ndarray) -> float:
    flows = np.array([no_load_flow_m3_s(params, float(i)) for i in currents_a])
    root_drop = np.sqrt(params.supply_pressure_pa - params.return_pressure_pa)
    x = currents_a * root_drop
    gain = float(np.dot(x, flows) / np.dot(x, x))
    if not gain > 0:
        raise ArithmeticError(
            f"the valve gives no load flow for a positive current (fitted K = {gain:.3g})"
        )
    return gain


def working_bulk_modulus_pa(params: HydraulicParams) -> float:
    """Effective bulk modulus [Pa] (oil with entrained air) at the null-point pressure."""
    y = held_vane_state(params, 0.0)
    return float(effective_bulk_modulus(y[CHAMBER1_PRESSURE], pack_parameters(params)))


def load_leakage_m3_s_pa(params: HydraulicParams, flow_gain: float | None = None) -> float:
    """Leakage coefficient [m^3/(s·Pa)] that the ideal valve of eqs. 7-9 needs to hold the
    truth valve's blocked load pressure: cross-port R_v plus the jet pipe's null spill and
    clearance flow. From the blocked state at 1 % of rated current:
    ``K i sqrt(P_S - P_R - P_L) / P_L``."""
    gain = valve_flow_gain(params) if flow_gain is None else flow_gain
    current = 0.01 * params.rated_current_a
    y = held_vane_state(params, current)
    load = float(y[CHAMBER1_PRESSURE] - y[CHAMBER2_PRESSURE])
    drop = params.supply_pressure_pa - params.return_pressure_pa
    if not 0 < load < drop:
        raise ArithmeticError(
            f"the blocked valve holds a load pressure of {load:.4g} Pa at 1 % of rated current, "
            f"outside (0, P_S - P_R = {drop:.4g} Pa): no leakage can be identified"
        )
    return gain * current * float(np.sqrt(drop - load)) / load
