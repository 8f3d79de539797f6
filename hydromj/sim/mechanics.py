"""The mechanical parameters of a scene's joint, read from the compiled MuJoCo model."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from hydromj.bridge.blocks import unactuated
from hydromj.control.reduced_model import ReducedModel
from hydromj.hydraulics.steady_state import (
    load_leakage_m3_s_pa,
    valve_flow_gain,
    working_bulk_modulus_pa,
)
from hydromj.params import HydraulicParams, param
from hydromj.sim.scene import Scene


@dataclasses.dataclass(frozen=True)
class LinkMechanics:
    """What the MJCF says about vane, shaft and link (for reduced models and references):
    a folded actuator's rotor and shaft from its :class:`~hydromj.params.RotorParams`."""

    link_inertia_kg_m2: float = param(0.0, "kg·m^2", 0, 1e6, "mass matrix, elbow diagonal")
    vane_inertia_kg_m2: float = param(0.0, "kg·m^2", 0, 1e6, "mass matrix, vane diagonal")
    gravity_torque_nm: float = param(0.0, "N·m", 0, 1e6, "W = m g l_c: bias at theta = pi/2")
    vane_damping_nm_s_rad: float = param(0.0, "N·m·s/rad", 0, 1e6, "vane joint damping")
    link_damping_nm_s_rad: float = param(0.0, "N·m·s/rad", 0, 1e6, "elbow joint damping")
    friction_nm: float = param(0.0, "N·m", 0, 1e6, "vane + elbow frictionloss (Coulomb)")
    shaft_stiffness_nm_rad: float = param(0.0, "N·m/rad", 0, 1e12, "shaft tendon stiffness")
    shaft_damping_nm_s_rad: float = param(0.0, "N·m·s/rad", 0, 1e6, "shaft tendon damping")


def link_mechanics(scene: Scene) -> LinkMechanics:
    """Inertias, gravity torque amplitude, damping, friction and shaft of the scene."""
    m = unactuated(scene.model)
    d = mujoco.MjData(m)
    vane = scene.actuator.dof_adr
    elbow = scene.elbow_dof_adr
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_forward(m, d)
    mujoco.mj_fullM(m, d, full)
    d.qpos[scene.elbow_qpos_adr] = np.pi / 2
    mujoco.mj_forward(m, d)
    gravity = float(d.qfrc_bias[elbow])
    rotor = scene.actuator.rotor
    if rotor is not None:  # folded: the rotor and its shaft ride in the actuator's block
        return LinkMechanics(
            link_inertia_kg_m2=float(full[elbow, elbow]),
            vane_inertia_kg_m2=rotor.inertia_kg_m2,
            gravity_torque_nm=gravity,
            vane_damping_nm_s_rad=rotor.damping_nm_s_rad,
            link_damping_nm_s_rad=float(m.dof_damping[elbow]),
            friction_nm=float(m.dof_frictionloss[elbow]),
            shaft_stiffness_nm_rad=rotor.shaft_stiffness_nm_rad,
            shaft_damping_nm_s_rad=rotor.shaft_damping_nm_s_rad,
        )
    shaft = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "shaft")
    return LinkMechanics(
        link_inertia_kg_m2=float(full[elbow, elbow]),
        # One hinge (a rigid shaft): the whole inertia is the link's, counted once.
        vane_inertia_kg_m2=float(full[vane, vane]) if elbow != vane else 0.0,
        gravity_torque_nm=gravity,
        vane_damping_nm_s_rad=float(m.dof_damping[vane]),
        link_damping_nm_s_rad=float(m.dof_damping[elbow]) if elbow != vane else 0.0,
        friction_nm=float(m.dof_frictionloss[vane])
        + (float(m.dof_frictionloss[elbow]) if elbow != vane else 0.0),
        shaft_stiffness_nm_rad=float(m.tendon_stiffness[shaft]) if shaft >= 0 else 0.0,
        shaft_damping_nm_s_rad=float(m.tendon_damping[shaft]) if shaft >= 0 else 0.0,
    )


def nominal_reduced_model(scene: Scene, hydraulics: HydraulicParams | None = None) -> ReducedModel:
    """The reduced model (eqs. 9-10) that matches a scene's plant: inertia of vane and link
    on a rigid shaft, their viscous damping, the joints' Coulomb friction and gravity from the
    compiled MJCF; ``D_v``, ``V_t``,
    ``P_S - P_R`` from the hydraulics (default: the scene's), β at the null-point pressure,
    the valve flow gain fitted to the truth valve's no-load flow, and the leakage identified
    from its blocked pressure gain (R_v plus the valve's null spill)."""
    hp = hydraulics or scene.actuator.params
    mech = link_mechanics(scene)
    gain = valve_flow_gain(hp)
    return ReducedModel(
        inertia_kg_m2=mech.link_inertia_kg_m2 + mech.vane_inertia_kg_m2,
        damping_nm_s_rad=mech.link_damping_nm_s_rad + mech.vane_damping_nm_s_rad,
        gravity_torque_nm=mech.gravity_torque_nm,
        friction_torque_nm=mech.friction_nm,
        displacement_m3_per_rad=hp.displacement_m3_per_rad,
        total_volume_m3=hp.total_volume_m3,
        bulk_modulus_pa=working_bulk_modulus_pa(hp),
        leakage_m3_per_s_pa=load_leakage_m3_s_pa(hp, gain),
        pressure_drop_pa=hp.supply_pressure_pa - hp.return_pressure_pa,
        flow_gain_m3_s_a_sqrt_pa=gain,
    )
