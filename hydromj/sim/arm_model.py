"""The arm's controller's view of the arm, from MuJoCo: its nominal rigid-body model
(inverse dynamics, the task point's pose and Jacobian), the wrench the environment applies
to the tool as the wrist sensor tells it, and each joint's reduced hydraulic model from the
circuit's parameters."""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np

from hydromj.arm_params import NominalModelParams
from hydromj.bridge.circuit_blocks import Branch
from hydromj.circuit_params import SupplyParams
from hydromj.control.reduced_model import ReducedModel
from hydromj.hydraulics.fluid import bulk_modulus
from hydromj.sim.arm_scene import ArmScene


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` of two 3-vectors (numpy's ``cross`` costs ten times as much on these)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def pitch_of(rotation: np.ndarray) -> float:
    """The pitch [rad] about -y of a rotation matrix (3 × 3, or MuJoCo's 9 row-major) that
    turns about y alone: positive turns +x towards +z."""
    r = np.asarray(rotation).reshape(3, 3)
    return math.atan2(r[2, 0], r[0, 0])


class NominalArm:
    """The arm as its controller believes it: a private copy of the scene's compiled model
    with constraints, contacts and actuation off (rigid bodies, gravity, joint damping), its
    masses and inertias scaled by ``params.mass_scale``. Other bodies' joints (the
    environment's) stay at ``qpos0``."""

    def __init__(self, arm: ArmScene, params: NominalModelParams | None = None) -> None:
        self.params = params or NominalModelParams()
        model = copy.copy(arm.model)
        model.opt.disableflags |= (
            mujoco.mjtDisableBit.mjDSBL_CONSTRAINT | mujoco.mjtDisableBit.mjDSBL_ACTUATION
        )
        model.body_mass[:] *= self.params.mass_scale
        model.body_inertia[:] *= self.params.mass_scale
        model.body_subtreemass[:] *= self.params.mass_scale  # the tool's, in the wrench
        self.model, self.data = model, mujoco.MjData(model)
        self.dofs = np.array(arm.dofs, dtype=np.int64)
        self.qpos_adrs = np.array(arm.qpos_adrs, dtype=np.int64)
        self.dof_count = len(arm.dofs)
        self.task_site = arm.task_site
        self.sensor_site = arm.sensor_site
        self.tool_body = arm.tool_body
        self.accelerometer_site = arm.accelerometer_site
        self._tool_bodies = _subtree(model, arm.tool_body)
        self._posed: np.ndarray | None = None  # the q the data's kinematics are at
        self._com = False
        self._jp = np.zeros((3, model.nv))
        self._jr = np.zeros((3, model.nv))

    def _pose(self, q: np.ndarray, com: bool = False) -> None:
        """The data's kinematics (and, ``com``, its centres of mass) at ``q``: kept while
        ``q`` stays, so the several asks of a tick at the measured pose pay for one."""
        if self._posed is not None and (self._com or not com) and np.array_equal(q, self._posed):
            return
        d = self.data
        d.qpos[:] = self.model.qpos0
        d.qpos[self.qpos_adrs] = q
        mujoco.mj_kinematics(self.model, d)
        if com:
            mujoco.mj_comPos(self.model, d)
        self._posed, self._com = np.array(q, dtype=float), com

    def joint_inertias(self, q: np.ndarray) -> np.ndarray:
        """The diagonal of ``M(q)`` at the arm's joints [kg·m²]."""
        self._posed = None
        d = self.data
        d.qpos[:] = self.model.qpos0
        d.qpos[self.qpos_adrs] = q
        mujoco.mj_forward(self.model, d)
        full = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, d, full)
        return np.array([full[k, k] for k in self.dofs])

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``M(q) a + c(q, v) + g(q) - τ_passive`` [N·m] at the arm's joints (MuJoCo's
        ``mj_inverse`` with constraints off)."""
        self._posed = None  # mj_inverse moves the data's kinematics
        d = self.data
        d.qpos[:] = self.model.qpos0
        d.qpos[self.qpos_adrs] = q
        d.qvel[:] = 0.0
        d.qacc[:] = 0.0
        d.qvel[self.dofs] = v
        d.qacc[self.dofs] = a
        mujoco.mj_inverse(self.model, d)
        return d.qfrc_inverse[self.dofs].copy()

    def task_pose(self, q: np.ndarray) -> np.ndarray:
        """``(x [m], z [m], pitch [rad])`` of the task site at ``q``."""
        self._pose(q)
        position = self.data.site_xpos[self.task_site]
        return np.array([position[0], position[2], pitch_of(self.data.site_xmat[self.task_site])])

    def task_jacobian(self, q: np.ndarray) -> np.ndarray:
        """``∂(x, z, pitch)/∂q`` (3 × n) of the task site at ``q``."""
        self._pose(q, com=True)
        mujoco.mj_jacSite(self.model, self.data, self._jp, self._jr, self.task_site)
        cols = self.dofs
        return np.array([self._jp[0, cols], self._jp[2, cols], -self._jr[1, cols]])

    def _tool_inertia(self) -> np.ndarray:
        """The tool's (its subtree's, taken rigid) inertia about its centre of mass, in the
        world, at the data's pose [kg·m^2]."""
        m, d = self.model, self.data
        centre = d.subtree_com[self.tool_body]
        total = np.zeros((3, 3))
        for body in self._tool_bodies:
            frame = d.ximat[body].reshape(3, 3)
            r = d.xipos[body] - centre
            total += frame @ np.diag(m.body_inertia[body]) @ frame.T
            total += m.body_mass[body] * (r @ r * np.eye(3) - np.outer(r, r))
        return total

    def wrench_from_sensor(
        self,
        q: np.ndarray,
        force_site: np.ndarray,
        torque_site: np.ndarray,
        acceleration_site: np.ndarray | None = None,
        angular_acceleration: np.ndarray | None = None,
    ) -> np.ndarray:
        """The wrench the environment applies to the tool, at the task point, in the world:
        ``(F_x [N], F_z [N], M_pitch [N·m])``.

        The sensor reads what the wrist exerts on the tool (its subtree) in its site's frame,
        ``f`` and ``t``; the tool's own balance (Newton-Euler) gives
        ``F_env = m (a_c - g) - R f`` and, about the sensor site,
        ``M_env = -R t + r_c × m (a_c - g) + I_c α``, with the nominal tool's mass, centre of
        mass and inertia about it (the gyroscopic ``ω × I_c ω`` is zero for a spin about a
        principal axis, as in the pitch plane). ``a_c - g`` is what an accelerometer at the
        tool's centre of mass reads (``acceleration_site``, in its site's frame,
        :attr:`accelerometer_site`; without one the tool is taken at rest, its inertial force
        then read as a force from outside); ``α`` [rad/s^2] what a ``frameangacc`` on the
        tool reads, in the world (``angular_acceleration``; without one the spin's moment
        is read as a moment from outside)."""
        self._pose(q, com=True)
        m, d = self.model, self.data
        rotation = d.site_xmat[self.sensor_site].reshape(3, 3)
        mass = m.body_subtreemass[self.tool_body]
        if acceleration_site is None:
            inertial = -mass * m.opt.gravity
        else:
            frame = d.site_xmat[self.accelerometer_site].reshape(3, 3)
            inertial = mass * (frame @ acceleration_site)
        lever = d.subtree_com[self.tool_body] - d.site_xpos[self.sensor_site]
        force = inertial - rotation @ force_site
        moment = -rotation @ torque_site + _cross(lever, inertial)
        if angular_acceleration is not None:
            moment = moment + self._tool_inertia() @ angular_acceleration
        arm = d.site_xpos[self.task_site] - d.site_xpos[self.sensor_site]
        moment_task = moment - _cross(arm, force)
        return np.array([force[0], force[2], -moment_task[1]])


def _subtree(model: mujoco.MjModel, root: int) -> list[int]:
    """``root`` and every body below it (MuJoCo numbers a body after its parent)."""
    bodies = [root]
    for body in range(root + 1, model.nbody):
        if int(model.body_parentid[body]) in bodies:
            bodies.append(body)
    return bodies


def joint_reduced_model(
    branch: Branch, supply: SupplyParams, inertia_kg_m2: float, friction_scale: float = 1.0
) -> ReducedModel:
    """A vane joint's reduced model (eqs. 9-10) from its circuit's numbers: the ideal
    critical-centre valve ``Q_L = K i/i_r sqrt((ΔP - P_L)/2)`` (a land's flow gain ``K``, two
    lands in series), ``V_t`` both chambers, β at the mid pressure, ``R_v`` the vane's
    cross-port leakage plus one land's (the null leakage's slope in ``P_L``), the seals'
    viscous and Coulomb friction; ``inertia_kg_m2`` is a diagonal of ``M(q)``, for the
    design rule (the controller's feed-forward takes ``M(q)`` itself)."""
    vane, valve = branch.actuator, branch.valve
    drop = supply.supply_pressure_pa - supply.return_pressure_pa
    middle = 0.5 * (supply.supply_pressure_pa + supply.return_pressure_pa)
    return ReducedModel(
        inertia_kg_m2=inertia_kg_m2,
        damping_nm_s_rad=vane.viscous_friction_nm_s_rad * friction_scale,
        gravity_torque_nm=0.0,
        friction_torque_nm=vane.coulomb_friction_nm * friction_scale,
        displacement_m3_per_rad=vane.displacement_m3_per_rad,
        total_volume_m3=2.0 * vane.chamber_volume_m3,
        bulk_modulus_pa=bulk_modulus(middle, supply.bulk_modulus_pa, supply.entrained_air_fraction),
        leakage_m3_per_s_pa=vane.leakage_m3_per_s_pa + valve.land_leakage_m3_s_pa,
        pressure_drop_pa=drop,
        flow_gain_m3_s_a_sqrt_pa=valve.flow_gain / (valve.rated_current_a * math.sqrt(2.0)),
        friction_smoothing_rad_s=vane.friction_speed_rad_s,
    )
