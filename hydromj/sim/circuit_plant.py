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
from hydromj.bridge.circuit_blocks import CircuitSpec
from hydromj.bridge.readings import circuit_state_ok, pressure_problem
from hydromj.errors import DivergenceError, ParameterError
from hydromj.hydraulics.circuit_layout import CAP_PRESSURE, ROD_PRESSURE, SPOOL_POSITION
from hydromj.sim.circuit_scene import CircuitScene, check_circuit_step, extensions, start_pose


class CircuitPlant:
    """One circuit model stepping in MuJoCo. ``timestep_s`` overrides the model's step;
    ``max_substep_s`` bounds the implicit sub-steps (default: one per MuJoCo step).
    ``close`` unregisters from the hub at once (else the garbage collector does)."""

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
        HUB.register_circuit(self.model, self.data, self.spec, self.max_substep_s)
        self._unregister = weakref.finalize(self, HUB.unregister_circuit, self.model, self.spec)
        self.names = tuple(b.member.name for b in self.spec.branches)
        pressures = [self.spec.supply_member.act_adr]
        for b in self.spec.branches:
            pressures += [b.member.act_adr + CAP_PRESSURE, b.member.act_adr + ROD_PRESSURE]
        self.pressure_adrs = np.array(pressures, dtype=np.int64)
        self._warnings = self.data.warning.number  # a live view of MuJoCo's counters
        self.reset()

    def reset(self, chamber_pa: float | None = None) -> None:
        """Back to the run's start pose at rest (:func:`~hydromj.sim.circuit_scene.start_pose`),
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
        mujoco.mj_forward(self.model, self.data)
        self.warnings_at_start = self.data.warning.number.copy()

    def set_currents(self, currents) -> None:
        """Each valve's current [A], in the order of :attr:`names`; a non-finite one is
        refused by name (MuJoCo would zero it, or NaN the whole state)."""
        for b, current in zip(self.spec.branches, currents, strict=True):
            if not math.isfinite(current):
                raise ParameterError(
                    f"the valve current of {b.member.name!r} is {current!r}: it must be finite"
                )
            self.data.ctrl[b.member.ctrl_adr] = current

    def step(self, steps: int = 1, check_each: bool = True) -> None:
        """Advance ``steps`` MuJoCo steps, checking after each (or, ``check_each`` false,
        after the last: a controller tick's, as the compiled loop checks);
        :class:`DivergenceError` names the failure."""
        for _ in range(steps):
            mujoco.mj_step(self.model, self.data)
            if check_each:
                self.check()
        if not check_each:
            self.check()

    def check(self) -> None:
        """Stop loudly on a failed implicit step, a non-finite state, a negative pressure or
        a MuJoCo warning since the start (:func:`~hydromj.bridge.readings.circuit_state_ok`,
        which the compiled loop runs too), naming the culprit."""
        d = self.data
        block = blocks.data_block(self.model, d)
        failed = block[blocks.D_FAILED]
        if circuit_state_ok(
            d.qpos,
            d.qvel,
            d.act,
            self.pressure_adrs,
            self._warnings,
            self.warnings_at_start,
            failed,
        ):
            return
        at = f"simulation diverged at t = {d.time:.6g} s"
        if failed:
            step, substep = block[blocks.D_STEP], block[blocks.D_STEP + 1]
            raise DivergenceError(
                f"{at}: the circuit's implicit step did not converge (MuJoCo step {step:.4g} s, "
                f"sub-steps of {substep:.4g} s)",
                d.time,
            )
        for label, values in (("qpos", d.qpos), ("qvel", d.qvel), ("act", d.act)):
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise DivergenceError(f"{at}: {label}[{bad[0]}] is not finite", d.time)
        pressures = [float(d.act[k]) for k in self.pressure_adrs]
        if not all(p > 0.0 for p in pressures):
            problem = pressure_problem(pressures, [f"act[{k}]" for k in self.pressure_adrs])
            raise DivergenceError(f"{at}: {problem}", d.time)
        if tuple(self._warnings.tolist()) != tuple(self.warnings_at_start.tolist()):
            names = [
                mujoco.mjtWarning(i).name for i in range(len(d.warning)) if d.warning[i].number
            ]
            raise DivergenceError(f"{at}: MuJoCo warning {', '.join(names)}", d.time)
        raise DivergenceError(f"{at}: the state overflows (its sum is not finite)", d.time)

    @property
    def supply_pressure_pa(self) -> float:
        """The supply pressure now [Pa] (an ideal supply's: its setting)."""
        if self.spec.supply.ideal:
            return self.spec.supply.supply_pressure_pa
        return float(self.data.act[self.spec.supply_member.act_adr])

    def branch_states(self) -> np.ndarray:
        """Each cylinder's spool position [1], spool speed [1/s], cap and rod pressures [Pa]
        (rows in the order of :attr:`names`)."""
        return np.array(
            [self.data.act[b.member.act_adr : b.member.act_adr + 4] for b in self.spec.branches]
        )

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
        """Each spool's position [share of its stroke]."""
        return self.branch_states()[:, SPOOL_POSITION]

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
            states.append([plant.supply_pressure_pa, *plant.branch_states().ravel()])
            act.append(plant.data.act.copy())
    finally:
        plant.close()
    return OpenLoopSamples(np.array(times), np.array(qpos), np.array(states), np.array(act))
