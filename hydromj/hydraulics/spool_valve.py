"""A 4-way spool valve from datasheet numbers (:class:`~hydromj.circuit_params.SpoolValveParams`).

The spool, as a share ``s`` of its full stroke, follows the command ``c = i / i_rated``
(clipped to ±1) through a second-order lag, ``s'' = w^2 (c - s) - 2 zeta w s'``. Its four
lands open by ``s - lap`` (P to A, B to T) and ``-s - lap`` (P to B, A to T), the spool taken
within ±1 for the openings; each land passes ``K opening sqrt(dp)`` (the regularised root of
:mod:`.fluid`) plus the laminar leakage ``G dp`` through its clearance. Pure functions of
floats (:func:`~hydromj.hydraulics.jit.jitable`).
"""

from __future__ import annotations

from hydromj.hydraulics.fluid import orifice_root
from hydromj.hydraulics.jit import jitable


@jitable
def spool_acceleration(
    position: float,
    velocity: float,
    current_a: float,
    rated_current_a: float,
    wn: float,
    zeta: float,
) -> float:
    """``s''`` [1/s^2] of the spool at ``position`` [1] and ``velocity`` [1/s], commanded by
    ``current_a`` [A] (full stroke at ``rated_current_a``), natural frequency ``wn``
    [rad/s], damping ratio ``zeta``."""
    command = min(max(current_a / rated_current_a, -1.0), 1.0)
    return wn * wn * (command - position) - 2.0 * zeta * wn * velocity


@jitable
def land_openings(position: float, lap: float) -> tuple[float, float]:
    """The openings [share of the full stroke] of the P-A and B-T lands (the first) and of
    the P-B and A-T lands (the second) at spool ``position`` with ``lap`` (> 0 overlap)."""
    spool = min(max(position, -1.0), 1.0)
    return max(spool - lap, 0.0), max(-spool - lap, 0.0)


@jitable
def land_flow(
    opening: float, drop_pa: float, flow_gain: float, leakage: float, laminar_pa: float
) -> float:
    """Flow through one land [m^3/s] at ``opening`` [1] and pressure drop ``drop_pa`` [Pa]:
    the orifice ``K opening root(dp)`` and the leakage ``G dp`` (a closed land's root not
    taken: at any spool off its centre, two of the four lands are closed)."""
    if opening == 0.0:
        return leakage * drop_pa
    return flow_gain * opening * orifice_root(drop_pa, laminar_pa) + leakage * drop_pa


@jitable
def valve_flows(
    position: float,
    supply_pa: float,
    return_pa: float,
    port_a_pa: float,
    port_b_pa: float,
    flow_gain: float,
    lap: float,
    leakage: float,
    laminar_pa: float,
) -> tuple[float, float, float, float]:
    """The four land flows [m^3/s]: P to A, A to T, P to B, B to T."""
    forward, reverse = land_openings(position, lap)
    p_to_a = land_flow(forward, supply_pa - port_a_pa, flow_gain, leakage, laminar_pa)
    a_to_t = land_flow(reverse, port_a_pa - return_pa, flow_gain, leakage, laminar_pa)
    p_to_b = land_flow(reverse, supply_pa - port_b_pa, flow_gain, leakage, laminar_pa)
    b_to_t = land_flow(forward, port_b_pa - return_pa, flow_gain, leakage, laminar_pa)
    return p_to_a, a_to_t, p_to_b, b_to_t
