"""The controller's reduced model of a single-rod cylinder on a 4-way valve: the paper's
eqs. 7 and 9 taken from its symmetric vane to a cylinder whose areas differ (``A1 > A2``),
in the cap side's terms, as the differential cylinder is reduced in Jelali and Kroll,
*Hydraulic Servo-systems* (Springer, 2003).

With ``α = A2 / A1`` and the load pressure ``p_L = F_p / A1`` [Pa], where
``F_p = P1 A1 − P2 A2 − P_atm (A1 − A2)`` is the pressures' push on the rod (absolute
pressures, the atmosphere on the rod's outer end, as the plant's :mod:`~hydromj.hydraulics.
cylinder`):

- **Valve, per direction** (critical centre; each open land ``K_i i √Δp``): extending
  (``i ≥ 0``) it meters ``Q1 = K_i i √(P_S − P1)`` into the cap side from supply and
  ``K_i i √(P2 − P_R)`` out of the rod side to return; retracting, ``K_i |i| √(P1 − P_R)``
  out of the cap side and ``K_i |i| √(P_S − P2)`` into the rod side.
- **Chambers**: ``(V1/β) Ṗ1 = Q1 + L1 − A1 v``, ``(V2/β) Ṗ2 = Q2 + L2 + A2 v`` with
  ``V1 = V01 + A1 x``, ``V2 = V02 + A2 (s − x)``; ``L1, L2`` the valve's land leakage
  ``G (P_S + P_R − 2P)`` into each chamber less (plus) the piston's ``G_p (P1 − P2)``. So
  ``ṗ_L = Ṗ1 − α Ṗ2 = β [K_i i g + (L1/V1 − α L2/V2) − A1 v (1/V1 + α²/V2)]`` with the
  valve's gain ``g = √(P_S − P1)/V1 + α √(P2 − P_R)/V2`` extending
  (``√(P1 − P_R)/V1 + α √(P_S − P2)/V2`` retracting): :func:`load_pressure_rate`.
  Where the flows keep their steady ratio ``Q2 = −α Q1`` (a rod moving steadily) the
  chambers split as ``P2 − P_R = α² (P_S − P1)`` extending and ``P_S − P2 = α² (P1 − P_R)``
  retracting (:func:`steady_pressures`), and this is eq. 9 in the cap side's terms,
  ``Q1 = A1 v + C(x) ṗ_L − Λ``, with the capacitance ``C(x) = 1 / (β (1/V1 + α²/V2))``
  (``α = 1``, ``V1 = V2 = V_t/2``: eq. 9's ``V_t / (4β)``) and the valve's steady law

      i ≥ 0:  Q1 = K_i i √((P_S − α P_R − p*) / (1 + α³))
      i < 0:  Q1 = K_i i √((p* + α P_S − P_R) / (1 + α³)),   p* = P1 − α P2

  (:func:`valve_flow`; ``α = 1``: eq. 7's ``K i √(ΔP − sgn(i) P_L)``, two lands in series).
- **Rod** (eq. 10's seal term): ``F_c tanh(v / v_s) + b v`` against the motion; the mass it
  moves is the machine's.

**The feed-forward** (eq. 22's analogue, :func:`current_at`) asks the current that gives the
reference's ``ṗ_L`` and rod speed at chamber pressures whose load pressure is the
reference's and whose split is the measured one (:func:`reference_chambers`): a cylinder at
rest is split by its leaks, not by the metered flows' steady ratio, and a feed-forward
that assumed the steady split let the boom drift by up to 9 mrad a second where this one
lets it drift 0.09 (measured, held at five poses). The spool's own lag is not in the model
(the paper neglects the servovalve's dynamics in eq. 7 too). **Square-root guard**: as eq.
22's, each land's drop in the gain is floored at ``sqrt_guard_fraction (P_S − P_R)``, so
the feed-forward stays finite where the motion asks for a pressure the supply cannot give,
and the current limit bounds it.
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
    retracted_length_m: float = param(
        0.0, "m", -100.0, 100.0, "the transmission's length fully retracted: x = length - this"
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
            retracted_length_m=cylinder.retracted_length_m,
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
            self.retracted_length_m,
        )


# Where each parameter sits in CylinderReducedModel.vector.
C_CAP_AREA, C_RATIO, C_STROKE, C_CAP_DEAD, C_ROD_DEAD, C_BULK = range(6)
C_PISTON_LEAK, C_LAND_LEAK, C_SUPPLY, C_RETURN, C_FLOW_GAIN = range(6, 11)
C_COULOMB, C_VISCOUS, C_SMOOTHING, C_GUARD, C_RETRACTED = range(11, 16)
C_SIZE = 16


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
def seal_friction_rate(r, rate_m_s, acceleration_m_s2):
    """d/dt of :func:`seal_friction` [N/s]: ``(F_c / (v_s cosh²(v / v_s)) + b) a`` (the
    Coulomb part 0 where cosh would overflow; it is 0 to rounding well before)."""
    slip = rate_m_s / r[C_SMOOTHING]
    viscous = r[C_VISCOUS] * acceleration_m_s2
    if abs(slip) >= 300.0:
        return viscous
    cosh = math.cosh(slip)  # squared as a product: numba and Python then agree bitwise
    return (r[C_COULOMB] * acceleration_m_s2 / r[C_SMOOTHING]) / (cosh * cosh) + viscous


@jitable
def load_pressure_for(r, force_n, rate_m_s):
    """``p_L`` [Pa] that pushes the rod with the net force ``force_n`` [N] while it moves at
    ``rate_m_s`` [m/s] (what the seal takes added)."""
    return (force_n + seal_friction(r, rate_m_s)) / r[C_CAP_AREA]


@jitable
def hinge_load_pressure(r, torque_nm, lever_m, joint_rate_rad_s):
    """``p_L`` [Pa] that turns a hinge with the torque ``torque_nm`` [N·m] through the lever
    arm ``lever_m`` [m/rad] (``τ = ρ F``) while it turns at ``joint_rate_rad_s`` (the rod at
    ``ρ q̇``)."""
    return load_pressure_for(r, torque_nm / lever_m, lever_m * joint_rate_rad_s)


@jitable
def hinge_load_pressure_rate(
    r, torque_nm, torque_rate_nm_s, lever_m, lever_rate_m_s, joint_rate_rad_s, joint_acc_rad_s2
):
    """d/dt of :func:`hinge_load_pressure` [Pa/s] along the motion: the force
    ``F = τ / ρ`` changes at ``(τ̇ ρ − τ ρ̇) / ρ²`` and the seal's friction with the rod's
    acceleration ``ρ̇ q̇ + ρ q̈``."""
    force_rate = (torque_rate_nm_s * lever_m - torque_nm * lever_rate_m_s) / (lever_m * lever_m)
    rod_rate = lever_m * joint_rate_rad_s
    rod_acceleration = lever_rate_m_s * joint_rate_rad_s + lever_m * joint_acc_rad_s2
    return (force_rate + seal_friction_rate(r, rod_rate, rod_acceleration)) / r[C_CAP_AREA]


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
def reference_chambers(r, load_pressure_pa, cap_pa, rod_pa):
    """The chamber pressures [Pa] nearest the measured ``cap_pa``, ``rod_pa`` whose load
    pressure is ``load_pressure_pa``: moved along ``(1, −α)``, the split kept."""
    ratio = r[C_RATIO]
    shift = (load_pressure_pa - load_pressure_of(r, cap_pa, rod_pa)) / (1.0 + ratio * ratio)
    return cap_pa + shift, rod_pa - ratio * shift


@jitable
def volumes(r, extension_m):
    """``(V1, V2)`` [m^3] at extension ``extension_m`` [m]."""
    cap_volume = r[C_CAP_DEAD] + r[C_CAP_AREA] * extension_m
    rod_volume = r[C_ROD_DEAD] + r[C_RATIO] * r[C_CAP_AREA] * (r[C_STROKE] - extension_m)
    return cap_volume, rod_volume


@jitable
def capacitance(r, extension_m):
    """``C(x) = 1 / (β (1/V1 + α²/V2))`` [m^3/Pa]: the cap side's flow per load-pressure
    rate at extension ``extension_m`` [m] where the flows keep their steady ratio."""
    cap_volume, rod_volume = volumes(r, extension_m)
    ratio = r[C_RATIO]
    return 1.0 / (r[C_BULK] * (1.0 / cap_volume + ratio * ratio / rod_volume))


@jitable
def leak_rate(r, extension_m, cap_pa, rod_pa):
    """``β (L1/V1 − α L2/V2)`` [Pa/s]: what the valve's land leakage and the piston's do to
    ``p_L`` at the chambers' pressures ``cap_pa``, ``rod_pa`` [Pa]."""
    land, piston = r[C_LAND_LEAK], r[C_PISTON_LEAK]
    span = r[C_SUPPLY] + r[C_RETURN]
    across = piston * (cap_pa - rod_pa)
    into_cap = land * (span - 2.0 * cap_pa) - across
    into_rod = land * (span - 2.0 * rod_pa) + across
    cap_volume, rod_volume = volumes(r, extension_m)
    return r[C_BULK] * (into_cap / cap_volume - r[C_RATIO] * into_rod / rod_volume)


@jitable
def metering_gain(r, extension_m, cap_pa, rod_pa, extending, floor_pa):
    """``β K_i g`` [Pa/(s·A)]: ``ṗ_L`` per ampere of the valve at the chambers' pressures,
    each land's drop floored at ``floor_pa`` [Pa] (0: none below 0)."""
    supply, tank = r[C_SUPPLY], r[C_RETURN]
    if extending:
        cap_drop, rod_drop = supply - cap_pa, rod_pa - tank
    else:
        cap_drop, rod_drop = cap_pa - tank, supply - rod_pa
    cap_root = math.sqrt(max(cap_drop, floor_pa))
    rod_root = math.sqrt(max(rod_drop, floor_pa))
    cap_volume, rod_volume = volumes(r, extension_m)
    gain = cap_root / cap_volume + r[C_RATIO] * rod_root / rod_volume
    return r[C_BULK] * r[C_FLOW_GAIN] * gain


@jitable
def load_pressure_rate(r, extension_m, rate_m_s, current_a, cap_pa, rod_pa):
    """``ṗ_L`` [Pa/s] of the chambers at ``cap_pa``, ``rod_pa`` [Pa], the rod moving at
    ``rate_m_s`` [m/s] and the valve at ``current_a`` [A]."""
    cap_volume, rod_volume = volumes(r, extension_m)
    ratio = r[C_RATIO]
    swept = r[C_BULK] * r[C_CAP_AREA] * rate_m_s * (1.0 / cap_volume + ratio * ratio / rod_volume)
    metered = current_a * metering_gain(r, extension_m, cap_pa, rod_pa, current_a >= 0.0, 0.0)
    return metered + leak_rate(r, extension_m, cap_pa, rod_pa) - swept


@jitable
def current_at(r, extension_m, rate_m_s, load_pressure_rate_pa_s, cap_pa, rod_pa):
    """The valve current [A] that gives ``ṗ_L = load_pressure_rate_pa_s`` [Pa/s] with the
    rod moving at ``rate_m_s`` [m/s] and the chambers at ``cap_pa``, ``rod_pa`` [Pa] (the
    feed-forward; the lands' drops guarded, the current not limited)."""
    cap_volume, rod_volume = volumes(r, extension_m)
    ratio = r[C_RATIO]
    swept = r[C_BULK] * r[C_CAP_AREA] * rate_m_s * (1.0 / cap_volume + ratio * ratio / rod_volume)
    needed = load_pressure_rate_pa_s + swept - leak_rate(r, extension_m, cap_pa, rod_pa)
    floor = r[C_GUARD] * (r[C_SUPPLY] - r[C_RETURN])
    gain = metering_gain(r, extension_m, cap_pa, rod_pa, needed >= 0.0, floor)
    return needed / gain


@jitable
def valve_flow(r, current_a, load_pressure_pa):
    """The valve's steady law: the cap side's metered flow [m^3/s] at ``current_a`` [A] and
    ``p_L`` with the chambers at their :func:`steady_pressures` (root at 0 below 0)."""
    ratio = r[C_RATIO]
    supply, tank = r[C_SUPPLY], r[C_RETURN]
    star = load_pressure_pa + ATMOSPHERIC_PRESSURE_PA * (1.0 - ratio)
    cube = ratio * ratio * ratio
    if current_a >= 0.0:
        argument = (supply - ratio * tank - star) / (1.0 + cube)
    else:
        argument = (star + ratio * supply - tank) / (1.0 + cube)
    return r[C_FLOW_GAIN] * current_a * math.sqrt(max(argument, 0.0))
