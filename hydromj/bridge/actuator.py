"""One hydraulic actuator of one simulation, as the callbacks see it: where it sits in the
compiled model, its packed parameters and its implicit step."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import mujoco
import numpy as np

from hydromj.bridge.slots import NativeRegistry
from hydromj.hydraulics import N_STATES, actuator_torque, pack_parameters, state_scale
from hydromj.hydraulics.integrator import step_activation
from hydromj.params import HydraulicParams


@dataclasses.dataclass(frozen=True)
class ActuatorSpec:
    """Where a hydraulic actuator sits in a compiled model, and the parameters it names."""

    actuator_id: int
    name: str
    joint_id: int
    qpos_adr: int
    dof_adr: int
    act_adr: int
    params: HydraulicParams


class HydraulicActuator:
    """One hydraulic actuator of one simulation: its place, packed parameters and sub-step,
    and ``step_fn``: :func:`hydromj.hydraulics.integrator.step_activation` or its compiled twin.

    ``failure`` holds the message of a step whose implicit solve did not converge.
    """

    def __init__(
        self,
        spec: ActuatorSpec,
        params: HydraulicParams,
        max_substep_s: float,
        step_fn: Callable = step_activation,
    ) -> None:
        self.actuator_id = spec.actuator_id
        self.act_adr = spec.act_adr
        self.qpos_adr = spec.qpos_adr
        self.dof_adr = spec.dof_adr
        self.params = params
        self.max_substep_s = max_substep_s
        self._step = step_fn  # integrator.step_activation or its compiled twin
        self.vector = pack_parameters(params)
        self.scale = state_scale(params)
        self._failure: str | None = None
        self.native_slot: int | None = None  # set when it runs on the native callbacks
        self._registry: NativeRegistry | None = None
        self._inputs = np.zeros(3)
        self._next = np.zeros(N_STATES)

    def act_dot(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """Integrate this actuator's state over one step and write the increment rate."""
        if not self._step(
            d.act,
            d.act_dot,
            d.ctrl,
            d.qpos,
            d.qvel,
            self.actuator_id,
            self.act_adr,
            self.qpos_adr,
            self.dof_adr,
            self.vector,
            self.scale,
            m.opt.timestep,
            self.max_substep_s,
            self._inputs,
            self._next,
        ):
            self._failure = _failure_message(self._inputs)

    def attach_native(self, registry: NativeRegistry, slot: int | None) -> None:
        """Run on the native callbacks through ``slot`` of ``registry`` (None: not possible,
        the Python callbacks serve it)."""
        self._registry = registry
        self.native_slot = slot

    @property
    def failure(self) -> str | None:
        """Why the implicit step failed (the first time it did), or None."""
        if self._failure is None and self._registry is not None and self.native_slot is not None:
            inputs = self._registry.failed(self.native_slot)
            if inputs is not None:
                self._failure = _failure_message(inputs)
        return self._failure

    def torque(self, d: mujoco.MjData) -> float:
        """Vane torque ``D_v (P1 - P2)`` of the current state [N·m]."""
        return actuator_torque(d.act[self.act_adr : self.act_adr + N_STATES], self.vector)


def _failure_message(inputs: np.ndarray) -> str:
    """Which step failed; the loop adds when (the same for both callback paths)."""
    return (
        f"the hydraulic integrator did not converge (current {inputs[0]:.4g} A, "
        f"vane {inputs[1]:.4g} rad, {inputs[2]:.4g} rad/s)"
    )
