"""The loop as it runs, linearised: one controller tick of the MuJoCo simulation itself (the
compiled scene, its environment's bodies and joints, its contacts, the shaft, the hydraulics
through the callbacks) and the controller's own tick, differenced together about the state
where the contact settles.

Nothing is modelled twice: a paddle's inertia and hinge, a damped wall, a pole's mount are
whatever MuJoCo steps. Two relays with no linear twin are left out of the linearised copy,
as the hand-built rule leaves them out: the torque motor's play (its half-width set to 0) and
Coulomb friction (the joints' ``frictionloss`` and the feed-forward's friction term at 0).

    verdict = mujoco_loop_verdict(spec)   # a LoopVerdict, as full_loop_verdict gives
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from hydromj.control.trajectories import settled_time_s
from hydromj.design.differences import central_differences
from hydromj.design.full_loop import LoopVerdict, infeasible_verdict, settled_torque, verdict
from hydromj.design.kick import (
    STATE_SIGNATURE,
    Kick,
    SettledState,
    friction_margin,
    kick_settled,
    place,
)
from hydromj.design.newton import SETTLED_RESIDUAL, fixed_point, moving, scale_of
from hydromj.design.settled import CONTACT_THRESHOLD_NM
from hydromj.errors import HydromjError
from hydromj.hydraulics.layout import ROTOR_SPEED

if TYPE_CHECKING:  # the spec imports the simulation: no import at run time
    from hydromj.spec import RunSpec

HOLD_S = 1.0
"""How long the PD servo holds the plant at the static rest, for a start [s]."""


class _Tick:
    """The closed loop's tick as a map of one flat vector: MuJoCo's ``qpos, qvel, act`` and
    the controller's state, at the settled setpoints (time held)."""

    def __init__(self, spec: RunSpec) -> None:
        rule = spec.with_changes(
            {"hydraulics.hysteresis_half_width_a": 0.0, "model.friction_torque_nm": 0.0}
        )
        self.sim = rule.build()
        m = self.sim.model
        m.dof_frictionloss[:] = 0.0
        self.plant, self.controller = self.sim.plant, self.sim.controller
        self.time_s = settled_time_s(rule.trajectory, rule.run.duration_s)
        self.sizes = (m.nq, m.nv, m.na)
        # MuJoCo's integration state each tick starts from: the freshly reset one until a
        # start (the run, the PD hold) replaces it. A neighbour's start vector keeps it.
        self.base = np.empty(mujoco.mj_stateSize(m, STATE_SIGNATURE))
        mujoco.mj_getState(m, self.sim.data, self.base, STATE_SIGNATURE)
        act_scale = np.ones(m.na)
        actuator = self.plant.actuator
        adr, size = actuator.act_adr, actuator.size
        act_scale[adr : adr + size] = actuator.scale[:size]
        controller_steps = np.array(self.controller.STATE_STEPS[: len(self.controller.state())])
        self.steps = np.concatenate(
            [np.full(m.nq, 1e-7), np.full(m.nv, 1e-5), act_scale * 1e-6, controller_steps]
        )

    def close(self) -> None:
        self.sim.close()

    def settle(self) -> np.ndarray:
        """Run the loop to the settled time and return where it is (a start for Newton)."""
        sim = self.sim
        ticks = round(self.time_s * sim.config.control_rate_hz)
        config = dataclasses.replace(sim.config, duration_s=ticks / sim.config.control_rate_hz)
        sim.config = config
        sim.run(keep_traces=False)
        m, d = sim.model, sim.data
        mujoco.mj_getState(m, d, self.base, STATE_SIGNATURE)
        return self.vector()

    def start_held(self, spec: RunSpec) -> np.ndarray:
        """A start near the settled state for a loop that does not settle: the plant held at
        eq. 19's static rest by the PD servo (its contact then static), the controller at its
        steady state there."""
        env = spec.environment
        rest = env.contact_angle_rad + settled_torque(spec) / env.stiffness_felt_nm_rad()
        held = spec.with_changes(
            {
                "controller": "pd",
                "trajectory.kind": "cycloid",
                "trajectory.amplitude_rad": rest,
                "hydraulics.hysteresis_half_width_a": 0.0,
                "run.duration_s": HOLD_S,
            }
        )
        with held.build() as sim:
            sim.model.dof_frictionloss[:] = 0.0
            sim.run(keep_traces=False)
            mujoco.mj_getState(sim.model, sim.data, self.base, STATE_SIGNATURE)
        m, d = self.sim.model, self.sim.data
        mujoco.mj_setState(m, d, self.base, STATE_SIGNATURE)
        d.time = self.time_s
        mujoco.mj_forward(m, d)
        self.controller.reset(1.0 / self.sim.config.control_rate_hz)
        self.controller.set_state(self.controller.steady_state(self.plant.measure()))
        return self.vector()

    def speeds(self) -> tuple[int, int] | None:
        """Where the link's and a folded actuator's rotor's speeds sit in :meth:`vector`
        (None: no rotor in the actuator)."""
        actuator, m = self.plant.actuator, self.sim.model
        if actuator.rotor is None:
            return None
        link = m.nq + self.plant.scene.elbow_dof_adr
        return link, m.nq + m.nv + actuator.act_adr + ROTOR_SPEED

    def vector(self) -> np.ndarray:
        d = self.sim.data
        return np.concatenate([d.qpos, d.qvel, d.act, self.controller.state()])

    def __call__(self, z: np.ndarray) -> np.ndarray:
        place(self.sim, self.base, z, self.time_s)
        out = self.last_output = self.controller.update(self.plant.measure())
        self.plant.apply(out.current_a)
        self.plant.advance()
        return self.vector()


def _jacobian(tick: _Tick, z: np.ndarray) -> np.ndarray:
    return central_differences(tick, z, tick.steps)


def _settled_state(tick: _Tick, spec: RunSpec, start: np.ndarray | None) -> np.ndarray | None:
    """The loop's fixed point by Newton, from ``start`` (a neighbour's, when given), else
    from the PD servo's static hold, else from the run itself; None if none converges."""
    starts = []
    if start is not None and len(start) == len(tick.steps):
        starts.append(lambda: start.copy())
    starts += [lambda: tick.start_held(spec), tick.settle]
    for begin in starts:
        try:
            z = begin()
            scale = scale_of(z, tick.steps)
            z, left = fixed_point(tick, z, scale, lambda state: _jacobian(tick, state))
        except HydromjError:  # this start led where the plant cannot go: the next one
            continue
        if left < SETTLED_RESIDUAL:
            return z
    return None


def settled_state(spec: RunSpec, start: np.ndarray | None = None) -> SettledState | None:
    """The fixed point of ``spec``'s tick map, as :func:`mujoco_loop_point` finds it (None
    if Newton converges from no start): for kicking the settled contact in variants of the
    scene (:func:`hydromj.design.kick.kick_settled`)."""
    tick = _Tick(spec)
    try:
        z = _settled_state(tick, spec, start)
        return None if z is None else SettledState(z, tick.base.copy(), tick.time_s)
    finally:
        tick.close()


def mujoco_loop_point(
    spec: RunSpec, start: np.ndarray | None = None, kick: bool = True
) -> tuple[LoopVerdict, np.ndarray | None]:
    """The linearised loop of ``spec`` as it runs in MuJoCo, about its settled state, and
    that state (``start``: a neighbouring point's, to begin Newton from: a search's next
    point then costs a few differenced Jacobians). ``kick``: the settled contact is also
    kicked in the scene with every relay in place (:mod:`hydromj.design.kick`), which decides
    whether it rings (about 0.3 s more: docs/timings.json)."""
    tick = _Tick(spec)
    try:
        z = _settled_state(tick, spec, start)
        if z is None:
            return infeasible_verdict("no settled state found"), None
        try:
            jacobian = _jacobian(tick, z)
            tick(z)  # the data at the settled state, the controller's output there
        except HydromjError as exc:
            return infeasible_verdict(f"the settled state cannot be differenced: {exc}"), None
        keep = np.flatnonzero(moving(jacobian)).tolist()
        meas = tick.plant.measure()
        if abs(meas.contact_torque_nm) <= CONTACT_THRESHOLD_NM:
            return infeasible_verdict("no contact at the settled state"), z
        asked = dict(zip(tick.controller.signal_names, tick.last_output.signals, strict=True))
        unsaturated = asked.get("current_unsaturated_a", 0.0)
        limit = spec.feedback.current_limit_a
        if abs(unsaturated) > limit:
            reason = (
                f"the valve saturates at the settled contact: the controller asks "
                f"{unsaturated:.3g} A (limit ±{limit:g} A)"
            )
            return infeasible_verdict(reason), z
        period = 1.0 / spec.run.control_rate_hz
        matrix = jacobian[np.ix_(keep, keep)]
        speeds = tick.speeds()  # both move wherever the link does; else no rotor mode is told
        judged = (
            (keep.index(speeds[0]), keep.index(speeds[1]))
            if speeds and all(k in keep for k in speeds)
            else None
        )
        linear = verdict(matrix, period, meas.angle_rad, -meas.contact_torque_nm, judged)
        if not kick:
            return linear, z
        settled = SettledState(z, tick.base.copy(), tick.time_s)
        kicked = with_kicks(linear, kick_settled(spec, settled))
        if kicked.state == "quiet":  # held still by the relays: how much friction it needs
            kicked = dataclasses.replace(kicked, friction_margin=friction_margin(spec, settled))
        return kicked, z
    finally:
        tick.close()


def with_kicks(linear: LoopVerdict, kicks: tuple[Kick, ...]) -> LoopVerdict:
    """``linear`` with what the kicked settled contact did: the least kick after which it
    rang, and the ripple of the largest kick that rang (of the largest kick, where none
    did: a small kick's cycle is never reported with a larger kick's stillness)."""
    rang = [k for k in kicks if k.rings]
    shown = max(rang or kicks, key=lambda k: k.speed_rad_s)
    return dataclasses.replace(
        linear,
        kicked_rad_s=max(k.speed_rad_s for k in kicks),
        rings_from_rad_s=min(k.speed_rad_s for k in rang) if rang else math.nan,
        ripple_nm=shown.ripple_nm,
        ripple_current_a=shown.ripple_current_a,
        ripple_frequency_hz=shown.frequency_hz,
        kick_error=next((k.error for k in kicks if k.error), ""),
    )


def mujoco_loop_verdict(spec: RunSpec, kick: bool = True) -> LoopVerdict:
    """The linearised loop of ``spec`` as it runs in MuJoCo, about its settled state (and,
    with ``kick``, its settled contact kicked)."""
    return mujoco_loop_point(spec, kick=kick)[0]
