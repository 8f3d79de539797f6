"""The full-loop rule over any machine's tick: the loop linearised as it runs, at its fixed point.

The state of the loop at a tick is MuJoCo's (what the run reads: joint angles and rates,
every actuator's activation, i.e. the supply, each spool and its rate, each chamber's
pressure, a folded vane's rotor; the readings that lag the state by a step: the sensors, the
actuators' lengths and rates, and the constraint forces where a vane's controller reads its
hinge's torque from them) and the controller's (:meth:`~hydromj.sim.machine_run.
MachineRun.controller_state`: none for the position servos, every filter for the impedance
controller). One tick maps it to the next: the controller's update, then MuJoCo's steps
through the hydraulic callbacks, contacts as MuJoCo's solver makes them. The rule
differences that map centrally (the very code a run runs), finds its fixed point by Newton
from the run's state where it has settled, and judges the Jacobian's eigenvalues there:
stable when all lie inside the unit circle, *smooth* when every oscillatory mode is also
damped by :data:`~hydromj.design.full_loop.DAMPING_FLOOR`.

It speaks for small motions about a held state: contact loss, a valve's current limit and a
spool's stroke are where a large motion leaves it.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from hydromj.design.differences import central_differences
from hydromj.design.full_loop import DAMPING_FLOOR
from hydromj.design.newton import SETTLED_RESIDUAL, fixed_point, moving, scale_of
from hydromj.design.poles import LoopModes, loop_modes
from hydromj.errors import HydromjError, InfeasibleError, ParameterError
from hydromj.hydraulics.circuit_layout import block_scale, state_base
from hydromj.hydraulics.layout import CHAMBER1_PRESSURE, LINE1_FLOW, PORT1_PRESSURE
from hydromj.sim.machine_run import MachineRun

AVERAGED_S = 0.1
"""Newton starts from the loop's state averaged over the last this of the run (the same
state where it has settled; near the fixed point where it rings about it)."""


AT_STATE_FIELDS = ("qpos", "qvel", "act")
"""The loop's MuJoCo state where its readings are computed at the state (``at_state``)."""


class MachineLoop:
    """The tick map of a :class:`~hydromj.sim.machine_run.MachineRun` (an arm's too) on a
    flat state: the MuJoCo fields the run names (:meth:`~hydromj.sim.machine_run.MachineRun.
    loop_fields`), then its controller's state. ``at_state``: the readings (the sensors, the
    actuators' lengths and rates, the constraint forces) computed at the state by
    ``mj_forward``, as the elbow's rule reads them (:mod:`hydromj.design.linearise`), where
    by default they are states of their own, a MuJoCo step behind, as the run reads them."""

    def __init__(self, run: MachineRun, at_state: bool = False) -> None:
        self.run = run
        self.at_state = at_state
        m = run.plant.model
        fields = run.loop_fields()
        if at_state:
            fields = [(name, step) for name, step in fields if name in AT_STATE_FIELDS]
        self._parts = [(name, getattr(run.plant.data, name).size, step) for name, step in fields]
        act_steps = np.full(m.na, 100.0)  # pressures [Pa]
        packed = run.plant.spec.packed()
        scale = block_scale(packed)
        for k, b in enumerate(run.plant.spec.branches):
            adr = b.member.act_adr
            if b.valve.kind == "jet_pipe":  # 1e-6 of each state's scale, as the elbow's
                base = state_base(packed, k)
                act_steps[adr : adr + PORT1_PRESSURE] = 1e-6 * scale[base : base + PORT1_PRESSURE]
                act_steps[adr + LINE1_FLOW : adr + CHAMBER1_PRESSURE] = (
                    1e-6 * scale[base + LINE1_FLOW : base + CHAMBER1_PRESSURE]
                )
            else:
                act_steps[adr] = 1e-6  # the spool [1]
                act_steps[adr + 1] = 1e-3  # its rate [1/s]
            if b.rotor is not None:  # a folded vane's rotor [rad], [rad/s]
                act_steps[adr + b.rotor_offset] = 1e-7
                act_steps[adr + b.rotor_offset + 1] = 1e-5
        self._act_steps = act_steps

    def where(self, field: str) -> int:
        """Where MuJoCo's ``field`` (``qvel``, ``act``, ...) starts in the flat state."""
        start = 0
        for name, size, _ in self._parts:
            if name == field:
                return start
            start += size
        raise KeyError(f"{field} is not part of the loop's state")

    def state(self) -> np.ndarray:
        d = self.run.plant.data
        plant = np.concatenate([getattr(d, name).copy() for name, *_ in self._parts])
        return np.concatenate([plant, self.run.controller_state()])

    def steps(self) -> np.ndarray:
        """The central differences' steps, one per state, in the states' units; 0 for a
        controller's constants (a filter's started flag)."""
        out = []
        for name, size, step in self._parts:
            out.append(self._act_steps if name == "act" else np.full(size, step))
        return np.concatenate([*out, self.run.controller_steps()])

    def set_state(self, x: np.ndarray) -> None:
        d = self.run.plant.data
        k = 0
        for name, size, _ in self._parts:
            getattr(d, name)[:] = x[k : k + size]
            k += size
        self.run.set_controller_state(x[k:])

    def tick(self, x: np.ndarray, time_s: float, warmstart: np.ndarray) -> np.ndarray:
        """The state one tick after ``x`` (at ``time_s``, the solver's warm start fixed)."""
        d = self.run.plant.data
        self.set_state(x)
        d.time = time_s
        d.qacc_warmstart[:] = warmstart
        if self.at_state:
            mujoco.mj_forward(self.run.plant.model, d)
        self.run.start()
        self.run.tick()
        return self.state()


@dataclasses.dataclass(frozen=True)
class LinearisedLoop:
    """A loop linearised at its fixed point: the state there, the tick's Jacobian, the
    states it moves (``keep``), Newton's scaled residual, the tick's period [s], and the time
    [s] and solver warm start the tick map was taken at."""

    state: np.ndarray
    jacobian: np.ndarray
    keep: np.ndarray
    residual: float
    period_s: float
    time_s: float
    warmstart: np.ndarray
    speeds: tuple[tuple[int, int], ...] = ()  # each folded vane's link and rotor speed

    def poles(self) -> np.ndarray:
        """The eigenvalues of the Jacobian over the states the tick moves."""
        return np.linalg.eigvals(self.jacobian[np.ix_(self.keep, self.keep)])

    def modes(self) -> LoopModes:
        """The loop's modes over the states the tick moves, a folded rotor's own told apart
        (:func:`~hydromj.design.poles.loop_modes`, the elbow's rule's analysis)."""
        kept = np.flatnonzero(self.keep).tolist()
        speeds = tuple(
            (kept.index(link), kept.index(rotor))
            for link, rotor in self.speeds
            if link in kept and rotor in kept
        )
        return loop_modes(self.jacobian[np.ix_(kept, kept)], self.period_s, speeds)


def linearised(
    run: MachineRun,
    settle_s: float,
    what: str,
    held: str = "settled state",
    at_state: bool = False,
) -> LinearisedLoop:
    """Run ``run`` to ``settle_s`` (its setpoints held from there on; its relays set aside,
    :meth:`~hydromj.sim.machine_run.MachineRun.set_relays_aside`; an environment that moves
    by a driver moving until then and held as it stands from there on, as the elbow's rule
    finds it), find the loop's fixed
    point by Newton from the state averaged over the run's last :data:`AVERAGED_S`, and
    linearise it there; :class:`InfeasibleError` when no fixed point is found ("``what``
    finds no ``held`` near its state at ..."). ``at_state``: :class:`MachineLoop`'s."""
    ticks = round(settle_s / run.period_s)
    averaged = min(ticks // 2, round(AVERAGED_S / run.period_s))
    run.set_relays_aside()
    run.start()
    loop = MachineLoop(run, at_state)
    total = None
    for k in range(ticks):
        run.tick()
        if k >= ticks - averaged:
            state = loop.state()
            total = state if total is None else total + state
    run.hold_environment()  # a pole where it stands, a roof as the run left it
    time_s = run.plant.time_s
    warmstart = run.plant.data.qacc_warmstart.copy()
    x = loop.state() if total is None else total / averaged
    steps = loop.steps()
    known = np.isfinite(x) & (steps > 0)  # the rest (flags, an unused solution) held as is

    def tick(state: np.ndarray) -> np.ndarray:
        return loop.tick(state, time_s, warmstart)

    def jacobian(state: np.ndarray) -> np.ndarray:
        return tick_jacobian(loop, state, steps, time_s, warmstart, known)

    where = f"{what} finds no {held} near its state at {settle_s:g} s"
    try:
        x, residual = fixed_point(tick, x, scale_of(x, steps), jacobian, known)
        a = jacobian(x) if residual < SETTLED_RESIDUAL else None
    except HydromjError as exc:  # Newton stepped where the plant cannot be (a pressure < 0)
        raise InfeasibleError(f"{where} (Newton left the plant's domain: {exc})") from None
    if a is None:
        raise InfeasibleError(f"{where} (Newton's residual {residual:.3g})")
    loop.set_state(x)
    run.start()
    keep = moving(a, known)
    speeds = rotor_speeds(loop)
    return LinearisedLoop(x, a, keep, residual, run.period_s, time_s, warmstart, speeds)


def rotor_speeds(loop: MachineLoop) -> tuple[tuple[int, int], ...]:
    """Where each folded vane's hinge speed and rotor speed sit in ``loop``'s flat state."""
    model, spec = loop.run.plant.model, loop.run.plant.spec
    qvel, act = loop.where("qvel"), loop.where("act")
    return tuple(
        (
            qvel + int(model.jnt_dofadr[model.actuator_trnid[b.member.actuator_id, 0]]),
            act + b.member.act_adr + b.rotor_offset + 1,
        )
        for b in spec.branches
        if b.rotor is not None
    )


def tick_jacobian(loop, x, steps, time_s, warmstart, known) -> np.ndarray:
    """The tick map's Jacobian at ``x`` by central differences of ``steps`` (the columns
    and rows of states not ``known`` zero)."""
    a = central_differences(lambda state: loop.tick(state, time_s, warmstart), x, steps, known)
    a[~known] = 0.0  # an unused state (a joint solution the joint space never makes)
    if not np.all(np.isfinite(a)):
        raise InfeasibleError("the loop's tick map has a non-finite derivative at its state")
    return a


class Judged:
    """What a verdict on a tick map's modes says of them, from its ``stable`` and the least
    damped mode's ``damping_ratio`` (shared by the machine's and the arm's verdicts)."""

    stable: bool
    damping_ratio: float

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


@dataclasses.dataclass(frozen=True)
class MachineLoopVerdict(Judged):
    """A machine's linearised loop where it holds still (its servos', its impedance
    controllers', an arm's at its settled contact)."""

    stable: bool
    spectral_radius: float
    frequency_hz: float  # of the least damped oscillatory mode
    damping_ratio: float  # of that mode (continuous equivalent; < 0: growing)
    forces: dict[str, float]  # each actuator's force (a vane's torque) held [N or N·m]
    states: int  # the loop's moving states
    residual: float  # the fixed point's scaled residual
    wrench: tuple[float, float, float] | None = None  # on the tool, from outside [N, N, N·m]
    # A folded vane's rotor swinging on its shaft against a link nearly still, as the tick
    # sees it: its damping is its own (seal drag, shaft, oil), left out of the damping floor
    # as the elbow's rule leaves it (not out of stability); nan where there is none.
    rotor_frequency_hz: float = math.nan
    rotor_damping_ratio: float = math.nan
    # Its settled contact kicked, every relay in place (hydromj.design.machine_kick, where
    # the paper's controller drives a vane); nan where it was not kicked.
    kicked_rad_s: float = math.nan  # the largest kick [rad/s]
    rings_from_rad_s: float = math.nan  # the least kick after which it rang (nan: none)
    ripple_nm: float = math.nan  # the torque ripple after the largest kick [N·m]
    kick_error: str = ""  # why a kicked run stopped (it then rings)

    @property
    def kicked(self) -> bool:
        """Whether the settled contact was kicked (then the kick decides ringing)."""
        return not math.isnan(self.kicked_rad_s)

    @property
    def state(self) -> str:
        """:class:`Judged`'s, or kicked as the elbow's rule's verdict is
        (:attr:`~hydromj.design.full_loop.LoopVerdict.state`): a contact that rings is
        ``oscillatory`` (``unstable`` where its linear loop is), one that holds still
        ``smooth``, or ``quiet`` where its linear loop is not smooth."""
        if not self.kicked:
            return Judged.state.fget(self)
        if math.isnan(self.rings_from_rad_s):
            return "smooth" if self.smooth else "quiet"
        return "oscillatory" if self.stable else "unstable"


def held_time_s(run: MachineRun) -> float:
    """Where a run holds still: its end, every setpoint behind it
    (:meth:`~hydromj.sim.machine_run.MachineRun.last_setpoint`); ParameterError naming the
    setpoints that still move there."""
    end = run.ticks * run.period_s
    what, last = run.last_setpoint()
    if math.isinf(last):
        raise ParameterError(
            f"{what} never stop moving (a sine, or a trajectory not built in): the rule "
            "judges a held state (give setpoints that come to rest)"
        )
    if last >= end - run.period_s:
        raise ParameterError(
            f"{what} move until {last:g} s, the run's end: the rule judges a held state (give "
            "run.duration_s past the last waypoint)"
        )
    return end


def judged_time_s(run: MachineRun) -> tuple[float, bool]:
    """Where the rule judges a run [s], and whether its contact presses there: the end of
    its pressing plateau (:meth:`~hydromj.sim.machine_run.MachineRun.pressing_plateau`: an
    arm's held force), else its end, where it holds still (:func:`held_time_s`, which
    refuses setpoints still moving there)."""
    plateau = run.pressing_plateau()
    return (plateau[1], True) if plateau is not None else (held_time_s(run), False)


def machine_loop_verdict(
    run: MachineRun, settle_s: float | None = None, at_state: bool = False
) -> MachineLoopVerdict:
    """:func:`verdict_and_loop`'s verdict."""
    return verdict_and_loop(run, settle_s, at_state)[0]


def verdict_and_loop(
    run: MachineRun, settle_s: float | None = None, at_state: bool = False
) -> tuple[MachineLoopVerdict, LinearisedLoop]:
    """The rule's verdict on ``run``'s loop held at ``settle_s`` (None: where the rule
    judges it, :func:`judged_time_s`); :class:`InfeasibleError` when it has no fixed point
    there (a contact that slides, servos that leave their state). ``run`` is the rule's
    afterwards: its relays are set aside (:meth:`~hydromj.sim.machine_run.MachineRun.
    set_relays_aside`). ``at_state``: the readings taken at the state, as the elbow's rule
    takes them (:class:`MachineLoop`), not a MuJoCo step behind it as the run takes them."""
    settle_s = judged_time_s(run)[0] if settle_s is None else settle_s
    held = "settled state" if run.pressing_plateau() is None else "settled contact"
    linear = linearised(run, settle_s, "the machine's loop", held, at_state)
    modes = linear.modes()
    wrench = run.wrench_from_outside()  # at the fixed point, as the tick starts there
    loop = MachineLoop(run, at_state)
    loop.tick(linear.state, linear.time_s, linear.warmstart)  # the forces of the held state
    names = [b.member.name for b in run.plant.spec.branches]
    forces = {name: float(f) for name, f in zip(names, run.plant.forces_n(), strict=True)}
    loop.set_state(linear.state)
    run.start()
    moving = int(linear.keep.sum())
    verdict = MachineLoopVerdict(
        modes.spectral_radius < 1.0,
        modes.spectral_radius,
        modes.frequency_hz,
        modes.damping_ratio,
        forces,
        moving,
        linear.residual,
        wrench,
        modes.rotor_frequency_hz,
        modes.rotor_damping_ratio,
    )
    return verdict, linear
