"""The controller's reduced model of a single-rod cylinder on a 4-way valve: the paper's
eqs. 7 and 9 taken from its symmetric vane to a cylinder whose areas differ (``A1 > A2``),
in the cap side's terms, as the differential cylinder is reduced in Jelali and Kroll,
*Hydraulic Servo-systems* (Springer, 2003).

With ``α = A2 / A1`` and the load pressure ``p_L = F_p / A1`` [Pa], where
``F_p = P1 A1 − P2 A2 − P_atm (A1 − A2)`` is the pressures' push on the rod (absolute
pressures, the atmosphere on the rod's outer end, as the plant's :mod:`~hydromj.hydraulics.
cylinder`), and ``p* = P1 − α P2 = p_L + P_atm (1 − α)``:

- **Valve** (critical centre, each open land ``K_i i √Δp``): while the flows keep their
  steady ratio ``Q2 = −α Q1`` the chambers sit at ``P2 − P_R = α² (P_S − P1)`` extending
  and ``P_S − P2 = α² (P1 − P_R)`` retracting, so the cap side's metered flow is

      i ≥ 0:  Q1 = K_i i √((P_S − α P_R − p*) / (1 + α³))
      i < 0:  Q1 = K_i i √((p* + α P_S − P_R) / (1 + α³))

  (``α = 1``: eq. 7's ``K i √(ΔP − sgn(i) P_L)`` with the gain of two lands in series).
- **Chambers** (eq. 9's analogue): ``Q1 = A1 v + C(x) ṗ_L − Λ``, with the capacitance seen
  from the cap side ``C(x) = 1 / (β (1/V1 + α²/V2))``, ``V1 = V01 + A1 x``,
  ``V2 = V02 + A2 (s − x)`` (``α = 1``, ``V1 = V2 = V_t/2``: eq. 9's ``V_t / (4β)``), and
  ``Λ = (L1/V1 − α L2/V2) / (1/V1 + α²/V2)`` what the leaks add to the cap side: ``L1, L2``
  the valve's land leakage ``G (P_S + P_R − 2P)`` into each chamber less (plus) the
  piston's ``G_p (P1 − P2)``, at the steady pressures above.
- **Rod** (eq. 10's seal term): ``F_c tanh(v / v_s) + b v`` against the motion. The mass the
  rod moves is the machine's (a slide's mass, or a hinge's inertia through its lever arm):
  :func:`reduced_rhs` takes it as an argument.

The spool's own lag is not in the model (the paper neglects the servovalve's dynamics in
eq. 7 too). **Square-root guard**: as eq. 22's, the root's argument is floored at
``sqrt_guard_fraction (P_S − P_R) / (1 + α³)``, so the feed-forward stays finite where the
motion asks for a pressure the supply cannot give, and the current limit bounds it.
"""

from __future__ import annotations

import dataclasses
import functools
import math

from hydromj.circuit_params import CylinderParams, SpoolValveParams, SupplyParams
from hydromj.errors import ParameterError
from hydromj.hydraulics.fluid import ATMOSPHERIC_PRESSURE_PA, bulk_modulus
from hydromj.hydraulics.jit import jitable
from hydromj.params import param, validate

_REQUIRED = dataclasses.MISSING


@dataclasses.dataclass(frozen=True)
class CylinderReducedModel:
    """A cylinder, its valve and its supply as the controller believes them; build the
    nominal set from the circuit's numbers with :meth:`from_circuit` and ``replace`` fields
    to study model mismatch."""

    cap_area_m2: float = param(_REQUIRED, "m^2", 1e-8, 10.0, "A1: the bore's area")
    rod_area_m2: float = param(_REQUIRED, "m^2", 1e-8, 10.0, "A2: the annulus around the rod")
    stroke_m: float = param(_REQUIRED, "m", 1e-3, 20.0, "full travel from retracted")
    cap_dead_volume_m3: float = param(_REQUIRED, "m^3", 1e-8, 1.0, "V01: hose and clearance")
    rod_dead_volume_m3: float = param(_REQUIRED, "m^3", 1e-8, 1.0, "V02: hose and clearance")
    bulk_modulus_pa: float = param(_REQUIRED, "Pa", 1e6, 1e11, "beta at the working pressure")
    piston_leakage_m3_s_pa: float = param(
        _REQUIRED, "m^3/(s·Pa)", 0.0, 1e-9, "G_p: across the piston, cap to rod side"
    )
    land_leakage_m3_s_pa: float = param(
        _REQUIRED, "m^3/(s·Pa)", 0.0, 1e-8, "G: each land's laminar leakage"
    )
    supply_pressure_pa: float = param(_REQUIRED, "Pa", 1e5, 1e8, "P_S (absolute)")
    return_pressure_pa: float = param(_REQUIRED, "Pa", 0.0, 1e7, "P_R (absolute)")
    flow_gain_m3_s_a_sqrt_pa: float = param(
        _REQUIRED, "m^3/(s·A·Pa^0.5)", 1e-15, 1e3, "K_i of one open land: K i sqrt(dP)"
    )
    coulomb_friction_n: float = param(_REQUIRED, "N", 0.0, 1e7, "F_c of the seal")
    viscous_friction_n_s_m: float = param(_REQUIRED, "N·s/m", 0.0, 1e9, "b of the seal")
    friction_velocity_m_s: float = param(
        0.005, "m/s", 1e-6, 1.0, "v_s of the smooth sign tanh(v / v_s) of the seal's friction"
    )
    sqrt_guard_fraction: float = param(
        0.05, "1", 1e-6, 1.0, "floor of the valve root's argument, share of (P_S - P_R)/(1 + a^3)"
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.rod_area_m2 > self.cap_area_m2:
            raise ParameterError(
                f"CylinderReducedModel.rod_area_m2 must not exceed cap_area_m2 "
                f"({self.rod_area_m2:g} > {self.cap_area_m2:g} m^2)"
            )

    @classmethod
    def from_circuit(
        cls, cylinder: CylinderParams, valve: SpoolValveParams, supply: SupplyParams
    ) -> CylinderReducedModel:
        """The nominal model of a circuit's spool-valve branch: its numbers as the plant has
        them, the bulk modulus the oil has at the middle of the supply's span."""
        working_pa = 0.5 * (supply.supply_pressure_pa + supply.return_pressure_pa)
        return cls(
            cap_area_m2=cylinder.cap_area_m2,
            rod_area_m2=cylinder.rod_area_m2,
            stroke_m=cylinder.stroke_m,
            cap_dead_volume_m3=cylinder.cap_dead_volume_m3,
            rod_dead_volume_m3=cylinder.rod_dead_volume_m3,
            bulk_modulus_pa=bulk_modulus(
                working_pa, supply.bulk_modulus_pa, supply.entrained_air_fraction
            ),
            piston_leakage_m3_s_pa=cylinder.piston_leakage_m3_s_pa,
            land_leakage_m3_s_pa=valve.land_leakage_m3_s_pa,
            supply_pressure_pa=supply.supply_pressure_pa,
            return_pressure_pa=supply.return_pressure_pa,
            flow_gain_m3_s_a_sqrt_pa=valve.flow_gain / valve.rated_current_a,
            coulomb_friction_n=cylinder.coulomb_friction_n,
            viscous_friction_n_s_m=cylinder.viscous_friction_n_s_m,
            friction_velocity_m_s=cylinder.friction_velocity_m_s,
        )

    @property
    def area_ratio(self) -> float:
        """α = A2 / A1 [1]."""
        return self.rod_area_m2 / self.cap_area_m2

    @functools.cached_property
    def vector(self) -> tuple[float, ...]:
        """The model as the flat row the array functions read (``C_*`` indices, SI)."""
        return (
            self.cap_area_m2,
            self.area_ratio,
            self.stroke_m,
            self.cap_dead_volume_m3,
            self.rod_dead_volume_m3,
            self.bulk_modulus_pa,
            self.piston_leakage_m3_s_pa,
            self.land_leakage_m3_s_pa,
            self.supply_pressure_pa,
            self.return_pressure_pa,
            self.flow_gain_m3_s_a_sqrt_pa,
            self.coulomb_friction_n,
            self.viscous_friction_n_s_m,
            self.friction_velocity_m_s,
            self.sqrt_guard_fraction,
        )


# Where each parameter sits in CylinderReducedModel.vector.
C_CAP_AREA, C_RATIO, C_STROKE, C_CAP_DEAD, C_ROD_DEAD, C_BULK = range(6)
C_PISTON_LEAK, C_LAND_LEAK, C_SUPPLY, C_RETURN, C_FLOW_GAIN = range(6, 11)
C_COULOMB, C_VISCOUS, C_SMOOTHING, C_GUARD = range(11, 15)
C_SIZE = 15


# The array functions: ``r`` is CylinderReducedModel.vector (a tuple) on the plain path and
# an array's slice on the compiled one; the same code runs both ways.
@jitable
def load_pressure_of(r, cap_pa, rod_pa):
    """``p_L = F_p / A1`` [Pa] at the chambers' absolute pressures [Pa]."""
    ratio = r[C_RATIO]
    return cap_pa - ratio * rod_pa - ATMOSPHERIC_PRESSURE_PA * (1.0 - ratio)


@jitable
def seal_friction(r, rate_m_s):
    """The seal's friction [N] along the motion: ``F_c tanh(v / v_s) + b v``."""
    return r[C_COULOMB] * math.tanh(rate_m_s / r[C_SMOOTHING]) + r[C_VISCOUS] * rate_m_s


@jitable
def load_pressure_for(r, force_n, rate_m_s):
    """``p_L`` [Pa] that pushes the rod with the net force ``force_n`` [N] while it moves at
    ``rate_m_s`` [m/s] (what the seal takes added)."""
    return (force_n + seal_friction(r, rate_m_s)) / r[C_CAP_AREA]


@jitable
def steady_pressures(r, load_pressure_pa, extending):
    """``(P1, P2)`` [Pa] where the flows keep their steady ratio at ``p_L``: extending
    ``P2 − P_R = α² (P_S − P1)``, retracting ``P_S − P2 = α² (P1 − P_R)``."""
    ratio = r[C_RATIO]
    supply, tank = r[C_SUPPLY], r[C_RETURN]
    star = load_pressure_pa + ATMOSPHERIC_PRESSURE_PA * (1.0 - ratio)
    cube = ratio * ratio * ratio
    if extending:
        cap = (star + ratio * tank + cube * supply) / (1.0 + cube)
        return cap, tank + ratio * ratio * (supply - cap)
    cap = (star + ratio * supply + cube * tank) / (1.0 + cube)
    return cap, supply - ratio * ratio * (cap - tank)


@jitable
def valve_root(r, load_pressure_pa, extending):
    """``√(…)`` of the valve's law [Pa^0.5] (floored at the guard) at ``p_L``."""
    ratio = r[C_RATIO]
    supply, tank = r[C_SUPPLY], r[C_RETURN]
    star = load_pressure_pa + ATMOSPHERIC_PRESSURE_PA * (1.0 - ratio)
    cube = ratio * ratio * ratio
    if extending:
        argument = (supply - ratio * tank - star) / (1.0 + cube)
    else:
        argument = (star + ratio * supply - tank) / (1.0 + cube)
    floor = r[C_GUARD] * (supply - tank) / (1.0 + cube)
    return math.sqrt(max(argument, floor))


@jitable
def volumes(r, extension_m):
    """``(V1, V2)`` [m^3] at extension ``extension_m`` [m]."""
    cap_volume = r[C_CAP_DEAD] + r[C_CAP_AREA] * extension_m
    rod_volume = r[C_ROD_DEAD] + r[C_RATIO] * r[C_CAP_AREA] * (r[C_STROKE] - extension_m)
    return cap_volume, rod_volume


@jitable
def capacitance(r, extension_m):
    """``C(x) = 1 / (β (1/V1 + α²/V2))`` [m^3/Pa]: the cap side's flow per load-pressure
    rate at extension ``extension_m`` [m]."""
    cap_volume, rod_volume = volumes(r, extension_m)
    ratio = r[C_RATIO]
    return 1.0 / (r[C_BULK] * (1.0 / cap_volume + ratio * ratio / rod_volume))


@jitable
def leak_flow(r, extension_m, load_pressure_pa, extending):
    """``Λ`` [m^3/s]: what the valve's land leakage and the piston's add to the cap side's
    balance at ``p_L``, at the steady pressures of the direction ``extending``."""
    cap_pa, rod_pa = steady_pressures(r, load_pressure_pa, extending)
    land, piston = r[C_LAND_LEAK], r[C_PISTON_LEAK]
    span = r[C_SUPPLY] + r[C_RETURN]
    across = piston * (cap_pa - rod_pa)
    into_cap = land * (span - 2.0 * cap_pa) - across
    into_rod = land * (span - 2.0 * rod_pa) + across
    cap_volume, rod_volume = volumes(r, extension_m)
    ratio = r[C_RATIO]
    return (into_cap / cap_volume - ratio * into_rod / rod_volume) / (
        1.0 / cap_volume + ratio * ratio / rod_volume
    )


@jitable
def flow_for(r, extension_m, rate_m_s, load_pressure_pa, load_pressure_rate_pa_s):
    """The valve's metered flow into the cap side [m^3/s] that moves the rod at
    ``rate_m_s`` [m/s] while ``p_L`` changes at ``load_pressure_rate_pa_s`` [Pa/s]:
    ``A1 v + C(x) ṗ_L − Λ`` (``Λ`` of the direction ``A1 v + C ṗ_L`` asks for)."""
    asked = r[C_CAP_AREA] * rate_m_s + capacitance(r, extension_m) * load_pressure_rate_pa_s
    return asked - leak_flow(r, extension_m, load_pressure_pa, asked >= 0.0)


@jitable
def current_for(r, cap_flow_m3_s, load_pressure_pa):
    """The valve current [A] that meters ``cap_flow_m3_s`` [m^3/s] into the cap side at
    ``p_L`` (the feed-forward; the root guarded, the current not limited)."""
    extending = cap_flow_m3_s >= 0.0
    return cap_flow_m3_s / (r[C_FLOW_GAIN] * valve_root(r, load_pressure_pa, extending))


@jitable
def valve_flow(r, current_a, load_pressure_pa):
    """The cap side's metered flow [m^3/s] at ``current_a`` [A] and ``p_L`` (the root's
    argument floored at 0, not at the guard: a pressure the supply cannot give stops it)."""
    ratio = r[C_RATIO]
    supply, tank = r[C_SUPPLY], r[C_RETURN]
    star = load_pressure_pa + ATMOSPHERIC_PRESSURE_PA * (1.0 - ratio)
    cube = ratio * ratio * ratio
    if current_a >= 0.0:
        argument = (supply - ratio * tank - star) / (1.0 + cube)
    else:
        argument = (star + ratio * supply - tank) / (1.0 + cube)
    return r[C_FLOW_GAIN] * current_a * math.sqrt(max(argument, 0.0))


def reduced_rhs(
    m: CylinderReducedModel,
    extension_m: float,
    rate_m_s: float,
    load_pressure_pa: float,
    current_a: float,
    mass_kg: float,
    force_n: float,
) -> tuple[float, float, float]:
    """``(ẋ, v̇, ṗ_L)`` of the reduced cylinder driven by ``current_a`` [A], its rod moving
    ``mass_kg`` [kg] against the external force ``force_n`` [N] (positive: pushing it out)."""
    r = m.vector
    acceleration = (
        r[C_CAP_AREA] * load_pressure_pa - seal_friction(r, rate_m_s) + force_n
    ) / mass_kg
    metered = valve_flow(r, current_a, load_pressure_pa)
    leak = leak_flow(r, extension_m, load_pressure_pa, current_a >= 0.0)
    pressure_rate = (metered + leak - r[C_CAP_AREA] * rate_m_s) / capacitance(r, extension_m)
    return rate_m_s, acceleration, pressure_rate
