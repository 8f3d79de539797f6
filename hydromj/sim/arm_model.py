"""The arm's controller's view of the arm, from MuJoCo: its nominal rigid-body model
(inverse dynamics, the task point's pose and Jacobian), the wrench the environment applies
to the tool as the wrist sensor tells it, and each joint's reduced hydraulic model from the
circuit's parameters."""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from hydromj.arm_params import NominalModelParams
from hydromj.bridge import nominal
from hydromj.control.task_space import KinematicsParams
from hydromj.sim.arm_scene import ArmScene


class NominalArm:
    """The arm as its controller believes it: a private copy of the scene's compiled model
    with constraints, contacts and actuation off (rigid bodies, gravity, joint damping), its
    masses and inertias scaled by ``params.mass_scale``. Other bodies' joints (the
    environment's) stay at ``qpos0``. Its methods run the jitable functions of
    :mod:`hydromj.bridge.nominal` on :attr:`arrays`, as the compiled loop does."""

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
        # without a wrist sensor its frame is the task point's (the wrench is not read)
        self.sensor_site = arm.sensor_site if arm.has_wrist_sensor else arm.task_site
        self.tool_body = arm.tool_body
        self.accelerometer_site = arm.accelerometer_site
        sites = (arm.task_site, self.sensor_site, arm.tool_body, arm.accelerometer_site)
        actuators = [b.member.actuator_id for b in arm.circuit.circuit.branches]
        self.arrays = nominal.nominal_arrays(
            model,
            self.data,
            self.dofs,
            self.qpos_adrs,
            sites,
            _subtree(model, arm.tool_body),
            actuators,
        )

    def joint_inertias(self, q: np.ndarray) -> np.ndarray:
        """The diagonal of ``M(q)`` at the arm's joints [kg·m²]."""
        d = self.data
        d.qpos[:] = self.model.qpos0
        d.qpos[self.qpos_adrs] = q
        mujoco.mj_forward(self.model, d)
        full = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, d, full)
        return np.array([full[k, k] for k in self.dofs])

    def levers(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each joint's actuator's moment arm (:func:`~hydromj.bridge.nominal.lever_arm`:
        [m/rad] for a cylinder, 1 for a vane) and length [m, or rad] at ``q``."""
        n = self.dof_count
        nominal.inverse_dynamics_into(
            self.arrays, _floats(q), np.zeros(n), np.zeros(n), np.empty(n)
        )
        arms = np.array([nominal.lever_arm(self.arrays, k) for k in range(n)])
        return arms, np.array([nominal.actuator_length(self.arrays, k) for k in range(n)])

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``M(q) a + c(q, v) + g(q) - τ_passive`` [N·m] at the arm's joints (MuJoCo's
        ``mj_inverse`` with constraints off)."""
        out = np.empty(self.dof_count)
        nominal.inverse_dynamics_into(self.arrays, _floats(q), _floats(v), _floats(a), out)
        return out

    def task_pose(self, q: np.ndarray) -> np.ndarray:
        """``(x [m], z [m], pitch [rad])`` of the task site at ``q``."""
        out = np.empty(3)
        nominal.task_pose_into(self.arrays, _floats(q), out)
        return out

    def task_jacobian(self, q: np.ndarray) -> np.ndarray:
        """``∂(x, z, pitch)/∂q`` (3 × n) of the task site at ``q``."""
        out = np.empty((3, self.dof_count))
        nominal.task_jacobian_into(self.arrays, _floats(q), out)
        return out

    def solve_pose(
        self, target: np.ndarray, start: np.ndarray, params: KinematicsParams
    ) -> np.ndarray:
        """The joint angles [rad] whose task pose is ``target``, by damped Newton steps from
        ``start``."""
        out = np.empty(self.dof_count)
        nominal.solve_pose_into(
            self.arrays,
            _floats(target),
            _floats(start),
            params.damping_m,
            params.singular_threshold_m,
            params.orientation_length_m,
            out,
        )
        return out

    def joint_motion(
        self,
        q: np.ndarray,
        task_rate: np.ndarray,
        task_acceleration: np.ndarray,
        task_jerk: np.ndarray,
        params: KinematicsParams,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``q̇, q̈, q⃛`` at ``q`` for the task motion (:func:`~hydromj.bridge.nominal.
        joint_motion_into`)."""
        out = np.empty((3, self.dof_count))
        motion = np.array([task_rate, task_acceleration, task_jerk], dtype=float)
        nominal.joint_motion_into(self.arrays, _floats(q), motion, kinematics_numbers(params), out)
        return out[0], out[1], out[2]

    def wrench_from_sensor(
        self,
        q: np.ndarray,
        force_site: np.ndarray,
        torque_site: np.ndarray,
        acceleration_site: np.ndarray | None = None,
        angular_acceleration: np.ndarray | None = None,
    ) -> np.ndarray:
        """The wrench the environment applies to the tool, at the task point, in the world:
        ``(F_x [N], F_z [N], M_pitch [N·m])`` (:func:`~hydromj.bridge.nominal.wrench_into`:
        without an accelerometer the tool is taken at rest, without an angular acceleration
        its spin's moment is read as a moment from outside)."""
        out = np.empty(3)
        zero = np.zeros(3)
        nominal.wrench_into(
            self.arrays,
            _floats(q),
            _floats(force_site),
            _floats(torque_site),
            zero if acceleration_site is None else _floats(acceleration_site),
            zero if angular_acceleration is None else _floats(angular_acceleration),
            acceleration_site is not None,
            angular_acceleration is not None,
            out,
        )
        return out


def kinematics_numbers(params: KinematicsParams) -> np.ndarray:
    """The inverse kinematics' numbers as the jitable functions take them: the damping, the
    singular threshold, the pitch's length [m] and the rate step [s]."""
    return np.array(
        [
            params.damping_m,
            params.singular_threshold_m,
            params.orientation_length_m,
            params.rate_step_s,
        ]
    )


def _floats(values) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=float)


def _subtree(model: mujoco.MjModel, root: int) -> list[int]:
    """``root`` and every body below it (MuJoCo numbers a body after its parent)."""
    bodies = [root]
    for body in range(root + 1, model.nbody):
        if int(model.body_parentid[body]) in bodies:
            bodies.append(body)
    return bodies
