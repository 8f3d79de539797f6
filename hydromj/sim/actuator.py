"""The bridge: MuJoCo's process-global actuator callbacks, dispatched per model and actuator.

MuJoCo has one set of ``mjcb_act_dyn/gain/bias`` callbacks per process. :class:`CallbackHub`
owns them and holds, for each live model (keyed by its C address), the hydraulic actuators it
serves; two simulations in one process therefore never share state.

Per step, for each hydraulic actuator, ``act_dyn`` integrates the hydraulic state over the
MuJoCo step with the implicit integrator (vane angle, speed and valve current held) and writes
``act_dot = (y_next - y) / dt``, so MuJoCo's explicit-Euler activation update lands exactly on
the implicit solution. ``gain`` is 0 and ``bias`` is the vane torque ``D_v (P1 - P2)``, so the
actuator force is the hydraulic torque of the current state.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Callable, Iterator

import mujoco
import numpy as np

from hydromj.errors import CallbackError
from hydromj.hydraulics import N_STATES, pack_parameters, state_scale
from hydromj.hydraulics.integrator import step_activation
from hydromj.hydraulics.layout import CHAMBER1_PRESSURE, CHAMBER2_PRESSURE, P_DV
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
        self.failure: str | None = None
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
            self.failure = (
                f"the hydraulic integrator did not converge at t = {d.time:.6g} s "
                f"(current {self._inputs[0]:.4g} A, vane {self._inputs[1]:.4g} rad, "
                f"{self._inputs[2]:.4g} rad/s)"
            )

    def torque(self, d: mujoco.MjData) -> float:
        """Vane torque ``D_v (P1 - P2)`` of the current state [N·m]."""
        adr = self.act_adr
        return self.vector[P_DV] * (d.act[adr + CHAMBER1_PRESSURE] - d.act[adr + CHAMBER2_PRESSURE])


class CallbackHub:
    """Owner of MuJoCo's global actuator callbacks; dispatches to registered actuators."""

    def __init__(self) -> None:
        self._models: dict[int, dict[int, HydraulicActuator]] = {}

    # MuJoCo callbacks --------------------------------------------------------------------
    def _lookup(self, m: mujoco.MjModel, actuator_id: int) -> HydraulicActuator | None:
        actuators = self._models.get(m._address)
        return None if actuators is None else actuators.get(actuator_id)

    def _act_dyn(self, m: mujoco.MjModel, d: mujoco.MjData, actuator_id: int) -> float:
        actuator = self._lookup(m, actuator_id)
        if actuator is None:  # a user-type actuator nobody registered: fail loudly
            adr = m.actuator_actadr[actuator_id]
            d.act_dot[adr : adr + m.actuator_actnum[actuator_id]] = np.nan
            return 0.0
        actuator.act_dot(m, d)
        return 0.0  # ignored by MuJoCo when actdim > 1

    def _act_gain(self, m: mujoco.MjModel, d: mujoco.MjData, actuator_id: int) -> float:
        return 0.0

    def _act_bias(self, m: mujoco.MjModel, d: mujoco.MjData, actuator_id: int) -> float:
        actuator = self._lookup(m, actuator_id)
        return float("nan") if actuator is None else actuator.torque(d)

    # Installation ------------------------------------------------------------------------
    def install(self) -> None:
        """Install the callbacks (idempotent)."""
        mujoco.set_mjcb_act_dyn(self._act_dyn)
        mujoco.set_mjcb_act_gain(self._act_gain)
        mujoco.set_mjcb_act_bias(self._act_bias)

    def uninstall(self) -> None:
        """Remove the callbacks, if they are ours."""
        if self.is_installed():
            mujoco.set_mjcb_act_dyn(None)
            mujoco.set_mjcb_act_gain(None)
            mujoco.set_mjcb_act_bias(None)

    def is_installed(self) -> bool:
        """True when MuJoCo's three actuator callbacks are this hub's."""
        return (
            mujoco.get_mjcb_act_dyn() == self._act_dyn
            and mujoco.get_mjcb_act_gain() == self._act_gain
            and mujoco.get_mjcb_act_bias() == self._act_bias
        )

    def require_installed(self) -> None:
        """Raise :class:`CallbackError` unless the callbacks are installed."""
        if not self.is_installed():
            raise CallbackError(
                "the hydraulic actuator callbacks are not installed: MuJoCo would step the "
                "actuator with zero dynamics and no torque"
            )

    @contextlib.contextmanager
    def suspended(self) -> Iterator[None]:
        """Remove the callbacks while MuJoCo compiles a model (it refuses to compile with
        Python callbacks installed), then restore them if they were installed."""
        was_installed = self.is_installed()
        self.uninstall()
        try:
            yield
        finally:
            if was_installed:
                self.install()

    # Registry ----------------------------------------------------------------------------
    def register(self, model: mujoco.MjModel, actuators: list[HydraulicActuator]) -> None:
        """Serve ``actuators`` of ``model`` and install the callbacks."""
        self._models[model._address] = {a.actuator_id: a for a in actuators}
        self.install()

    def unregister(self, model: mujoco.MjModel) -> None:
        """Stop serving ``model``; remove the callbacks when no model is left."""
        self._models.pop(model._address, None)
        if not self._models:
            self.uninstall()

    def actuators(self, model: mujoco.MjModel) -> dict[int, HydraulicActuator]:
        """The registered actuators of ``model`` by actuator id."""
        return self._models.get(model._address, {})


HUB = CallbackHub()
"""The one hub: MuJoCo's callbacks are process-global, so there is exactly one owner."""
