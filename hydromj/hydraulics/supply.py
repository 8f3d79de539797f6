"""The shared supply (:class:`~hydromj.circuit_params.SupplyParams`): pump, relief valve,
accumulator and supply line, as flows and a capacitance at the supply pressure. Pure
functions of the supply pressure and the circuit's packed parameters (:mod:`.circuit_layout`).
"""

from __future__ import annotations

import numpy as np

from hydromj.hydraulics.circuit_layout import (
    S_ACC_EXPONENT,
    S_ACC_PRECHARGE,
    S_ACC_VOLUME,
    S_AIR,
    S_BULK,
    S_COMPENSATOR,
    S_COMPENSATOR_BAND,
    S_LINE_VOLUME,
    S_PUMP_FLOW,
    S_PUMP_LEAK,
    S_RELIEF_CRACK,
    S_RELIEF_GAIN,
    S_RETURN,
)
from hydromj.hydraulics.fluid import bulk_modulus
from hydromj.hydraulics.jit import jitable


@jitable
def displacement_flow(supply_pa: float, p: np.ndarray) -> float:
    """What the pump's displacement sweeps [m^3/s]: its full flow, destroked linearly over
    the compensator's band above its setting when it has one."""
    full = p[S_PUMP_FLOW]
    if p[S_COMPENSATOR] > 0.0:
        share = (p[S_COMPENSATOR] + p[S_COMPENSATOR_BAND] - supply_pa) / p[S_COMPENSATOR_BAND]
        full *= min(max(share, 0.0), 1.0)
    return full


@jitable
def pump_leakage(supply_pa: float, p: np.ndarray) -> float:
    """What leaks back through the pump to tank [m^3/s]: ``C_p (P_s - P_R)``."""
    return p[S_PUMP_LEAK] * (supply_pa - p[S_RETURN])


@jitable
def pump_flow(supply_pa: float, p: np.ndarray) -> float:
    """What the pump delivers [m^3/s]: its displacement flow less its leakage."""
    return displacement_flow(supply_pa, p) - pump_leakage(supply_pa, p)


@jitable
def relief_flow(supply_pa: float, p: np.ndarray) -> float:
    """What the relief valve passes to tank [m^3/s]: ``G_r (P_s - P_crack)`` above cracking."""
    return p[S_RELIEF_GAIN] * max(supply_pa - p[S_RELIEF_CRACK], 0.0)


@jitable
def gas_volume(supply_pa: float, p: np.ndarray) -> float:
    """The accumulator's gas volume [m^3]: the shell below the pre-charge, else
    ``V_0 (P_0 / P)^(1/n)``."""
    if supply_pa <= p[S_ACC_PRECHARGE]:
        return p[S_ACC_VOLUME]
    return p[S_ACC_VOLUME] * (p[S_ACC_PRECHARGE] / supply_pa) ** (1.0 / p[S_ACC_EXPONENT])


@jitable
def supply_capacitance(supply_pa: float, p: np.ndarray) -> float:
    """d(stored oil volume)/dP_s [m^3/Pa]: the line's oil ``V_l / beta_e``, and the
    accumulator's ``V_g / (n P)`` above its pre-charge."""
    line = p[S_LINE_VOLUME] / bulk_modulus(supply_pa, p[S_BULK], p[S_AIR])
    if p[S_ACC_VOLUME] > 0.0 and supply_pa > p[S_ACC_PRECHARGE]:
        line += gas_volume(supply_pa, p) / (p[S_ACC_EXPONENT] * supply_pa)
    return line
