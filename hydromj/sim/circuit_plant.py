"""A model with a hydraulic circuit simulated by MuJoCo: a private copy of its compiled model,
its data, and its circuit served by the callback hub (every cylinder and the supply
integrated together inside MuJoCo's step), stepped with each valve's current and checked
after every step."""

from __future__ import annotations

import copy
import weakref

import mujoco
import numpy as np

from hydromj.bridge import HUB, blocks
from hydromj.bridge.circuit_blocks import CircuitSpec
from hydromj.errors import DivergenceError
from hydromj.hydraulics.circuit_layout import SPOOL_POSITION
from hydromj.sim.circuit_scene import CircuitScene, check_circuit_step, extensions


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
        self.reset()

    def reset(self, chamber_pa: float | None = None) -> None:
        """Back to the model's initial pose at rest, the circuit's activation as
        :meth:`~hydromj.bridge.circuit_blocks.CircuitSpec.initial_activation` says."""
        mujoco.mj_resetData(self.model, self.data)
        for adr, states in self.spec.initial_activation(chamber_pa).items():
            self.data.act[adr : adr + len(states)] = states
        blocks.data_block(self.model, self.data)[:] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def set_currents(self, currents) -> None:
        """Each valve's current [A], in the order of :attr:`names`."""
        for b, current in zip(self.spec.branches, currents, strict=True):
            self.data.ctrl[b.member.ctrl_adr] = current

    def step(self, steps: int = 1) -> None:
        """Advance ``steps`` MuJoCo steps; :class:`DivergenceError` names the first failure."""
        for _ in range(steps):
            mujoco.mj_step(self.model, self.data)
            if blocks.data_block(self.model, self.data)[blocks.D_FAILED]:
                raise DivergenceError(
                    f"at t = {self.data.time:.6g} s the circuit's implicit step did not converge",
                    self.data.time,
                )
            if not (np.all(np.isfinite(self.data.act)) and np.all(np.isfinite(self.data.qpos))):
                raise DivergenceError(
                    f"at t = {self.data.time:.6g} s the circuit's state is not finite",
                    self.data.time,
                )

    @property
    def supply_pressure_pa(self) -> float:
        """The supply pressure now [Pa]."""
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
