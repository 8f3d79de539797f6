"""A double-acting, single-rod cylinder (:class:`~hydromj.circuit_params.CylinderParams`):
chamber volumes, the force on the rod and the end stops. Pure functions of floats.

Chamber 1 (cap side, area ``A1``) grows with the extension ``x``, chamber 2 (rod side,
``A2``) shrinks: ``V1 = V01 + A1 x``, ``V2 = V02 + A2 (stroke - x)``. The rod's force,
pushing it out: ``P1 A1 - P2 A2 - P_atm (A1 - A2)`` (absolute pressures; the atmosphere acts
on the rod's outer end), less the seal friction ``F_c tanh(v / v_s) + b v``, plus the end
stops: beyond either end a stiff spring and, while pressed in, a damper (never pulling).
"""

from __future__ import annotations

import math

from hydromj.hydraulics.fluid import ATMOSPHERIC_PRESSURE_PA
from hydromj.hydraulics.jit import jitable


@jitable
def chamber_volumes(
    extension_m: float,
    cap_area: float,
    rod_area: float,
    stroke: float,
    cap_dead: float,
    rod_dead: float,
) -> tuple[float, float]:
    """``V1, V2`` [m^3] at extension ``extension_m`` [m]."""
    return cap_dead + cap_area * extension_m, rod_dead + rod_area * (stroke - extension_m)


@jitable
def pressure_force(cap_pa: float, rod_pa: float, cap_area: float, rod_area: float) -> float:
    """``P1 A1 - P2 A2 - P_atm (A1 - A2)`` [N]: the pressures' push on the rod."""
    return cap_pa * cap_area - rod_pa * rod_area - ATMOSPHERIC_PRESSURE_PA * (cap_area - rod_area)


@jitable
def friction_force(rate_m_s: float, coulomb_n: float, viscous: float, velocity_m_s: float) -> float:
    """The seal's friction [N], along the motion: ``F_c tanh(v / v_s) + b v`` (no ``tanh``
    taken where ``F_c`` is 0: a vane whose dry friction is its hinge's, every step)."""
    if coulomb_n == 0.0:
        return viscous * rate_m_s
    return coulomb_n * math.tanh(rate_m_s / velocity_m_s) + viscous * rate_m_s


@jitable
def end_stop_force(
    extension_m: float, rate_m_s: float, stroke: float, stiffness: float, damping: float
) -> float:
    """The end stops' force [N], pushing back in range: ``k`` times the depth beyond either
    end, with damping while pressed further in; zero in range and never pulling."""
    if extension_m < 0.0:
        return max(-stiffness * extension_m - damping * rate_m_s, 0.0)
    if extension_m > stroke:
        return min(-stiffness * (extension_m - stroke) - damping * rate_m_s, 0.0)
    return 0.0


@jitable
def friction_slope(rate_m_s: float, coulomb_n: float, viscous: float, velocity_m_s: float) -> float:
    """d(:func:`friction_force`)/dv [N·s/m]."""
    if coulomb_n == 0.0:
        return viscous
    t = math.tanh(rate_m_s / velocity_m_s)
    return coulomb_n * (1.0 - t * t) / velocity_m_s + viscous


@jitable
def end_stop_slopes(
    extension_m: float, rate_m_s: float, stroke: float, stiffness: float, damping: float
) -> tuple[float, float]:
    """d(:func:`end_stop_force`)/dx [N/m] and /dv [N·s/m]: the side the state is on."""
    if extension_m < 0.0 and -stiffness * extension_m - damping * rate_m_s > 0.0:
        return -stiffness, -damping
    if extension_m > stroke and -stiffness * (extension_m - stroke) - damping * rate_m_s < 0.0:
        return -stiffness, -damping
    return 0.0, 0.0
