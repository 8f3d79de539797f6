"""MuJoCo's process-global actuator callbacks, owned by one hub that dispatches per model
and actuator.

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
import sys
import threading
from collections.abc import Iterator
from functools import cache

import mujoco
import numpy as np

from hydromj.bridge.actuator import HydraulicActuator
from hydromj.bridge.slots import NativeRegistry, dynprm_offset
from hydromj.errors import CallbackError
from hydromj.signals import held_signals

COMPILE_NOTICE_AFTER_S = 1.0
"""A compile still going after this long [s] is numba's first one (the cached load takes
about 0.3 s), and says so on stderr."""


@contextlib.contextmanager
def _compiling() -> Iterator[None]:
    """Around numba's compile of the fast path: a one-line notice on stderr when it takes
    long, and SIGINT/SIGTERM held until it ends, then delivered (an interrupt inside numba's
    compiler was swallowed in some tries, or turned into a RuntimeError)."""
    notice = threading.Timer(
        COMPILE_NOTICE_AFTER_S,
        lambda: print(
            "hydromj: compiling the fast path with numba (once, about 10 s; then cached)",
            file=sys.stderr,
            flush=True,
        ),
    )
    notice.daemon = True
    with held_signals():
        notice.start()
        try:
            yield
        finally:
            notice.cancel()


@cache
def native_callbacks() -> tuple:
    """The three cfuncs ``(act_dyn, act_gain, act_bias)``, compiled (or from the cache)."""
    if dynprm_offset() is None:
        raise RuntimeError("mjModel layout not recognised")
    with _compiling():
        from hydromj.bridge import native_callbacks as compiled

    return compiled.act_dyn, compiled.act_gain, compiled.act_bias


class CallbackHub:
    """Owner of MuJoCo's global actuator callbacks; dispatches to registered actuators."""

    def __init__(self) -> None:
        self._models: dict[int, dict[int, HydraulicActuator]] = {}
        self._registry: NativeRegistry | None = None
        self._native: tuple | None = None  # the cfuncs, once compiled
        self._installed: tuple = (self._act_dyn, self._act_gain, self._act_bias)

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
    def _wanted(self) -> tuple:
        """The callbacks to install: the native ones when every registered actuator has a
        native slot, else the Python ones (which serve every actuator)."""
        actuators = [a for group in self._models.values() for a in group.values()]
        if (
            self._native is not None
            and actuators
            and all(a.native_slot is not None for a in actuators)
        ):
            return tuple(c.ctypes for c in self._native)
        return (self._act_dyn, self._act_gain, self._act_bias)

    def install(self) -> None:
        """Install the callbacks (idempotent)."""
        self._installed = self._wanted()
        dyn, gain, bias = self._installed
        mujoco.set_mjcb_act_dyn(dyn)
        mujoco.set_mjcb_act_gain(gain)
        mujoco.set_mjcb_act_bias(bias)

    def uninstall(self) -> None:
        """Remove the callbacks, if they are ours."""
        if self.is_installed():
            mujoco.set_mjcb_act_dyn(None)
            mujoco.set_mjcb_act_gain(None)
            mujoco.set_mjcb_act_bias(None)

    def is_installed(self) -> bool:
        """True when MuJoCo's three actuator callbacks are the ones this hub installed."""
        dyn, gain, bias = self._installed
        return (
            mujoco.get_mjcb_act_dyn() == dyn
            and mujoco.get_mjcb_act_gain() == gain
            and mujoco.get_mjcb_act_bias() == bias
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
    def register(
        self,
        model: mujoco.MjModel,
        actuators: list[HydraulicActuator],
        data: mujoco.MjData | None = None,
    ) -> None:
        """Serve ``actuators`` of ``model`` and install the callbacks. With ``data`` (the one
        MjData the model is stepped with) they run on the native callbacks where possible."""
        if data is not None and self._native is None:
            self._native = native_callbacks()  # first, so a failed compile registers nothing
        self.unregister(model, reinstall=False)
        self._models[model._address] = {a.actuator_id: a for a in actuators}
        if data is not None:
            if self._registry is None:
                self._registry = NativeRegistry()
            for a in actuators:
                a.attach_native(self._registry, self._registry.register(model, data, a))
        self.install()

    def unregister(self, model: mujoco.MjModel, reinstall: bool = True) -> None:
        """Stop serving ``model``; remove the callbacks when no model is left."""
        for a in self._models.pop(model._address, {}).values():
            if a.native_slot is not None and self._registry is not None:
                self._registry.release(a.native_slot)
                a.attach_native(self._registry, None)
        if not reinstall:
            return
        if self._models:
            self.install()
        else:
            self.uninstall()

    @property
    def served_models(self) -> int:
        """How many models the hub serves now."""
        return len(self._models)

    def actuators(self, model: mujoco.MjModel) -> dict[int, HydraulicActuator]:
        """The registered actuators of ``model`` by actuator id."""
        return self._models.get(model._address, {})


HUB = CallbackHub()
"""The one hub: MuJoCo's callbacks are process-global, so there is exactly one owner."""
