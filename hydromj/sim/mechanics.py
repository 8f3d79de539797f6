"""The mechanical parameters of a scene's joint, read from the compiled MuJoCo model."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from hydromj.params import param
from hydromj.sim.scene import Scene


@dataclasses.dataclass(frozen=True)
class LinkMechanics:
    """What the MJCF says about vane, shaft and link (for reduced models and references)."""

    link_inertia_kg_m2: float = param(0.0, "kg·m^2", 0, 1e6, "mass matrix, elbow diagonal")
    vane_inertia_kg_m2: float = param(0.0, "kg·m^2", 0, 1e6, "mass matrix, vane diagonal")
    gravity_torque_nm: float = param(0.0, "N·m", 0, 1e6, "W = m g l_c: bias at theta = pi/2")
    vane_damping_nm_s_rad: float = param(0.0, "N·m·s/rad", 0, 1e6, "vane joint damping")
    link_damping_nm_s_rad: float = param(0.0, "N·m·s/rad", 0, 1e6, "elbow joint damping")
    vane_friction_nm: float = param(0.0, "N·m", 0, 1e6, "vane joint frictionloss (Coulomb)")
    shaft_stiffness_nm_rad: float = param(0.0, "N·m/rad", 0, 1e12, "shaft tendon stiffness")
    shaft_damping_nm_s_rad: float = param(0.0, "N·m·s/rad", 0, 1e6, "shaft tendon damping")


def link_mechanics(scene: Scene) -> LinkMechanics:
    """Inertias, gravity torque amplitude, damping, friction and shaft of the scene."""
    m = scene.model
    d = mujoco.MjData(m)
    vane = scene.actuator.dof_adr
    elbow = scene.elbow_dof_adr
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_forward(m, d)
    mujoco.mj_fullM(m, d, full)
    d.qpos[scene.elbow_qpos_adr] = np.pi / 2
    mujoco.mj_forward(m, d)
    gravity = float(d.qfrc_bias[elbow])
    shaft = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, "shaft")
    return LinkMechanics(
        link_inertia_kg_m2=float(full[elbow, elbow]),
        vane_inertia_kg_m2=float(full[vane, vane]),
        gravity_torque_nm=gravity,
        vane_damping_nm_s_rad=float(m.dof_damping[vane]),
        link_damping_nm_s_rad=float(m.dof_damping[elbow]) if elbow != vane else 0.0,
        vane_friction_nm=float(m.dof_frictionloss[vane]),
        shaft_stiffness_nm_rad=float(m.tendon_stiffness[shaft]) if shaft >= 0 else 0.0,
        shaft_damping_nm_s_rad=float(m.tendon_damping[shaft]) if shaft >= 0 else 0.0,
    )
