"""A model with a hydraulic circuit simulated by MuJoCo: a private copy of its compiled model,
its data, and its circuit served by the callback hub (every cylinder and the supply
integrated together inside MuJoCo's step), stepped with each valve's current and checked
after every step."""

from __future__ import annotations

import copy
import dataclasses
import math
import weakref
from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from hydromj.bridge import HUB, blocks
from hydromj.bridge.circuit_blocks import CircuitSpec, without_play, write_circuit
from hydromj.bridge.readings import circuit_state_ok, pressure_problem, proof_problem
from hydromj.control.base import Measurement
from hydromj.environments.base import LINK_BODY_JOINT
from hydromj.errors import DivergenceError, ParameterError, SceneError
from hydromj.hydraulics.circuit_layout import SPOOL_POSITION
from hydromj.hydraulics.layout import TIP_POSITION
from hydromj.model.mjcf import start_pose
from hydromj.sim.circuit_scene import CircuitScene, check_circuit_step, extensions
from hydromj.sim.machine_traces import environment_trace
from hydromj.sim.measure import environment_torque


class CircuitPlant:
    """One circuit model stepping in MuJoCo. ``timestep_s`` overrides the model's step;
    ``max_substep_s`` bounds the implicit sub-steps (default: one per MuJoCo step).
    ``close`` unregisters from the hub at once (else the garbage collector does). An
    environment that moves on its own (a swaying pole, a roof that breaks) is run by its
    driver, as the elbow's plant runs it: posed before every step, told the readings at its
    hinge every tick (:meth:`tick_environment`)."""

    def __init__(
        self,
        scene: CircuitScene,
        timestep_s: float | None = None,
        max_substep_s: float | None = None,
    ) -> None:
        self.scene = scene
        self.spec: CircuitSpec = scene.circuit
        self.model = copy.copy(scene.model)
        if timestep_s is not None:
            self.model.opt.timestep = timestep_s
        check_circuit_step(self.model, self.spec, self.model.opt.timestep)
        self.data = mujoco.MjData(self.model)
        self.max_substep_s = max_substep_s or self.model.opt.timestep
        env = scene.environment  # its moving part, checked before the hub serves the model
        self.driver = env.driver(self.model) if env is not None else None
        self.environment_names = tuple(
            environment_trace(name) for name in (self.driver.signal_names if self.driver else ())
        )
        """The traces of the environment's own signals (``environment/angle_rad``...)."""
        self._hinge = self._environment_hinge() if self.driver is not None else None
        HUB.register_circuit(self.model, self.data, self.spec, self.max_substep_s)
        self._unregister = weakref.finalize(self, HUB.unregister_circuit, self.model, self.spec)
        self.names = tuple(b.member.name for b in self.spec.branches)
        pressures = [self.spec.supply_member.act_adr]
        for b in self.spec.branches:
            cap = b.member.act_adr + b.cap_offset
            pressures += [cap, cap + 1]
        self.pressure_adrs = np.array(pressures, dtype=np.int64)
        # The lowest proof pressure each of the pressures loads [Pa], and whose.
        self.proofs = proof_pressures(self.spec)
        self.proof_pa = np.array([proof for proof, _ in self.proofs])
        self._warnings = self.data.warning.number  # a live view of MuJoCo's counters
        self.reset()

    def _environment_hinge(self) -> tuple[int, int, tuple[int, int] | None]:
        """Where the environment's driver reads: the qpos and dof addresses of the hinge its
        face meets (:data:`~hydromj.environments.base.LINK_BODY_JOINT`) and the act addresses
        of the cap and rod pressures of the vane on it (None: no vane)."""
        m = self.model
        joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, LINK_BODY_JOINT)
        if joint < 0:  # its loader checked the environment's build, which needs the hinge
            raise SceneError(
                f"the environment's driver reads the hinge {LINK_BODY_JOINT!r}, which the "
                "model lacks"
            )
        chambers = None
        for b in self.spec.branches:
            on_joint = int(m.actuator_trntype[b.member.actuator_id]) == mujoco.mjtTrn.mjTRN_JOINT
            if on_joint and int(m.actuator_trnid[b.member.actuator_id, 0]) == joint:
                cap = b.member.act_adr + b.cap_offset
                chambers = (cap, cap + 1)
        return int(m.jnt_qposadr[joint]), int(m.jnt_dofadr[joint]), chambers

    def reset(self, chamber_pa: float | None = None) -> None:
        """Back to the run's start pose at rest (:func:`~hydromj.model.mjcf.start_pose`),
        the circuit's activation as
        :meth:`~hydromj.bridge.circuit_blocks.CircuitSpec.initial_activation` says."""
        start_pose(self.model, self.data)
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_transmission(self.model, self.data)  # the actuator lengths, for the rotors
        positions = extensions(self.model, self.data, self.spec)
        for adr, states in self.spec.initial_activation(positions, chamber_pa).items():
            self.data.act[adr : adr + len(states)] = states
        blocks.data_block(self.model, self.data)[:] = 0.0
        if self.driver is not None:
            self.driver.reset(self.model, self.data)
        mujoco.mj_forward(self.model, self.data)
        self.warnings_at_start = self.data.warning.number.copy()

    def hold_environment(self) -> None:
        """The environment held as it stands now from here on (a pole where it was last
        posed, a roof whole or broken as it is): its driver set aside, and its traces (a
        design rule's plant: a motion of the environment's own has no fixed point)."""
        self.driver = None
        self.environment_names = ()

    def tick_environment(self) -> None:
        """The environment's driver, if any, sees the readings at its hinge now: the time
        [s], the hinge's angle [rad] and rate [rad/s], the vane's chamber pressures [Pa]
        (NaN: no vane on it) and the torque the environment applies to it [N·m] (a roof
        decides here whether it breaks)."""
        if self.driver is None:
            return
        qpos, dof, chambers = self._hinge
        d = self.data
        p1 = float(d.act[chambers[0]]) if chambers else math.nan
        p2 = float(d.act[chambers[1]]) if chambers else math.nan
        torque = environment_torque(self.model, d, dof)
        meas = Measurement(d.time, float(d.qpos[qpos]), float(d.qvel[dof]), p1, p2, torque)
        self.driver.tick(self.model, d, meas)

    def environment_signals(self) -> list[float]:
        """The environment's own signals now (:attr:`environment_names`)."""
        return list(self.driver.signals()) if self.driver is not None else []

    def set_play_aside(self) -> None:
        """Every jet pipe's torque-motor play at 0, its blocks written again (a design rule's
        plant: :func:`~hydromj.bridge.circuit_blocks.without_play`); nothing where there is
        no jet pipe."""
        if any(b.valve.kind == "jet_pipe" for b in self.spec.branches):
            self.spec = without_play(self.spec)
            write_circuit(self.model, self.spec, blocks.MODE_COMPILED, self.max_substep_s)

    def set_currents(self, currents) -> None:
        """Each valve's current [A], in the order of :attr:`names`; a non-finite one is
        refused by name (MuJoCo would zero it, or NaN the whole state)."""
        for b, current in zip(self.spec.branches, currents, strict=True):
            if not math.isfinite(current):
                raise ParameterError(valve_current_refusal(b.member.name, current))
            self.data.ctrl[b.member.ctrl_adr] = current

    def step(self, steps: int = 1, check_each: bool = True) -> None:
        """Advance ``steps`` MuJoCo steps, checking after each (or, ``check_each`` false,
        after the last: a controller tick's, as the compiled loop checks);
        :class:`DivergenceError` names the failure."""
        start, dt = self.data.time, self.model.opt.timestep
        posed = self.driver if self.driver is not None and self.driver.per_step else None
        for k in range(steps):
            if posed is not None:  # a moving environment is posed before every step
                posed.step(self.model, self.data)
            mujoco.mj_step(self.model, self.data)
            if check_each:
                self.check(start + (k + 1) * dt)
        if not check_each:
            self.check(start + steps * dt)

    def check(self, time_s: float | None = None) -> None:
        """Stop loudly on a failed implicit step, a non-finite state, a negative pressure, one
        past a part's proof pressure or a MuJoCo warning since the start
        (:func:`~hydromj.bridge.readings.circuit_state_ok`, which the compiled loop runs too),
        naming the culprit, at ``time_s`` [s] (the step's end; default the data's time, which
        MuJoCo's answer to a bad acceleration resets to 0)."""
        d = self.data
        time_s = d.time if time_s is None else time_s
        block = blocks.data_block(self.model, d)
        failed = block[blocks.D_FAILED]
        if circuit_state_ok(
            d.qpos,
            d.qvel,
            d.act,
            self.pressure_adrs,
            self.proof_pa,
            self._warnings,
            self.warnings_at_start,
            failed,
        ):
            return
        at = f"simulation diverged at t = {time_s:.6g} s"
        if failed:
            step, substep = block[blocks.D_STEP], block[blocks.D_STEP + 1]
            raise DivergenceError(
                f"{at}: the circuit's implicit step did not converge (MuJoCo step {step:.4g} s, "
                f"sub-steps of {substep:.4g} s)",
                time_s,
            )
        for label, values in (("qpos", d.qpos), ("qvel", d.qvel), ("act", d.act)):
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise DivergenceError(f"{at}: {label}[{bad[0]}] is not finite", time_s)
        pressures = [float(d.act[k]) for k in self.pressure_adrs]
        named = self.pressure_names()
        if not all(p > 0.0 for p in pressures):
            raise DivergenceError(f"{at}: {pressure_problem(pressures, named)}", time_s)
        problem = proof_problem(pressures, named, self.proofs)
        if problem is not None:
            raise DivergenceError(f"{at}: {problem}", time_s)
        if tuple(self._warnings.tolist()) != tuple(self.warnings_at_start.tolist()):
            names = [
                mujoco.mjtWarning(i).name for i in range(len(d.warning)) if d.warning[i].number
            ]
            raise DivergenceError(f"{at}: MuJoCo warning {', '.join(names)}", time_s)
        raise DivergenceError(f"{at}: the state overflows (its sum is not finite)", time_s)

    def pressure_names(self) -> list[str]:
        """What each of :attr:`pressure_adrs` is: ``supply``, ``boom cap``, ``boom rod``..."""
        names = ["supply"]
        for b in self.spec.branches:
            names += [f"{b.member.name} cap", f"{b.member.name} rod"]
        return names

    @property
    def supply_pressure_pa(self) -> float:
        """The supply pressure now [Pa] (an ideal supply's: its setting)."""
        if self.spec.supply.ideal:
            return self.spec.supply.supply_pressure_pa
        return float(self.data.act[self.spec.supply_member.act_adr])

    def branch_states(self) -> np.ndarray:
        """Each branch's valve and chamber states (rows in the order of :attr:`names`): a
        spool valve's position [1], speed [1/s], cap and rod pressures [Pa]; a jet pipe's nine
        (:data:`~hydromj.hydraulics.layout.STATE_NAMES`). Branches of both kinds: use
        :meth:`circuit_states`."""
        sizes = {b.hydraulic_states for b in self.spec.branches}
        if len(sizes) > 1:
            raise ValueError("the branches' valves differ: use circuit_states()")
        return np.array([self._own_states(b) for b in self.spec.branches])

    def circuit_states(self) -> np.ndarray:
        """The circuit's state (:mod:`~hydromj.hydraulics.circuit_layout`): the supply
        pressure [Pa], then each branch's valve and chamber states."""
        own = [self._own_states(b) for b in self.spec.branches]
        return np.concatenate([[self.supply_pressure_pa], *own])

    def _own_states(self, b) -> np.ndarray:
        return self.data.act[b.member.act_adr : b.member.act_adr + b.hydraulic_states].copy()

    def extensions_m(self) -> np.ndarray:
        """Each cylinder's extension [m]."""
        return extensions(self.model, self.data, self.spec)

    def forces_n(self) -> np.ndarray:
        """Each cylinder's force on its transmission in the last step [N]: what the callbacks
        handed MuJoCo (the pressures at that step's end: :mod:`.native_callbacks`)."""
        return np.array(
            [self.data.actuator_force[b.member.actuator_id] for b in self.spec.branches]
        )

    def spools(self) -> np.ndarray:
        """Each valve's position: a spool's [share of its stroke], a jet pipe's tip [share of
        its jet's radius]."""
        return np.array(
            [
                self.data.act[b.member.act_adr + TIP_POSITION] / b.valve.jet_radius_m
                if b.valve.kind == "jet_pipe"
                else self.data.act[b.member.act_adr + SPOOL_POSITION]
                for b in self.spec.branches
            ]
        )

    def close(self) -> None:
        """Stop serving the model now."""
        self._unregister()

    @property
    def time_s(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)


@dataclasses.dataclass(frozen=True)
class OpenLoopSamples:
    """A plant driven open loop, sampled: times [s], MuJoCo's ``qpos``, the circuit's states
    (the supply pressure, then each branch's four: :class:`~hydromj.sim.circuit_reference.
    MachineTrace`'s layout) and MuJoCo's whole activation (a folded vane's rotor in it)."""

    time_s: np.ndarray
    qpos: np.ndarray
    states: np.ndarray
    act: np.ndarray


def sample_open_loop(
    scene: CircuitScene,
    currents: Callable[[float], Sequence[float]],
    timestep_s: float,
    duration_s: float,
    samples: int,
) -> OpenLoopSamples:
    """Step ``scene``'s plant at ``timestep_s`` [s] with the valve currents ``currents(t)``
    [A] set before every step, and sample it ``samples`` times, every ``duration_s /
    samples`` (the first a period in: the samples of a BDF reference on ``samples + 1``
    points, less its start)."""
    plant = CircuitPlant(scene, timestep_s=timestep_s)
    per_sample = round(duration_s / samples / timestep_s)
    times, qpos, states, act = [], [], [], []
    try:
        for _ in range(samples):
            for _ in range(per_sample):
                plant.set_currents(currents(plant.time_s))
                plant.step()
            times.append(plant.time_s)
            qpos.append(plant.data.qpos.copy())
            states.append(plant.circuit_states())
            act.append(plant.data.act.copy())
    finally:
        plant.close()
    return OpenLoopSamples(np.array(times), np.array(qpos), np.array(states), np.array(act))


def proof_pressures(spec) -> list[tuple[float, str]]:
    """The lowest proof pressure [Pa] of the parts each of a circuit's pressures loads, and
    whose (for the check's message): the supply's line feeds every valve's pressure port, a
    chamber its valve's work port and its actuator."""
    valves = [
        (
            b.valve.proof_pressure_pa,
            f"{b.member.name}'s valve (hydraulics.{b.member.name}.valve.proof_pressure_pa)",
        )
        for b in spec.branches
    ]
    supply = (
        spec.supply.proof_pressure_pa,
        f"the supply {spec.supply_member.name!r} (supply.proof_pressure_pa)",
    )
    proofs = [min([supply, *valves], key=lambda proof: proof[0])]
    for b, valve in zip(spec.branches, valves, strict=True):
        name, kind = b.member.name, b.actuator.kind
        actuator = (
            b.actuator.proof_pressure_pa,
            f"{name}'s {kind} (hydraulics.{name}.{kind}.proof_pressure_pa)",
        )
        proofs += [min(valve, actuator, key=lambda proof: proof[0])] * 2
    return proofs


def valve_current_refusal(name: str, current: float) -> str:
    """The refusal of a valve current that is not finite (MuJoCo would zero it, or NaN the
    whole state)."""
    return f"the valve current of {name!r} is {float(current)!r}: it must be finite"
