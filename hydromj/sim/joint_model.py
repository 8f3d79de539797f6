"""A vane joint's reduced model (the paper's eqs. 9-10) from its circuit's numbers: what the
impedance controller believes of any vane of a machine, on a spool valve or a jet pipe."""

from __future__ import annotations

import math

from hydromj.bridge.circuit_blocks import Branch
from hydromj.circuit_params import SupplyParams
from hydromj.control.reduced_model import ReducedModel
from hydromj.hydraulics.fluid import bulk_modulus
from hydromj.hydraulics.steady_state import (
    load_leakage_m3_s_pa,
    valve_flow_gain,
    working_bulk_modulus_pa,
)


def joint_reduced_model(
    branch: Branch, supply: SupplyParams, inertia_kg_m2: float, friction_scale: float = 1.0
) -> ReducedModel:
    """A vane joint's reduced model (eqs. 9-10) from its circuit's numbers: the ideal
    critical-centre valve ``Q_L = K i/i_r sqrt((ΔP - P_L)/2)`` (a land's flow gain ``K``, two
    lands in series), ``V_t`` both chambers, β at the mid pressure, ``R_v`` the vane's
    cross-port leakage plus one land's (the null leakage's slope in ``P_L``), the seals'
    viscous and Coulomb friction; ``inertia_kg_m2`` is a diagonal of ``M(q)``, for the
    design rule (the controller's feed-forward takes ``M(q)`` itself). A jet-pipe valve's
    as the elbow's (:func:`~hydromj.sim.mechanics.nominal_reduced_model`): ``K`` fitted to
    its no-load flows, ``R_v`` plus its null spill, β at its null pressure. No gravity term:
    the joint's gravity depends on the joints before it."""
    vane, valve = branch.actuator, branch.valve
    drop = supply.supply_pressure_pa - supply.return_pressure_pa
    middle = 0.5 * (supply.supply_pressure_pa + supply.return_pressure_pa)
    if valve.kind == "jet_pipe":  # the elbow's: fitted to the valve's own flows
        elbow = valve.hydraulic_params(supply, vane)
        gain = valve_flow_gain(elbow)
        bulk = working_bulk_modulus_pa(elbow)
        leakage = load_leakage_m3_s_pa(elbow, gain)
    else:
        gain = valve.flow_gain / (valve.rated_current_a * math.sqrt(2.0))
        bulk = bulk_modulus(middle, supply.bulk_modulus_pa, supply.entrained_air_fraction)
        leakage = vane.leakage_m3_per_s_pa + valve.land_leakage_m3_s_pa
    return ReducedModel(
        inertia_kg_m2=inertia_kg_m2,
        damping_nm_s_rad=vane.viscous_friction_nm_s_rad * friction_scale,
        gravity_torque_nm=0.0,
        friction_torque_nm=vane.coulomb_friction_nm * friction_scale,
        displacement_m3_per_rad=vane.displacement_m3_per_rad,
        total_volume_m3=2.0 * vane.chamber_volume_m3,
        bulk_modulus_pa=bulk,
        leakage_m3_per_s_pa=leakage,
        pressure_drop_pa=drop,
        flow_gain_m3_s_a_sqrt_pa=gain,
        friction_smoothing_rad_s=vane.friction_speed_rad_s,
    )
