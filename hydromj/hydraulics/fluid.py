"""The oil's laws that every component shares: the effective bulk modulus with entrained air
and the turbulent orifice's regularised square root. Plain floats and ``math`` only
(:func:`~hydromj.hydraulics.jit.jitable`), so SciPy, the callbacks and numba run the same code.
"""

from __future__ import annotations

import math

from hydromj.hydraulics.jit import jitable

ATMOSPHERIC_PRESSURE_PA = 101325.0
"""Reference pressure at which the entrained air fraction is given [Pa]."""
MIN_PRESSURE_PA = 1e-3
"""Floor inside the bulk-modulus law only, to avoid dividing by zero [Pa]."""


@jitable
def bulk_modulus(pressure_pa: float, oil_modulus_pa: float, air_fraction: float) -> float:
    """Bulk modulus of oil with entrained air [Pa]: isothermal air,
    ``1/beta_e = (1-x)/beta + x/P`` with ``x = x_0 P_atm / P``; it falls to zero with the
    absolute pressure, so pressures stay positive without clamping."""
    pressure = max(pressure_pa, MIN_PRESSURE_PA)
    air = min(1.0, air_fraction * ATMOSPHERIC_PRESSURE_PA / pressure)
    return 1.0 / ((1.0 - air) / oil_modulus_pa + air / pressure)


@jitable
def bulk_modulus_slope(pressure_pa: float, oil_modulus_pa: float, air_fraction: float) -> float:
    """d(bulk_modulus)/dP [1]."""
    if pressure_pa <= MIN_PRESSURE_PA:
        return 0.0
    trapped = air_fraction * ATMOSPHERIC_PRESSURE_PA
    if trapped >= pressure_pa:  # all air: beta = P
        return 1.0
    beta = bulk_modulus(pressure_pa, oil_modulus_pa, air_fraction)
    inverse_slope = trapped / (pressure_pa * pressure_pa * oil_modulus_pa) - 2.0 * trapped / (
        pressure_pa * pressure_pa * pressure_pa
    )
    return -beta * beta * inverse_slope


@jitable
def orifice_root(drop_pa: float, laminar_transition_pa: float) -> float:
    """``dp (dp^2 + p_lam^2)^(-1/4)`` [Pa^0.5]: ``sign(dp) sqrt(|dp|)`` for ``|dp| >> p_lam``,
    linear (laminar) below it, smooth everywhere."""
    lam2 = laminar_transition_pa * laminar_transition_pa
    return drop_pa * (drop_pa * drop_pa + lam2) ** -0.25


@jitable
def orifice_root_slope(drop_pa: float, laminar_transition_pa: float) -> float:
    """d(orifice_root)/d(dp) = ``(dp^2/2 + p_lam^2) (dp^2 + p_lam^2)^(-5/4)`` [Pa^-0.5]."""
    lam2 = laminar_transition_pa * laminar_transition_pa
    sq = drop_pa * drop_pa
    return (0.5 * sq + lam2) * (sq + lam2) ** -1.25


@jitable
def turbulent_gain(discharge_coefficient: float, density_kg_m3: float) -> float:
    """``C_d sqrt(2/rho)``: an orifice's flow per area per sqrt(Pa) [m/(s·Pa^0.5)]."""
    return discharge_coefficient * math.sqrt(2.0 / density_kg_m3)
