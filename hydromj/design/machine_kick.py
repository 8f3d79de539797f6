"""A machine's settled contact kicked and its currents checked: what the machine's rule
(:mod:`.machine_loop`) checks beyond its linear loop where the paper's impedance controller
drives a vane, as the elbow's rule checks it (:mod:`.kick`).

The linear loop speaks for small motions with the relays set aside: the torque motor's play,
the hinges' Coulomb friction, the current's limit. Here a fresh run of the same machine
(every relay in place) starts at the loop's fixed point, each impedance-controlled hinge's
speed is kicked by :data:`~.kick.KICK_FRACTIONS` of its trajectory's peak speed (at least
:data:`~.kick.KICK_FLOOR_RAD_S`), the setpoints are held where the loop settled, and the
torque on each hinge over the last :data:`~.kick.JUDGED_S` of :data:`~.kick.KICK_S` is
judged as a run's settled contact is (:func:`~.settled.judge_settled`). A contact the linear
loop finds lightly damped that the play and the friction still is *quiet*; one that rings
is measured.

Before that, :func:`saturation` asks whether the fixed point can be held at all: a valve
whose controller asks more than its limit there is not held by a linear loop.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import mujoco
import numpy as np

from hydromj.design.kick import (
    JUDGED_S,
    KICK_FLOOR_RAD_S,
    KICK_FRACTIONS,
    KICK_S,
    SPEED_SAMPLES,
    Kick,
)
from hydromj.design.machine_loop import (
    LinearisedLoop,
    MachineLoop,
    MachineLoopVerdict,
    verdict_and_loop,
)
from hydromj.design.settled import CONTACT_THRESHOLD_NM, judge_settled
from hydromj.errors import HydromjError, InfeasibleError
from hydromj.sim.machine_control import MachineControllers
from hydromj.sim.machine_run import MachineRun


def contact_verdict(
    fresh: Callable[[], MachineRun], settle_s: float | None = None, at_state: bool = False
) -> MachineLoopVerdict:
    """The machine's rule on a run ``fresh`` makes (:func:`~.machine_loop.
    machine_loop_verdict`), its fixed point's currents checked and, where the paper's
    controller drives a vane, its settled contact kicked (:func:`machine_kicks`);
    :class:`InfeasibleError` where the loop cannot be held (no fixed point, a valve
    saturated there)."""
    with fresh() as run:
        verdict, linear = verdict_and_loop(run, settle_s, at_state)
        impedance = isinstance(run.controller, MachineControllers) and run.controller.joints
        if not impedance:  # servos alone, an arm (its own rule): the linear loop speaks
            return verdict
        row = _tick_row(MachineLoop(run, at_state), linear.state, linear.time_s, linear.warmstart)
        reason = saturation(run, row)
        touching = [
            joint.name
            for joint in run.controller.joints
            if abs(row[run.names.index(f"torque/{joint.name}/environment_nm")])
            > CONTACT_THRESHOLD_NM
        ]
        speeds = kick_speeds(run)
    if reason:
        raise InfeasibleError(reason)
    if not touching:  # no contact to kick: the linear loop speaks (the elbow's needs one)
        return verdict
    kicks = machine_kicks(fresh, linear, touching, speeds, at_state)
    ringing = [k.speed_rad_s for k in kicks if k.rings]
    return dataclasses.replace(
        verdict,
        kicked_rad_s=max(k.speed_rad_s for k in kicks),
        rings_from_rad_s=min(ringing) if ringing else math.nan,
        ripple_nm=kicks[-1].ripple_nm,
        kick_error=next((k.error for k in kicks if k.error), ""),
    )


def kick_speeds(run: MachineRun) -> tuple[float, ...]:
    """The kicks [rad/s]: :data:`~.kick.KICK_FRACTIONS` of the fastest impedance trajectory's
    peak speed over the run (at most :data:`~.kick.SPEED_SAMPLES` samples), at least
    :data:`~.kick.KICK_FLOOR_RAD_S`."""
    duration_s = run.ticks * run.period_s
    times = np.linspace(0.0, duration_s, min(run.ticks + 1, SPEED_SAMPLES))
    peak = max(
        abs(controller.trajectory(float(t)).velocity_rad_s)
        for controller in run.controller.controllers
        for t in times
    )
    return tuple(fraction * max(peak, KICK_FLOOR_RAD_S) for fraction in KICK_FRACTIONS)


def saturation(run: MachineRun, row: list[float]) -> str:
    """Why the fixed point cannot be held (empty where it can), from ``row``, a tick's from
    it: an impedance-controlled vane's controller asking more than its current limit."""
    for joint, controller in zip(run.controller.joints, run.controller.controllers, strict=True):
        asked = row[run.names.index(f"current/{joint.name}/unsaturated_a")]
        limit = controller.gains.current_limit_a
        if abs(asked) > limit:
            return (
                f"the valve of {joint.name} saturates at the settled contact: the controller "
                f"asks {asked:.3g} A (limit ±{limit:g} A)"
            )
    return ""


def _tick_row(
    loop: MachineLoop, state: np.ndarray, time_s: float, warmstart: np.ndarray
) -> list[float]:
    """The row of one tick from ``state`` at ``time_s`` (the state restored after)."""
    _place(loop, state, time_s, warmstart)
    row = loop.run.tick()
    loop.set_state(state)
    return row


def _place(
    loop: MachineLoop, state: np.ndarray, time_s: float, warmstart: np.ndarray, kick: float = 0.0
) -> None:
    """``loop``'s run at ``state`` and ``time_s`` [s], the solver's warm start set, every
    impedance-controlled hinge's speed raised by ``kick`` [rad/s], its readings made (at the
    state where the loop reads them so), ready to tick."""
    run = loop.run
    d = run.plant.data
    loop.set_state(state)
    for joint in run.controller.joints:
        d.qvel[joint.dof_adr] += kick
    d.time = time_s
    d.qacc_warmstart[:] = warmstart
    if loop.at_state or kick:
        mujoco.mj_forward(run.plant.model, d)
    run.start()


def machine_kicks(
    fresh: Callable[[], MachineRun],
    linear: LinearisedLoop,
    touching: list[str],
    speeds: tuple[float, ...],
    at_state: bool = False,
) -> tuple[Kick, ...]:
    """Each kick of ``speeds`` [rad/s] (:func:`kick_speeds`) from ``linear``'s fixed point,
    in a run ``fresh`` makes (every relay in place), the setpoints held at the fixed point's
    time, the contact judged at the ``touching`` hinges (``at_state``: the fixed point's
    loop's, :class:`~.machine_loop.MachineLoop`)."""
    kicks = []
    for speed in speeds:
        with fresh() as run:
            kicks.append(_kicked(MachineLoop(run, at_state), linear, speed, touching))
    return tuple(kicks)


def _kicked(loop: MachineLoop, linear: LinearisedLoop, speed: float, touching: list[str]) -> Kick:
    """One kicked contact: ``loop``'s run placed at ``linear``'s fixed point, every
    impedance-controlled hinge's speed raised by ``speed`` [rad/s], ticked for
    :data:`~.kick.KICK_S` with the setpoints held; the torque on the hinges over the last
    :data:`~.kick.JUDGED_S` judged at the ``touching`` hinges (the one whose contact
    ripples most speaks)."""
    run = loop.run
    d = run.plant.data
    _place(loop, linear.state, linear.time_s, linear.warmstart, speed)
    ticks = round(KICK_S / run.period_s)
    judged = round(JUDGED_S / run.period_s)
    joints = [joint for joint in run.controller.joints if joint.name in touching]
    names = [joint.name for joint in joints]
    torque_at = [run.names.index(f"torque/{name}/environment_nm") for name in names]
    current_at = [
        run.names.index(f"valve/{run.plant.spec.branches[j.branch].member.name}/current_a")
        for j in joints
    ]
    torque = np.empty((ticks, len(names)))
    current = np.empty((ticks, len(names)))
    for k in range(ticks):
        d.time = linear.time_s  # the setpoints held where the loop settled
        try:
            row = run.tick()
        except HydromjError as exc:
            nan = math.nan
            return Kick(speed, True, nan, nan, nan, nan, f"the kicked contact failed: {exc}")
        torque[k] = [-row[i] for i in torque_at]
        current[k] = [row[i] for i in current_at]
    judged_hinges = [judge_settled(torque[-judged:, j], run.period_s) for j in range(len(names))]
    worst = max(range(len(names)), key=lambda j: judged_hinges[j].ripple_nm)
    settled = judged_hinges[worst]
    return Kick(
        speed,
        any(h.oscillating for h in judged_hinges),
        settled.mean_nm,
        settled.ripple_nm,
        float(np.ptp(current[-judged:, worst]) / 2),
        settled.frequency_hz,
    )
