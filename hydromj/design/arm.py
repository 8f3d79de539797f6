"""The design rule for the arm: its whole loop linearised as it runs, at a settled contact.

The state of the loop at a tick is MuJoCo's (joint angles and rates, every actuator's
activation: the supply, each spool and its rate, each chamber's pressure; the sensors' last
readings, which lag the state by a step) and the controller's (every impedance filter, its
force-rate filter and washout, the task space's last joint solution). One tick maps it to
the next: the controller's update, then MuJoCo's steps through the hydraulic callbacks,
the contact as MuJoCo's solver makes it. The rule differences that map centrally (the very
code a run runs, in joint or task space, for N joints), finds the settled contact as its
fixed point (Newton from the run's state at the settling time), and judges the Jacobian's
eigenvalues there: stable when all lie inside the unit circle, *smooth* when every
oscillatory mode is also damped by :data:`~hydromj.design.full_loop.DAMPING_FLOOR`.

It speaks for small motions about a held contact: contact loss, the valves' current limit
and the spools' stroke are where a large motion leaves it.
"""

from __future__ import annotations

import cmath
import dataclasses
import math

import numpy as np

from hydromj.control.impedance_tick import S_SIZE, S_STARTED
from hydromj.design.full_loop import DAMPING_FLOOR
from hydromj.errors import HydromjError, InfeasibleError
from hydromj.hydraulics.circuit_layout import ROTOR_POSITION, ROTOR_RATE
from hydromj.sim.arm_run import ArmRun

AVERAGED_S = 0.1
"""Newton starts from the loop's state averaged over the last this of the run (the same
state where the contact has settled; near the fixed point where it rings about it)."""
NEWTON_ITERATIONS = 12
NEWTON_TOLERANCE = 1e-9
"""The fixed point is taken when a tick moves the scaled state by less than this."""
NEWTON_HALVINGS = 6
"""A Newton step that does not shrink the residual is halved up to this many times (from a
limit cycle's average the loop's contact is far from linear: with the arm's flexible shafts,
full steps on the pressed wall's unstable point at K_f = 8 on 3e4 N/m swung the residual
between 4 and 11 without end)."""


@dataclasses.dataclass(frozen=True)
class ArmLoopVerdict:
    """The linearised arm loop at its settled contact."""

    stable: bool
    spectral_radius: float
    frequency_hz: float  # of the least damped oscillatory mode
    damping_ratio: float  # of that mode (continuous equivalent; < 0: growing)
    wrench: tuple[float, float, float]  # the settled wrench from outside [N, N, N·m]
    states: int  # the loop's moving states
    residual: float  # the fixed point's scaled residual

    @property
    def smooth(self) -> bool:
        """Stable, every oscillatory mode damped at least :data:`DAMPING_FLOOR`."""
        return self.stable and self.damping_ratio >= DAMPING_FLOOR

    @property
    def state(self) -> str:
        """``smooth``, ``oscillatory`` (stable, a mode damped under the floor) or
        ``unstable``."""
        if self.smooth:
            return "smooth"
        return "oscillatory" if self.stable else "unstable"


class ArmLoop:
    """The tick map of an :class:`~hydromj.sim.arm_run.ArmRun` on a flat, scaled state."""

    def __init__(self, run: ArmRun) -> None:
        self.run = run
        m = run.plant.model
        self._parts = [
            ("qpos", m.nq, 1e-7),
            ("qvel", m.nv, 1e-5),
            ("act", m.na, None),
            ("sensordata", m.nsensordata, 1e-4),
        ]
        act_steps = np.full(m.na, 100.0)  # pressures [Pa]
        for b in run.plant.spec.branches:
            act_steps[b.member.act_adr] = 1e-6  # the spool [1]
            act_steps[b.member.act_adr + 1] = 1e-3  # its rate [1/s]
            if b.rotor is not None:  # a folded vane's rotor [rad], [rad/s]
                act_steps[b.member.act_adr + ROTOR_POSITION] = 1e-7
                act_steps[b.member.act_adr + ROTOR_RATE] = 1e-5
        self._act_steps = act_steps

    def state(self) -> np.ndarray:
        d = self.run.plant.data
        plant = np.concatenate([getattr(d, name).copy() for name, *_ in self._parts])
        return np.concatenate([plant, self.run.controller.state_vector()])

    def steps(self) -> np.ndarray:
        """The central differences' steps, one per state, in the states' units; 0 for the
        filters' started flags (constants, not states)."""
        out = []
        for name, size, step in self._parts:
            out.append(self._act_steps if name == "act" else np.full(size, step))
        controller = np.full(len(self.run.controller.state_vector()), 1e-6)
        rows = self.run.controller.n + 3
        controller[S_STARTED : rows * S_SIZE : S_SIZE] = 0.0
        return np.concatenate([*out, controller])

    def set_state(self, x: np.ndarray) -> None:
        d = self.run.plant.data
        k = 0
        for name, size, _ in self._parts:
            getattr(d, name)[:] = x[k : k + size]
            k += size
        self.run.controller.set_state_vector(x[k:])

    def tick(self, x: np.ndarray, time_s: float, warmstart: np.ndarray) -> np.ndarray:
        """The state one tick after ``x`` (at ``time_s``, the solver's warm start fixed)."""
        d = self.run.plant.data
        self.set_state(x)
        d.time = time_s
        d.qacc_warmstart[:] = warmstart
        self.run.start()
        self.run.tick()
        return self.state()


def _frozen(a: np.ndarray) -> np.ndarray:
    """States the tick never moves and nothing reads into (a row of the identity): a pole
    at exactly 1 that nothing excites (the ideal supply, the unused filters)."""
    n = len(a)
    eye = np.eye(n)
    return np.array([np.array_equal(a[j], eye[j]) for j in range(n)])


def arm_loop_verdict(run: ArmRun, settle_s: float) -> ArmLoopVerdict:
    """Run ``run`` to ``settle_s`` (its setpoints held from there on), find the loop's fixed
    point by Newton from the state averaged over the run's last :data:`AVERAGED_S`, and judge
    its linearisation; :class:`InfeasibleError` when no fixed point is found."""
    ticks = round(settle_s / run.period_s)
    averaged = min(ticks // 2, round(AVERAGED_S / run.period_s))
    run.start()
    loop = ArmLoop(run)
    total = None
    for k in range(ticks):
        run.tick()
        if k >= ticks - averaged:
            state = loop.state()
            total = state if total is None else total + state
    time_s = run.plant.time_s
    warmstart = run.plant.data.qacc_warmstart.copy()
    x = loop.state() if total is None else total / averaged
    steps = loop.steps()
    known = np.isfinite(x) & (steps > 0)  # the rest (flags, an unused solution) held as is
    try:
        x, jacobian, residual = _fixed_point(loop, x, steps, time_s, warmstart, known)
    except HydromjError as exc:  # Newton stepped where the plant cannot be (a pressure < 0)
        raise InfeasibleError(
            f"the arm's loop finds no settled contact near its state at {settle_s:g} s "
            f"(Newton left the plant's domain: {exc})"
        ) from None
    if residual >= NEWTON_TOLERANCE:
        raise InfeasibleError(
            f"the arm's loop finds no settled contact near its state at {settle_s:g} s "
            f"(Newton's residual {residual:.3g})"
        )
    keep = ~_frozen(jacobian) & known
    poles = np.linalg.eigvals(jacobian[np.ix_(keep, keep)])
    loop.set_state(x)
    run.start()
    wrench = tuple(float(v) for v in run.measurement().wrench)
    radius = float(np.abs(poles).max())
    frequency, damping = _least_damped(poles, run.period_s)
    return ArmLoopVerdict(
        radius < 1.0, radius, frequency, damping, wrench, int(keep.sum()), residual
    )


def _fixed_point(loop, x, steps, time_s, warmstart, known):
    """Newton on ``tick(x) = x`` from ``x``: the state it ends at, the tick's Jacobian at
    that state (None where Newton did not converge) and the scaled residual there."""
    x = x.copy()

    def scaled_move(state: np.ndarray) -> np.ndarray:
        moved = np.zeros(len(state))
        moved[known] = (loop.tick(state, time_s, warmstart) - state)[known] / steps[known]
        return moved

    moved = scaled_move(x)
    residual = float(np.abs(moved).max()) * 1e-6
    for _ in range(NEWTON_ITERATIONS):
        if residual < NEWTON_TOLERANCE:
            break
        jacobian = _jacobian(loop, x, steps, time_s, warmstart, known)
        keep = ~_frozen(jacobian) & known
        scaled = jacobian[np.ix_(keep, keep)]
        correction = np.zeros(len(x))
        correction[keep] = np.linalg.solve(scaled - np.eye(keep.sum()), -moved[keep] * steps[keep])
        share = 1.0
        for _ in range(NEWTON_HALVINGS + 1):  # the first share that shrinks the residual
            trial = x + share * correction
            trial_moved = scaled_move(trial)
            trial_residual = float(np.abs(trial_moved).max()) * 1e-6
            if trial_residual < residual:
                break
            share *= 0.5
        x, moved, residual = trial, trial_moved, trial_residual
    if residual >= NEWTON_TOLERANCE:
        return x, None, residual  # no fixed point: the caller refuses it
    return x, _jacobian(loop, x, steps, time_s, warmstart, known), residual


def _jacobian(loop, x, steps, time_s, warmstart, known) -> np.ndarray:
    columns = []
    for j, h in enumerate(steps):
        if not known[j]:
            columns.append(np.zeros(len(x)))
            continue
        up, down = x.copy(), x.copy()
        up[j] += h
        down[j] -= h
        columns.append(
            (loop.tick(up, time_s, warmstart) - loop.tick(down, time_s, warmstart)) / (2 * h)
        )
    a = np.column_stack(columns)
    a[~known] = 0.0  # an unused state (a joint solution the joint space never makes)
    if not np.all(np.isfinite(a)):
        raise InfeasibleError("the arm's tick map has a non-finite derivative at its state")
    return a


def _least_damped(poles: np.ndarray, period_s: float) -> tuple[float, float]:
    """Frequency [Hz] and damping ratio of the least damped oscillatory pole (its
    continuous equivalent ``s = ln z / T``); ``(0, 1)`` if none oscillates."""
    best = (0.0, 1.0)
    for z in poles:
        if abs(z.imag) < 1e-9 or abs(z) == 0.0:
            continue
        s = cmath.log(z) / period_s
        zeta = -s.real / abs(s)
        if zeta < best[1]:
            best = (abs(s.imag) / (2 * math.pi), zeta)
    return best
