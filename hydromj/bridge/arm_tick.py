"""One tick of the arm's impedance controller for N joints, in joint or task space, as
jitable functions of flat arrays: the plain path (:class:`~hydromj.sim.arm_control.
ArmImpedanceController`) and the compiled loop (:mod:`.machine_ticks`) run these very
functions, so their rows are the same bits.

Each tick, for the measured joint angles and rates, chamber pressures and the environment's
wrench on the tool ``W = (F_x, F_z, M_φ)`` at the task point, in the world:

1. **Impedance filters** (eq. 19). In joint space one per joint, driven by ``τ_e = Jᵀ W``
   and ``τ_d = Jᵀ F_d``. In task space one per task axis (x, z, pitch), driven by ``W`` and
   ``F_d`` themselves; their trajectory becomes joint references by damped least-squares
   inverse kinematics (:mod:`.nominal`).
2. **Feed-forward** (eqs. 21-22 for N joints): the load pressure each vane must give for the
   impedance trajectory, ``P_LI = (τ_rb + b_v q̇ + F_c s(q̇) - τ_e) / D_v`` with
   ``τ_rb = M(q) q̈ + c(q, q̇) + g(q)`` from the controller's nominal rigid-body model, its
   rate the derivative along the trajectory (a central difference of the inverse dynamics),
   each joint's current from its reduced hydraulic model (eqs. 9, 22), half a tick on.
3. **Feedback** (eq. 23) per joint, then saturation at each valve's current limit.

The controller's arrays are one tuple (``C_*``), the nominal model's another
(:func:`~hydromj.bridge.nominal.nominal_arrays`).
"""

from __future__ import annotations

import numpy as np

from hydromj.bridge.nominal import (
    actuator_length,
    inverse_dynamics_into,
    joint_motion_into,
    lever_arm,
    solve_pose_into,
    task_jacobian_into,
    task_pose_into,
    wrench_into,
)
from hydromj.control import cylinder_model as cyl
from hydromj.control.base import saturate
from hydromj.control.feedback import feedback_current
from hydromj.control.impedance_tick import (
    P_KP,
    P_KPL,
    P_KV,
    P_LIMIT,
    P_WASHOUT,
    S_LOWPASS,
    S_V,
    filter_tick,
)
from hydromj.control.reduced_model import (
    M_DAMPING,
    M_DISPLACEMENT,
    current_for,
    flow_for,
    friction_torque,
    pressure_for_rigid,
    pressure_rate_for_rigid,
)
from hydromj.control.task_space import invert_into
from hydromj.control.waypoints import minimum_jerk_derivatives
from hydromj.hydraulics.circuit_step import READING_BRANCH
from hydromj.hydraulics.jit import jitable

# The controller's tuple.
(
    C_FLAGS,  # int64: the space (0 joint, 1 task), joints following a task path (0, 1)
    C_NUMBERS,  # the period [s], the pressure rate's step [s], kinematics (4), reach tol [m]
    C_JOINT_ROWS,  # n × P_SIZE: eq. 19's and eq. 23's rows per joint
    C_TASK_ROWS,  # 3 × P_SIZE: per task axis
    C_REDUCED,  # n × M_SIZE: each joint's reduced model
    C_JOINT_STATES,  # n × S_SIZE
    C_TASK_STATES,  # 3 × S_SIZE
    C_MEMORY,  # 3 × n: the task space's last joint solution, the desired pose's, the path's
    C_MEMORY_SET,  # 3: whether each row of C_MEMORY holds one yet (0, 1)
    C_POINTS,  # every waypoint table, stacked ((t, value) rows): the joints', task, force
    C_STARTS,  # int64, n + 7: where each table starts, and the end
    C_KINDS,  # int64, n: what turns each joint (JOINT_VANE, JOINT_CYLINDER)
    C_CYLINDERS,  # n × C_SIZE: each cylinder joint's reduced cylinder (a vane's: zeros)
    C_REFERENCES,  # n × 2: each actuator's reference along its travel and its rate, a tick's
    C_ORIGINS,  # n: each vane's hinge angle at its travel's origin [rad] (a cylinder's: 0)
    C_LAST_RATES,  # n + 1: the joints' rates a tick ago [rad/s], then whether they are set
) = range(16)
JOINT_VANE, JOINT_CYLINDER = 0, 1
SPACE, FOLLOWS_TASK, FORCE_SOURCE = 0, 1, 2
FROM_SENSOR, FROM_PRESSURES = 0, 1
"""Where the wrench the filters react to comes from: the wrist sensor, or the actuators'
pressures less the nominal model's rigid body and friction (:func:`pressure_wrench_into`)."""
PERIOD, PRESSURE_STEP, KINEMATICS, REACH_TOLERANCE = 0, 1, 2, 6
Q_REF, Q_DESIRED, PATH_LAST = 0, 1, 2

SIGNALS_PER_JOINT = 7
"""Per joint: θ_d, θ_I, θ̇_I, P_LI, i_ff, i_fb, i_ff + i_fb."""
TASK_SIGNALS = 18
"""Per task axis (x, z, pitch): the desired pose, the impedance's, the actual, the wrench
from outside (the sensor's), the force asked, the wrench the filters reacted to."""
REACH_OK, REACH_JOINT, REACH_TASK = 0, 1, 2
"""What :func:`arm_reach` finds: nothing, a joint reference outside its vane's travel, a
task trajectory out of the joints' reach."""


@jitable
def _setpoint(ctl, table, t):
    """``(value, rate, acceleration, jerk)`` of waypoint table ``table`` at ``t``."""
    starts = ctl[C_STARTS]
    return minimum_jerk_derivatives(ctl[C_POINTS][starts[table] : starts[table + 1]], t)


@jitable
def _joint_setpoints(nom, ctl, t, n, out) -> None:
    """``out`` (n × 4): the joints' setpoints and their rates at ``t``: their own waypoints,
    or, where a joint-space run follows a task path, that path's inverse kinematics (solved
    from the last answer) and its rates through the damped inverse."""
    numbers = ctl[C_NUMBERS]
    k0 = KINEMATICS
    if ctl[C_FLAGS][FOLLOWS_TASK] == 0:
        for k in range(n):
            out[k, 0], out[k, 1], out[k, 2], out[k, 3] = _setpoint(ctl, k, t)
        return
    task = np.empty((3, 4))
    for axis in range(3):
        task[axis, 0], task[axis, 1], task[axis, 2], task[axis, 3] = _setpoint(ctl, n + axis, t)
    last = ctl[C_MEMORY][PATH_LAST]
    q = np.empty(n)
    target = np.empty(3)
    for axis in range(3):
        target[axis] = task[axis, 0]
    solve_pose_into(nom, target, last, numbers[k0], numbers[k0 + 1], numbers[k0 + 2], q)
    for k in range(n):
        last[k] = q[k]
    motion = np.empty((3, 3))
    for axis in range(3):
        motion[0, axis], motion[1, axis], motion[2, axis] = (
            task[axis, 1],
            task[axis, 2],
            task[axis, 3],
        )
    rates = np.empty((3, n))
    joint_motion_into(nom, q, motion, numbers[k0 : k0 + 4], rates)
    for k in range(n):
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = q[k], rates[0, k], rates[1, k], rates[2, k]


@jitable
def arm_update(nom, ctl, t, q, qd, p1, p2, wrench, supply_pa, currents, signals) -> None:
    """One tick: the valve currents [A] per joint into ``currents`` and the tick's signals
    into ``signals`` (per joint :data:`SIGNALS_PER_JOINT`, then :data:`TASK_SIGNALS`) for the
    measured angles ``q`` [rad], rates ``qd`` [rad/s], chamber pressures ``p1``, ``p2`` [Pa],
    ``wrench`` and supply pressure ``supply_pa`` [Pa] (a cylinder's valve law takes it; NaN:
    its model's own); the filters' states advance in ``ctl``."""
    n = q.shape[0]
    numbers = ctl[C_NUMBERS]
    period, k0 = numbers[PERIOD], KINEMATICS
    memory, memory_set = ctl[C_MEMORY], ctl[C_MEMORY_SET]
    jacobian = np.empty((3, n))
    task_jacobian_into(nom, q, jacobian)
    force_desired = np.empty((3, 3))
    for axis in range(3):
        value, rate, acceleration, _ = _setpoint(ctl, n + 3 + axis, t)
        force_desired[axis, 0], force_desired[axis, 1], force_desired[axis, 2] = (
            value,
            rate,
            acceleration,
        )
    reacted = np.empty(3)
    if ctl[C_FLAGS][FORCE_SOURCE] == FROM_PRESSURES:
        pressure_wrench_into(nom, ctl, q, qd, p1, p2, jacobian, reacted)
    else:
        for axis in range(3):
            reacted[axis] = wrench[axis]
    tau = np.empty(n)
    for k in range(n):
        tau[k] = jacobian[0, k] * reacted[0] + jacobian[1, k] * reacted[1]
        tau[k] += jacobian[2, k] * reacted[2]
    torque_rates = np.zeros(n)
    task = np.zeros((6, 3))
    pose = np.empty(3)
    task_pose_into(nom, q, pose)
    for axis in range(3):
        task[2, axis], task[3, axis], task[4, axis] = (
            pose[axis],
            wrench[axis],
            force_desired[axis, 0],
        )
        task[5, axis] = reacted[axis]
    now = np.empty((3, n))
    mid = np.empty((4, n))
    desired = np.zeros((n, 4))
    if ctl[C_FLAGS][SPACE] == 0:
        _joint_setpoints(nom, ctl, t, n, desired)
        tau_desired = np.empty((n, 3))
        for k in range(n):
            for j in range(3):
                tau_desired[k, j] = jacobian[0, k] * force_desired[0, j]
                tau_desired[k, j] += jacobian[1, k] * force_desired[1, j]
                tau_desired[k, j] += jacobian[2, k] * force_desired[2, j]
        states = ctl[C_JOINT_STATES]
        for k in range(n):
            out = filter_tick(
                ctl[C_JOINT_ROWS][k], states[k], desired[k], tau_desired[k], q[k], qd[k], tau[k]
            )
            now[0, k], now[1, k] = out[0], out[1]
            mid[0, k], mid[1, k], mid[2, k], mid[3, k] = out[3], out[4], out[5], out[6]
            torque_rates[k] = out[7]
            now[2, k] = (states[k, S_V] - out[1]) / period  # the tick's mean acceleration
        column = np.empty(n)
        for k in range(n):
            column[k] = desired[k, 0]
        task_pose_into(nom, column, pose)
        for axis in range(3):
            task[0, axis] = pose[axis]
        task_pose_into(nom, now[0], pose)
        for axis in range(3):
            task[1, axis] = pose[axis]
    else:
        task_desired = np.empty((3, 4))
        for axis in range(3):
            value, rate, acceleration, jerk = _setpoint(ctl, n + axis, t)
            task_desired[axis, 0], task_desired[axis, 1] = value, rate
            task_desired[axis, 2], task_desired[axis, 3] = acceleration, jerk
        task_rate = np.empty(3)
        for axis in range(3):
            task_rate[axis] = 0.0
            for k in range(n):
                task_rate[axis] += jacobian[axis, k] * qd[k]
        task_now = np.empty((3, 3))
        task_mid = np.empty((4, 3))
        wrench_rates = np.empty(3)
        states = ctl[C_TASK_STATES]
        for axis in range(3):
            out = filter_tick(
                ctl[C_TASK_ROWS][axis],
                states[axis],
                task_desired[axis],
                force_desired[axis],
                pose[axis],
                task_rate[axis],
                reacted[axis],
            )
            task_now[0, axis], task_now[1, axis] = out[0], out[1]
            task_mid[0, axis], task_mid[1, axis] = out[3], out[4]
            task_mid[2, axis], task_mid[3, axis] = out[5], out[6]
            wrench_rates[axis] = out[7]
            task_now[2, axis] = (states[axis, S_V] - out[1]) / period
        if memory_set[Q_REF] == 0.0:
            for k in range(n):
                memory[Q_REF, k] = q[k]
            memory_set[Q_REF] = 1.0
        damping, threshold, length = numbers[k0], numbers[k0 + 1], numbers[k0 + 2]
        q_now = np.empty(n)
        q_mid = np.empty(n)
        solve_pose_into(nom, task_now[0], memory[Q_REF], damping, threshold, length, q_now)
        solve_pose_into(nom, task_mid[0], q_now, damping, threshold, length, q_mid)
        for k in range(n):
            memory[Q_REF, k] = q_now[k]
        motion = np.zeros((3, 3))
        for axis in range(3):
            motion[0, axis], motion[1, axis] = task_now[1, axis], task_now[2, axis]
        rates = np.empty((3, n))
        joint_motion_into(nom, q_now, motion, numbers[k0 : k0 + 4], rates)
        for k in range(n):
            now[0, k], now[1, k], now[2, k] = q_now[k], rates[0, k], rates[1, k]
        for axis in range(3):
            motion[0, axis], motion[1, axis] = task_mid[1, axis], task_mid[2, axis]
            motion[2, axis] = task_mid[3, axis]
        joint_motion_into(nom, q_mid, motion, numbers[k0 : k0 + 4], rates)
        for k in range(n):
            mid[0, k], mid[1, k], mid[2, k], mid[3, k] = (
                q_mid[k],
                rates[0, k],
                rates[1, k],
                rates[2, k],
            )
            torque_rates[k] = jacobian[0, k] * wrench_rates[0] + jacobian[1, k] * wrench_rates[1]
            torque_rates[k] += jacobian[2, k] * wrench_rates[2]
        start = q_now if memory_set[Q_DESIRED] == 0.0 else memory[Q_DESIRED].copy()
        target = np.empty(3)
        for axis in range(3):
            target[axis] = task_desired[axis, 0]
        solve_pose_into(nom, target, start, damping, threshold, length, memory[Q_DESIRED])
        memory_set[Q_DESIRED] = 1.0
        for k in range(n):
            desired[k, 0] = memory[Q_DESIRED, k]
        for axis in range(3):
            task[0, axis], task[1, axis] = task_desired[axis, 0], task_now[0, axis]
    _joint_currents(
        nom, ctl, q, qd, p1, p2, supply_pa, desired, now, mid, tau, torque_rates, currents, signals
    )
    base = SIGNALS_PER_JOINT * n
    for row in range(6):
        for axis in range(3):
            signals[base + 3 * row + axis] = task[row, axis]


@jitable
def pressure_wrench_into(nom, ctl, q, qd, p1, p2, jacobian, out) -> None:
    """``out``: the wrench on the tool at the task point [N, N, N·m] that the actuators'
    pressures say the environment applies, without a force sensor (as virtual
    decomposition control estimates it): each joint's actuator torque from its chambers
    (a cylinder's ``ρ (F_p − friction)``, a vane's ``D_v P_L − b q̇ − F_c s(q̇)``) less the
    nominal rigid body's ``M(q) q̈ + c + g`` (with the pins' damping), ``q̈`` the joints'
    rates differenced over the last tick (0 on the first), solved through ``Jᵀ W = τ_e``
    (three joints, three task axes)."""
    n = q.shape[0]
    period = ctl[C_NUMBERS][PERIOD]
    last = ctl[C_LAST_RATES]
    acceleration = np.zeros(n)
    if last[n] != 0.0:
        for k in range(n):
            acceleration[k] = (qd[k] - last[k]) / period
    for k in range(n):
        last[k] = qd[k]
    last[n] = 1.0
    rigid = np.empty(n)
    inverse_dynamics_into(nom, q, qd, acceleration, rigid)
    kinds, cylinders, reduced = ctl[C_KINDS], ctl[C_CYLINDERS], ctl[C_REDUCED]
    environment = np.empty(n)
    for k in range(n):
        if kinds[k] == JOINT_CYLINDER:
            c = cylinders[k]
            lever = lever_arm(nom, k)
            push = c[cyl.C_CAP_AREA] * cyl.load_pressure_of(c, p1[k], p2[k])
            actuator = lever * (push - cyl.seal_friction(c, lever * qd[k]))
        else:
            r = reduced[k]
            actuator = r[M_DISPLACEMENT] * (p1[k] - p2[k]) - r[M_DAMPING] * qd[k]
            actuator -= friction_torque(r, qd[k])
        environment[k] = rigid[k] - actuator
    transpose = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            transpose[i, j] = jacobian[j, i]
    inverse = np.empty((3, 3))
    invert_into(transpose, inverse)
    for i in range(3):
        out[i] = inverse[i, 0] * environment[0] + inverse[i, 1] * environment[1]
        out[i] += inverse[i, 2] * environment[2]


@jitable
def _levers_into(nom, kinds, levers, lengths, at) -> None:
    """Column ``at`` of ``levers`` and ``lengths``: each cylinder joint's moment arm [m/rad]
    and length [m] at the nominal data's pose (after an inverse-dynamics call)."""
    for k in range(kinds.shape[0]):
        if kinds[k] == JOINT_CYLINDER:
            levers[k, at] = lever_arm(nom, k)
            lengths[k, at] = actuator_length(nom, k)


@jitable
def _joint_currents(
    nom, ctl, q, qd, p1, p2, supply_pa, desired, now, mid, tau, torque_rates, currents, signals
):
    """The feed-forward from the nominal rigid body and each joint's reduced model, the
    feedback of eq. 23, the saturation; the joints' signals of the tick.

    A vane joint's load pressure is ``(τ_rb + b q̇ + F_c s(q̇) − τ_e) / D_v``. A cylinder
    joint's turns the hinge through its lever arm ``ρ(q)`` (the nominal model's moment at
    the trajectory's pose, its rate along the trajectory by the same central difference as
    the rigid body's): ``F = (τ_rb − τ_e) / ρ``, the seal's friction at the rod's speed
    ``ρ q̇`` (:mod:`hydromj.control.cylinder_model`), its current from the cylinder's valve
    law at its chambers' measured split moved to the reference's load pressure and at the
    measured supply pressure, as an excavator's controller reads its pump's
    (:func:`~hydromj.control.cylinder_model.current_at`); its angle and rate errors turn with
    the sign of ``ρ`` (extending lowers a joint whose ``ρ`` is negative)."""
    n = q.shape[0]
    numbers = ctl[C_NUMBERS]
    period, h = numbers[PERIOD], numbers[PRESSURE_STEP]
    kinds = ctl[C_KINDS]
    levers = np.zeros((n, 4))  # at the trajectory's pose now, mid-tick, ahead, behind
    lengths = np.zeros((n, 4))
    rigid_now = np.empty(n)
    rigid_mid = np.empty(n)
    ahead = np.empty(n)
    behind = np.empty(n)
    inverse_dynamics_into(nom, now[0], now[1], now[2], rigid_now)
    _levers_into(nom, kinds, levers, lengths, 0)
    inverse_dynamics_into(nom, mid[0], mid[1], mid[2], rigid_mid)
    _levers_into(nom, kinds, levers, lengths, 1)
    x_step, v_step, a_step = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):  # the derivative along the trajectory, centrally
        x_step[k] = mid[0, k] + h * mid[1, k]
        v_step[k] = mid[1, k] + h * mid[2, k]
        a_step[k] = mid[2, k] + h * mid[3, k]
    inverse_dynamics_into(nom, x_step, v_step, a_step, ahead)
    _levers_into(nom, kinds, levers, lengths, 2)
    for k in range(n):
        x_step[k] = mid[0, k] - h * mid[1, k]
        v_step[k] = mid[1, k] - h * mid[2, k]
        a_step[k] = mid[2, k] - h * mid[3, k]
    inverse_dynamics_into(nom, x_step, v_step, a_step, behind)
    _levers_into(nom, kinds, levers, lengths, 3)
    rows, reduced, states = ctl[C_JOINT_ROWS], ctl[C_REDUCED], ctl[C_JOINT_STATES]
    cylinders, references, origins = ctl[C_CYLINDERS], ctl[C_REFERENCES], ctl[C_ORIGINS]
    for k in range(n):
        r, p, state = reduced[k], rows[k], states[k]
        rigid_rate = (ahead[k] - behind[k]) / (2.0 * h)
        tau_mid = tau[k] + 0.5 * period * torque_rates[k]
        if kinds[k] == JOINT_CYLINDER:
            c = cylinders[k].copy()
            if supply_pa == supply_pa:  # measured (not NaN)
                c[cyl.C_SUPPLY] = supply_pa
            lever, lever_mid = levers[k, 0], levers[k, 1]
            lever_rate = (levers[k, 2] - levers[k, 3]) / (2.0 * h)
            p_ref = cyl.hinge_load_pressure(c, rigid_now[k] - tau[k], lever, now[1, k])
            p_mid = cyl.hinge_load_pressure(c, rigid_mid[k] - tau_mid, lever_mid, mid[1, k])
            p_rate = cyl.hinge_load_pressure_rate(
                c,
                rigid_mid[k] - tau_mid,
                rigid_rate - torque_rates[k],
                lever_mid,
                lever_rate,
                mid[1, k],
                mid[2, k],
            )
            extension = lengths[k, 1] - c[cyl.C_RETRACTED]
            cap, rod = cyl.reference_chambers(c, p_mid, p1[k], p2[k])
            i_ff = cyl.current_at(c, extension, lever_mid * mid[1, k], p_rate, cap, rod)
            turn = 1.0 if lever >= 0.0 else -1.0
            measured = cyl.load_pressure_of(c, p1[k], p2[k])
            references[k, 0] = lengths[k, 0] - c[cyl.C_RETRACTED]
            references[k, 1] = lever * now[1, k]
        else:
            p_ref = pressure_for_rigid(r, rigid_now[k], now[1, k], tau[k])
            p_mid = pressure_for_rigid(r, rigid_mid[k], mid[1, k], tau_mid)
            p_rate = pressure_rate_for_rigid(r, rigid_rate, mid[1, k], mid[2, k], torque_rates[k])
            i_ff = current_for(r, flow_for(r, mid[1, k], p_mid, p_rate), p_mid)
            turn = 1.0
            measured = p1[k] - p2[k]
            references[k, 0] = now[0, k] - origins[k]
            references[k, 1] = now[1, k]
        i_fb, state[S_LOWPASS] = feedback_current(
            p[P_KP],
            p[P_KV],
            p[P_KPL],
            p[P_WASHOUT],
            state[S_LOWPASS],
            turn * (now[0, k] - q[k]),
            turn * (now[1, k] - qd[k]),
            p_ref - measured,
        )
        raw = i_ff + i_fb
        currents[k] = saturate(raw, p[P_LIMIT])
        at = SIGNALS_PER_JOINT * k
        signals[at], signals[at + 1], signals[at + 2] = desired[k, 0], now[0, k], now[1, k]
        signals[at + 3], signals[at + 4], signals[at + 5] = p_ref, i_ff, i_fb
        signals[at + 6] = raw


@jitable
def arm_reach(nom, ctl, signals, low, high, found) -> int:
    """Whether the tick's impedance trajectory asks what the arm can do: :data:`REACH_OK`,
    :data:`REACH_JOINT` (``found``: the joint, its reference [rad]) where a reference lies
    outside ``[low, high]`` (its vane's travel), :data:`REACH_TASK` (``found[1]``: the miss
    [m]) where, in task space, the joints meet the task trajectory only to more than the
    reach tolerance (the pitch scaled by the kinematics' length)."""
    n = low.shape[0]
    references = np.empty(n)
    for k in range(n):
        references[k] = signals[SIGNALS_PER_JOINT * k + 1]
        if not low[k] <= references[k] <= high[k]:
            found[0], found[1] = k, references[k]
            return REACH_JOINT
    if ctl[C_FLAGS][SPACE] == 0:
        return REACH_OK
    pose = np.empty(3)
    task_pose_into(nom, references, pose)
    base = SIGNALS_PER_JOINT * n + 3  # the impedance's task pose
    length = ctl[C_NUMBERS][KINEMATICS + 2]
    miss = max(
        abs(pose[0] - signals[base]),
        abs(pose[1] - signals[base + 1]),
        abs((pose[2] - signals[base + 2]) * length),
    )
    if miss > ctl[C_NUMBERS][REACH_TOLERANCE]:
        found[1] = miss
        return REACH_TASK
    return REACH_OK


@jitable
def arm_measure(
    nom, qpos, qvel, sensordata, readings, sensors, q, qd, p1, p2, wrench, supply
) -> None:
    """What the controller reads of the plant now: the joints' angles and rates, the
    chambers' pressures and the supply's (``supply[0]``; the circuit's ``readings``) and the
    wrench on the tool from the wrist sensor (NaN without one). ``sensors`` (int64): the
    joints' qpos addresses (n), their dof addresses (n), then the force, torque,
    accelerometer and angular-acceleration sensors' addresses (-1: none)."""
    n = q.shape[0]
    for k in range(n):
        q[k] = qpos[sensors[k]]
        qd[k] = qvel[sensors[n + k]]
        p1[k] = readings[READING_BRANCH * k + 2]
        p2[k] = readings[READING_BRANCH * k + 3]
    supply[0] = readings[READING_BRANCH * n]
    force_adr, torque_adr = sensors[2 * n], sensors[2 * n + 1]
    if force_adr < 0:
        for axis in range(3):
            wrench[axis] = np.nan
        return
    acc_adr, spin_adr = sensors[2 * n + 2], sensors[2 * n + 3]
    acc_at = acc_adr if acc_adr >= 0 else 0
    spin_at = spin_adr if spin_adr >= 0 else 0
    wrench_into(
        nom,
        q,
        sensordata[force_adr : force_adr + 3],
        sensordata[torque_adr : torque_adr + 3],
        sensordata[acc_at : acc_at + 3],
        sensordata[spin_at : spin_at + 3],
        acc_adr >= 0,
        spin_adr >= 0,
        wrench,
    )


@jitable
def arm_row_tail(nom, ctl, signals, currents, q, p1, p2, wrench, row, at) -> int:
    """The controller's part of a tick's row from ``at``, at the tick's end (``q``, the
    pressures and ``wrench`` measured after its steps): per joint θ_d, θ_I, θ, P_LI, P_L (a
    cylinder's ``F_p / A1``), i_ff, i_fb, i_ff + i_fb, i; then the task's desired, impedance
    and actual poses, the wrench, the force asked and the wrench reacted to. Returns where
    the row ends."""
    n = q.shape[0]
    for k in range(n):
        s = SIGNALS_PER_JOINT * k
        row[at], row[at + 1], row[at + 2] = signals[s], signals[s + 1], q[k]
        if ctl[C_KINDS][k] == JOINT_CYLINDER:
            load = cyl.load_pressure_of(ctl[C_CYLINDERS][k], p1[k], p2[k])
        else:
            load = p1[k] - p2[k]
        row[at + 3], row[at + 4] = signals[s + 3], load
        row[at + 5], row[at + 6], row[at + 7] = signals[s + 4], signals[s + 5], signals[s + 6]
        row[at + 8] = currents[k]
        at += 9
    base = SIGNALS_PER_JOINT * n
    for i in range(6):
        row[at + i] = signals[base + i]
    pose = np.empty(3)
    task_pose_into(nom, q, pose)
    row[at + 6], row[at + 7], row[at + 8] = pose[0], pose[1], pose[2]
    row[at + 9], row[at + 10], row[at + 11] = wrench[0], wrench[1], wrench[2]
    for i in range(6):
        row[at + 12 + i] = signals[base + 12 + i]
    return at + 18


@jitable
def first_unreachable(nom, targets, start, kinematics, low, high, tolerance, found) -> int:
    """The first row of ``targets`` (m × 3 task poses, in time order) that the joints cannot
    reach: each solved by 20 damped Newton steps from the last answer (from ``start``), then
    its miss (the pitch scaled by the kinematics' length) held to ``tolerance`` [m] and the
    joints to ``[low, high]``. Returns -1 when every pose is reached; else the row, with
    ``found`` its miss [m] and the joints' solution."""
    n = start.shape[0]
    q = start.copy()
    solved = np.empty(n)
    pose = np.empty(3)
    damping, threshold, length = kinematics[0], kinematics[1], kinematics[2]
    for row in range(targets.shape[0]):
        target = targets[row]
        for _ in range(20):  # from the last answer: one or two steps when reachable
            solve_pose_into(nom, target, q, damping, threshold, length, solved)
            for k in range(n):
                q[k] = solved[k]
        task_pose_into(nom, q, pose)
        miss = max(
            abs(pose[0] - target[0]),
            abs(pose[1] - target[1]),
            abs((pose[2] - target[2]) * length),
        )
        outside = False
        for k in range(n):
            if not low[k] <= q[k] <= high[k]:
                outside = True
        if miss > tolerance or outside:
            found[0] = miss
            for k in range(n):
                found[1 + k] = q[k]
            return row
    return -1
