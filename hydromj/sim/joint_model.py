"""A vane joint's reduced model (the paper's eqs. 9-10) from its circuit's numbers: what the
impedance controller believes of any vane of a machine, on a spool valve or a jet pipe; and,
for a vane whose controller stands alone on its hinge, the hinge's mechanics as MuJoCo has
them, read as the elbow's nominal model reads its own."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from hydromj.bridge.blocks import unactuated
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


def hinge_reduced_model(
    model: mujoco.MjModel, data: mujoco.MjData, branch: Branch, supply: SupplyParams
) -> ReducedModel:
    """The reduced model of a vane on its hinge ``branch``, the hinge's mechanics read from
    MuJoCo at ``data``'s pose as :func:`~hydromj.sim.mechanics.link_mechanics` reads the
    elbow's: ``J_t`` the hinge's diagonal of ``M(q)`` plus a folded rotor's inertia; ``b_t``
    the hinge's damping, the rotor's and the seal's viscous friction; ``F_c`` the hinge's
    ``frictionloss`` and the seal's Coulomb friction (smoothed at the seal's speed where the
    seal has friction, else at the model's default); gravity ``W_t sin(θ − θ_g)``, the
    torque the hinge feels turning alone, the other joints where ``data`` has them (MuJoCo's
    bias force at zero speed is a sinusoid of a hinge's own angle: two poses give it). The
    valve's and oil's numbers are :func:`joint_reduced_model`'s. For the elbow declared as a
    circuit it is the elbow's own nominal model, field for field (a test holds it)."""
    joint = int(model.actuator_trnid[branch.member.actuator_id, 0])
    qpos_adr, dof = int(model.jnt_qposadr[joint]), int(model.jnt_dofadr[joint])
    still = unactuated(model)
    pose = mujoco.MjData(still)
    pose.qpos[:] = data.qpos
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_forward(still, pose)
    mujoco.mj_fullM(still, pose, mass)
    bias = []
    for angle in (0.5 * math.pi, 0.0):
        pose.qpos[qpos_adr] = angle
        mujoco.mj_forward(still, pose)
        bias.append(float(pose.qfrc_bias[dof]))
    along, across = bias  # W_t cos θ_g and -W_t sin θ_g: bias(θ) = W_t sin(θ − θ_g)
    vane, rotor = branch.actuator, branch.rotor
    hydraulic = joint_reduced_model(branch, supply, float(mass[dof, dof]))
    seal = vane.coulomb_friction_nm
    return dataclasses.replace(
        hydraulic,
        inertia_kg_m2=float(mass[dof, dof]) + (rotor.inertia_kg_m2 if rotor else 0.0),
        damping_nm_s_rad=float(model.dof_damping[dof])
        + (rotor.damping_nm_s_rad if rotor else 0.0)
        + vane.viscous_friction_nm_s_rad,
        friction_torque_nm=float(model.dof_frictionloss[dof]) + seal,
        friction_smoothing_rad_s=vane.friction_speed_rad_s
        if seal > 0.0
        else _default("friction_smoothing_rad_s"),
        gravity_torque_nm=math.hypot(along, across),
        gravity_angle_rad=math.atan2(-across, along),
    )


def _default(field: str) -> float:
    """A :class:`ReducedModel` field's default."""
    return next(f.default for f in dataclasses.fields(ReducedModel) if f.name == field)
