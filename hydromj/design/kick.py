"""The settled contact kicked: the design rule's check of what its linear loop leaves out.

The linearised loop (:mod:`hydromj.design.linearise`) says whether small motions about the
settled contact grow. It leaves out three relays with no linear twin: the torque motor's play
(±0.01 A), the joints' Coulomb friction (with the feed-forward's term for it) and the
valve current's limit; and the valve's flow law beyond its tangent. Here the scene itself
(every one of them in place) starts at the loop's settled state, the link's speed is kicked,
and the contact is judged over its last second as a run's settled contact is judged
(:func:`hydromj.design.settled.judge_settled`):

- a lightly damped or unstable linear mode that dies in the play and the friction is
  *quiet*: the contact holds still;
- one that rings on is a limit cycle, measured: its torque ripple, the valve current's
  ripple and its frequency.

The kicks are :data:`KICK_FRACTIONS` of the trajectory's peak speed (at least
:data:`KICK_FLOOR_RAD_S`): a small disturbance and one the size of the impact. The setpoints
are held where the contact settles, as the linearised tick holds them.

    kicks = kick_settled(spec, settled_state(spec))   # one Kick per speed
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from hydromj.design.settled import judge_settled
from hydromj.errors import HydromjError

if TYPE_CHECKING:  # the spec imports the simulation: no import at run time
    from hydromj.spec import RunSpec

KICK_FRACTIONS = (0.05, 1.0)
"""The kicks, as fractions of the trajectory's peak speed: a small disturbance, and one the
size of the impact."""
KICK_FLOOR_RAD_S = 0.1
"""The least peak speed the kicks scale from [rad/s] (a trajectory that holds still)."""
KICK_S = 3.0
"""How long a kicked contact runs [s]: its last second is judged, as a 3 s run's is. (At
2 s, stick-slip that dies out by 3 s still counted as ringing on two map points where the
plant settles.)"""
JUDGED_S = 1.0
"""The kicked contact's judged window: its last second [s]."""
STATE_SIGNATURE = mujoco.mjtState.mjSTATE_INTEGRATION
"""What a loop state starts from: MuJoCo's whole integration state (warm start included, so
that the constraint solver starts each differenced tick alike)."""


@dataclasses.dataclass(frozen=True)
class Kick:
    """One kicked settled contact, judged over its last second."""

    speed_rad_s: float  # the kick added to the link's speed [rad/s]
    rings: bool  # ripple over 1 % of the mean torque, contact lost, or the run failed
    torque_nm: float  # the mean torque on the environment there [N·m]
    ripple_nm: float  # half the peak-to-peak of the torque about its trend [N·m]
    ripple_current_a: float  # half the peak-to-peak of the valve current there [A]
    frequency_hz: float  # the torque's strongest frequency (0 when it holds still) [Hz]
    error: str = ""  # why the kicked run stopped (then it rings)


SPEED_SAMPLES = 20001
"""At most this many samples of the trajectory find its peak speed (a long run's are spread
over it; a 1 s rise in a 600 s run still gets 33)."""


@dataclasses.dataclass(frozen=True)
class SettledState:
    """Where the loop settles: the tick map's fixed point."""

    vector: np.ndarray  # qpos, qvel, act and the controller's state
    integration_state: np.ndarray  # MuJoCo's integration state it was found in
    time_s: float  # the setpoints' time there [s]


def kick_speeds(spec: RunSpec) -> tuple[float, ...]:
    """The kicks for ``spec`` [rad/s]: :data:`KICK_FRACTIONS` of its trajectory's peak speed
    over the run (sampled at the control rate, at most :data:`SPEED_SAMPLES` times), at
    least :data:`KICK_FLOOR_RAD_S`."""
    ticks = max(2, round(spec.run.duration_s * spec.run.control_rate_hz) + 1)
    times = np.linspace(0.0, spec.run.duration_s, min(ticks, SPEED_SAMPLES))
    peak = max(abs(spec.trajectory(float(t)).velocity_rad_s) for t in times)
    return tuple(fraction * max(peak, KICK_FLOOR_RAD_S) for fraction in KICK_FRACTIONS)


def place(sim, start: np.ndarray, z: np.ndarray, time_s: float, kick_rad_s: float = 0.0) -> None:
    """Put ``sim`` in the flat loop state ``z`` (``qpos, qvel, act`` and the controller's
    state): MuJoCo's integration state ``start`` (warm start, controls, applied forces, user
    data) with ``z``'s part of it, the link's speed raised by ``kick_rad_s``, at ``time_s``
    [s], forward computed; then the controller's state."""
    m, d = sim.model, sim.data
    nq, nv, na = m.nq, m.nv, m.na
    mujoco.mj_setState(m, d, start, STATE_SIGNATURE)
    d.qpos[:] = z[:nq]
    d.qvel[:] = z[nq : nq + nv]
    d.act[:] = z[nq + nv : nq + nv + na]
    d.qvel[sim.plant.scene.elbow_dof_adr] += kick_rad_s
    d.time = time_s
    mujoco.mj_forward(m, d)
    sim.controller.set_state(tuple(z[nq + nv + na :]))


def _kicked(sim, start: np.ndarray, z: np.ndarray, time_s: float, speed: float) -> Kick:
    """Run ``sim`` from the settled state ``z`` (``start``: MuJoCo's integration state it
    was found in) with the link's speed kicked by ``speed`` [rad/s]."""
    d = sim.data
    plant, controller = sim.plant, sim.controller
    period = 1.0 / sim.config.control_rate_hz
    controller.reset(period)  # the controller's other parts as a run starts them
    place(sim, start, z, time_s, speed)
    ticks = round(KICK_S / period)
    judged = round(JUDGED_S / period)
    torque = np.empty(ticks)
    current = np.empty(ticks)
    for k in range(ticks):
        d.time = time_s  # the setpoints held where the contact settles
        meas = plant.measure()
        try:
            out = controller.update(meas)
            plant.apply(out.current_a)
            plant.advance()
        except HydromjError as exc:
            nan = math.nan
            return Kick(speed, True, nan, nan, nan, nan, f"the kicked contact failed: {exc}")
        torque[k] = -meas.contact_torque_nm
        current[k] = out.current_a
    settled = judge_settled(torque[-judged:], period)
    return Kick(
        speed,
        settled.oscillating,
        settled.mean_nm,
        settled.ripple_nm,
        float(np.ptp(current[-judged:]) / 2),
        settled.frequency_hz,
    )


def kick_settled(
    spec: RunSpec, settled: SettledState, friction_scale: float = 1.0
) -> tuple[Kick, ...]:
    """``spec``'s scene, every relay in place, kicked at each of :func:`kick_speeds` from
    its ``settled`` state (:func:`hydromj.design.linearise.settled_state`), the setpoints held
    where it settled. ``friction_scale`` scales the joints' Coulomb friction (0: none; the
    feed-forward keeps its term either way): to measure what that relay does."""
    with spec.build() as sim:
        sim.model.dof_frictionloss[:] *= friction_scale
        return tuple(
            _kicked(sim, settled.integration_state, settled.vector, settled.time_s, speed)
            for speed in kick_speeds(spec)
        )


FRICTION_MARGIN_STEPS = 6
"""Bisections of :func:`friction_margin`: the share to within 1/64."""


def friction_margin(spec: RunSpec, settled: SettledState) -> float:
    """The least share of the scene's joint Coulomb friction (every joint's ``frictionloss``
    scaled together; the feed-forward keeps its term, as a machine's friction is not its
    model's) with which every kick still leaves the settled contact still, to within
    1/2^:data:`FRICTION_MARGIN_STEPS`; 0 where it holds with none. A *quiet* verdict leans
    on that friction: a machine with less than this share rings where the rule said still."""

    def still(scale: float) -> bool:
        return not any(k.rings for k in kick_settled(spec, settled, friction_scale=scale))

    if still(0.0):
        return 0.0
    low, high = 0.0, 1.0  # rings with none, still with all of it (the verdict was quiet)
    for _ in range(FRICTION_MARGIN_STEPS):
        middle = 0.5 * (low + high)
        low, high = (low, middle) if still(middle) else (middle, high)
    return high
