"""The arm's controller's nominal rigid-body model as jitable functions of one tuple of
MuJoCo addresses and array views (:func:`nominal_arrays`): its task pose and Jacobian, its
inverse dynamics, the wrench on its tool from the wrist sensor, and the inverse kinematics
on them. The plain path and the compiled loop run these very functions (the MuJoCo calls
through :mod:`.mujoco_calls`), so the two agree bit for bit.

The task coordinates are the task site's ``x``, ``z`` [m] and its pitch ``φ`` [rad] about
``-y`` (positive turns +x towards +z).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from hydromj.bridge import mujoco_calls as mj
from hydromj.control.task_space import IK_ITERATIONS, IK_TOLERANCE, damped_inverse_into
from hydromj.hydraulics.jit import jitable

# The tuple's members.
(
    N_MODEL,  # the model's address
    N_DATA,  # the data's address
    N_SITES,  # int64: the task site, the sensor site, the tool body, the accelerometer site
    N_QPOS0,  # the model's qpos0
    N_DOFS,  # int64: the arm's joints' dof addresses
    N_QADRS,  # int64: their qpos addresses
    N_QPOS,
    N_QVEL,
    N_QACC,
    N_QFRC_INVERSE,
    N_SITE_XPOS,
    N_SITE_XMAT,
    N_JACP,  # 3 × nv scratch
    N_JACR,  # 3 × nv scratch
    N_SUBTREE_COM,
    N_XIPOS,
    N_XIMAT,
    N_BODY_MASS,
    N_BODY_INERTIA,
    N_SUBTREE_MASS,
    N_GRAVITY,
    N_TOOL_BODIES,  # int64: the tool's body and every body below it
    N_ACTUATORS,  # int64: each joint's actuator
    N_ACTUATOR_MOMENT,  # the actuators' moments, sparse (MuJoCo's rows, columns)
    N_MOMENT_ROWADR,
    N_MOMENT_ROWNNZ,
    N_MOMENT_COLIND,
    N_ACTUATOR_LENGTH,
) = range(28)
TASK_SITE, SENSOR_SITE, TOOL_BODY, ACCELEROMETER_SITE = range(4)


def nominal_arrays(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    dofs: np.ndarray,
    qpos_adrs: np.ndarray,
    sites: tuple[int, int, int, int],
    tool_bodies: list[int],
    actuators: list[int],
) -> tuple:
    """The tuple the functions here read: ``model`` and ``data``'s addresses and views of
    their arrays (kept alive by the caller holding ``model`` and ``data``); ``actuators``
    each joint's actuator (its lever arm and length, :func:`lever_arm`)."""
    return (
        model._address,
        data._address,
        np.array(sites, dtype=np.int64),
        model.qpos0,
        np.array(dofs, dtype=np.int64),
        np.array(qpos_adrs, dtype=np.int64),
        data.qpos,
        data.qvel,
        data.qacc,
        data.qfrc_inverse,
        data.site_xpos,
        data.site_xmat,
        np.zeros((3, model.nv)),
        np.zeros((3, model.nv)),
        data.subtree_com,
        data.xipos,
        data.ximat,
        model.body_mass,
        model.body_inertia,
        model.body_subtreemass,
        model.opt.gravity,
        np.array(tool_bodies, dtype=np.int64),
        np.array(actuators, dtype=np.int64),
        data.actuator_moment,
        data.moment_rowadr,
        data.moment_rownnz,
        data.moment_colind,
        data.actuator_length,
    )


@jitable
def set_pose(nom, q, com) -> None:
    """The data's kinematics (and, ``com``, its centres of mass) at the arm's joints ``q``,
    every other joint at ``qpos0``."""
    qpos, qpos0, adrs = nom[N_QPOS], nom[N_QPOS0], nom[N_QADRS]
    for i in range(qpos.shape[0]):
        qpos[i] = qpos0[i]
    for k in range(adrs.shape[0]):
        qpos[adrs[k]] = q[k]
    mj.kinematics(nom[N_MODEL], nom[N_DATA])
    if com:
        mj.com_pos(nom[N_MODEL], nom[N_DATA])


@jitable
def task_pose_into(nom, q, out) -> None:
    """``out = (x [m], z [m], φ [rad])`` of the task site at ``q``."""
    set_pose(nom, q, False)
    site = nom[N_SITES][TASK_SITE]
    position, frame = nom[N_SITE_XPOS][site], nom[N_SITE_XMAT][site]
    out[0], out[1], out[2] = position[0], position[2], math.atan2(frame[6], frame[0])


@jitable
def task_jacobian_into(nom, q, out) -> None:
    """``out = ∂(x, z, φ)/∂q`` (3 × n) of the task site at ``q``."""
    set_pose(nom, q, True)
    jacp, jacr, dofs = nom[N_JACP], nom[N_JACR], nom[N_DOFS]
    site = nom[N_SITES][TASK_SITE]
    mj.jac_site(nom[N_MODEL], nom[N_DATA], jacp.ctypes.data, jacr.ctypes.data, site)
    for k in range(dofs.shape[0]):
        out[0, k] = jacp[0, dofs[k]]
        out[1, k] = jacp[2, dofs[k]]
        out[2, k] = -jacr[1, dofs[k]]


@jitable
def inverse_dynamics_into(nom, q, v, a, out) -> None:
    """``out = M(q) a + c(q, v) + g(q) - τ_passive`` [N·m] at the arm's joints (MuJoCo's
    ``mj_inverse``; the nominal model's constraints and actuation are off)."""
    qpos, qpos0, adrs, dofs = nom[N_QPOS], nom[N_QPOS0], nom[N_QADRS], nom[N_DOFS]
    qvel, qacc = nom[N_QVEL], nom[N_QACC]
    for i in range(qpos.shape[0]):
        qpos[i] = qpos0[i]
    for i in range(qvel.shape[0]):
        qvel[i] = 0.0
        qacc[i] = 0.0
    for k in range(dofs.shape[0]):
        qpos[adrs[k]] = q[k]
        qvel[dofs[k]] = v[k]
        qacc[dofs[k]] = a[k]
    mj.inverse(nom[N_MODEL], nom[N_DATA])
    force = nom[N_QFRC_INVERSE]
    for k in range(dofs.shape[0]):
        out[k] = force[dofs[k]]


@jitable
def lever_arm(nom, k) -> float:
    """Joint ``k``'s actuator's moment arm at the data's pose, ``∂length/∂q_k`` [m/rad for a
    cylinder's length in m, 1 for a vane on its hinge]: MuJoCo's ``actuator_moment`` on the
    joint's dof, after a call that computes the positions (:func:`inverse_dynamics_into`)."""
    actuator, dof = nom[N_ACTUATORS][k], nom[N_DOFS][k]
    start = nom[N_MOMENT_ROWADR][actuator]
    columns, moments = nom[N_MOMENT_COLIND], nom[N_ACTUATOR_MOMENT]
    arm = 0.0
    for i in range(start, start + nom[N_MOMENT_ROWNNZ][actuator]):
        arm = moments[i] if columns[i] == dof else arm
    return arm


@jitable
def actuator_length(nom, k) -> float:
    """Joint ``k``'s actuator's length at the data's pose [m, or rad]."""
    return nom[N_ACTUATOR_LENGTH][nom[N_ACTUATORS][k]]


@jitable
def _rotate(frame, vector, out) -> None:
    """``out = R v`` for MuJoCo's row-major 9-vector ``R``."""
    for i in range(3):
        out[i] = frame[3 * i] * vector[0] + frame[3 * i + 1] * vector[1]
        out[i] += frame[3 * i + 2] * vector[2]


@jitable
def _cross(a, b, out) -> None:
    """``out = a × b``."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@jitable
def _tool_inertia(nom, out) -> None:
    """``out``: the tool's (its subtree's, taken rigid) inertia about its centre of mass, in
    the world, at the data's pose [kg·m^2] (3 × 3)."""
    tool = nom[N_SITES][TOOL_BODY]
    centre = nom[N_SUBTREE_COM][tool]
    out[:, :] = 0.0
    for body in nom[N_TOOL_BODIES]:
        frame, inertia = nom[N_XIMAT][body], nom[N_BODY_INERTIA][body]
        mass = nom[N_BODY_MASS][body]
        r0 = nom[N_XIPOS][body, 0] - centre[0]
        r1 = nom[N_XIPOS][body, 1] - centre[1]
        r2 = nom[N_XIPOS][body, 2] - centre[2]
        r = (r0, r1, r2)
        rr = r0 * r0 + r1 * r1 + r2 * r2
        for i in range(3):
            for j in range(3):
                total = 0.0
                for k in range(3):
                    total += frame[3 * i + k] * inertia[k] * frame[3 * j + k]
                parallel = (rr if i == j else 0.0) - r[i] * r[j]
                out[i, j] += total + mass * parallel


@jitable
def wrench_into(nom, q, force_site, torque_site, acceleration, spin, has_acc, has_spin, out):
    """``out = (F_x [N], F_z [N], M_φ [N·m])``: the wrench the environment applies to the
    tool, at the task point, in the world, from the wrist sensor's force and torque on the
    tool (its site's frame). The tool's own balance (Newton-Euler) gives
    ``F_env = m (a_c - g) - R f`` and, about the sensor site,
    ``M_env = -R t + r_c × m (a_c - g) + I_c α``, with the nominal tool's mass, centre of
    mass and inertia; ``a_c - g`` is what an accelerometer at the tool's centre of mass
    reads (``acceleration``, its site's frame; without one, ``has_acc`` False, the tool is
    taken at rest), ``α`` what a ``frameangacc`` on the tool reads (``spin``, the world's;
    without one its moment is read as a moment from outside)."""
    set_pose(nom, q, True)
    sites = nom[N_SITES]
    site_xpos, site_xmat = nom[N_SITE_XPOS], nom[N_SITE_XMAT]
    sensor, tool = sites[SENSOR_SITE], sites[TOOL_BODY]
    mass = nom[N_SUBTREE_MASS][tool]
    inertial = np.empty(3)
    if has_acc:
        _rotate(site_xmat[sites[ACCELEROMETER_SITE]], acceleration, inertial)
        for i in range(3):
            inertial[i] = mass * inertial[i]
    else:
        gravity = nom[N_GRAVITY]
        for i in range(3):
            inertial[i] = -mass * gravity[i]
    lever = np.empty(3)
    arm = np.empty(3)
    for i in range(3):
        lever[i] = nom[N_SUBTREE_COM][tool, i] - site_xpos[sensor, i]
        arm[i] = site_xpos[sites[TASK_SITE], i] - site_xpos[sensor, i]
    turned = np.empty(3)
    _rotate(site_xmat[sensor], force_site, turned)
    force = np.empty(3)
    for i in range(3):
        force[i] = inertial[i] - turned[i]
    _rotate(site_xmat[sensor], torque_site, turned)
    moment = np.empty(3)
    _cross(lever, inertial, moment)
    for i in range(3):
        moment[i] = moment[i] - turned[i]
    if has_spin:
        inertia = np.empty((3, 3))
        _tool_inertia(nom, inertia)
        for i in range(3):
            moment[i] += inertia[i, 0] * spin[0] + inertia[i, 1] * spin[1] + inertia[i, 2] * spin[2]
    _cross(arm, force, turned)
    out[0], out[1], out[2] = force[0], force[2], -(moment[1] - turned[1])


@jitable
def solve_pose_into(nom, target, start, damping_m, threshold_m, length_m, out) -> None:
    """``out``: the joint angles [rad] whose task pose is ``target``, by damped Newton steps
    from ``start`` (the last tick's answer: one or two steps converge)."""
    n = start.shape[0]
    for k in range(n):
        out[k] = start[k]
    pose = np.empty(3)
    jacobian = np.empty((3, n))
    inverse = np.empty((n, 3))
    for _ in range(IK_ITERATIONS):
        task_pose_into(nom, out, pose)
        e0, e1, e2 = target[0] - pose[0], target[1] - pose[1], target[2] - pose[2]
        if max(abs(e0), abs(e1), abs(e2)) < IK_TOLERANCE:
            break
        task_jacobian_into(nom, out, jacobian)
        damped_inverse_into(jacobian, damping_m, threshold_m, length_m, inverse)
        for k in range(n):
            out[k] = out[k] + (inverse[k, 0] * e0 + inverse[k, 1] * e1 + inverse[k, 2] * e2)


@jitable
def joint_motion_into(nom, q, task_motion, kinematics, out) -> None:
    """``out[0], out[1], out[2] = q̇, q̈, q⃛`` at ``q`` for the task motion ``task_motion``
    (its rows the task rate, acceleration and jerk): ``q̇ = J⁺ ẋ``, ``q̈ = J⁺ (ẍ - J̇ q̇)``
    (``J̇ q̇`` by a central difference of J along q̇) and ``q⃛ ≈ J⁺ x⃛`` (the jerk feeds only
    the oil's compressibility term of eq. 9, where the J̇ terms are a small share).
    ``kinematics`` is ``(damping, threshold, length, rate step)``."""
    n = q.shape[0]
    jacobian = np.empty((3, n))
    inverse = np.empty((n, 3))
    task_jacobian_into(nom, q, jacobian)
    damped_inverse_into(jacobian, kinematics[0], kinematics[1], kinematics[2], inverse)
    h = kinematics[3]
    rate = out[0]
    for k in range(n):
        rate[k] = inverse[k, 0] * task_motion[0, 0] + inverse[k, 1] * task_motion[0, 1]
        rate[k] += inverse[k, 2] * task_motion[0, 2]
    moved = np.empty(n)
    ahead = np.empty((3, n))
    behind = np.empty((3, n))
    for k in range(n):
        moved[k] = q[k] + h * rate[k]
    task_jacobian_into(nom, moved, ahead)
    for k in range(n):
        moved[k] = q[k] - h * rate[k]
    task_jacobian_into(nom, moved, behind)
    corrected = np.empty(3)
    for i in range(3):
        jdot_rate = 0.0
        for k in range(n):
            jdot_rate += (ahead[i, k] - behind[i, k]) / (2.0 * h) * rate[k]
        corrected[i] = task_motion[1, i] - jdot_rate
    for k in range(n):
        out[1, k] = inverse[k, 0] * corrected[0] + inverse[k, 1] * corrected[1]
        out[1, k] += inverse[k, 2] * corrected[2]
        out[2, k] = inverse[k, 0] * task_motion[2, 0] + inverse[k, 1] * task_motion[2, 1]
        out[2, k] += inverse[k, 2] * task_motion[2, 2]
