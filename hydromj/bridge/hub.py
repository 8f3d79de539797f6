"""MuJoCo's process-global actuator callbacks, owned by one hub.

MuJoCo has one set of ``mjcb_act_dyn/gain/bias`` callbacks per process. The hub installs the
native ones (:mod:`~hydromj.bridge.native_callbacks`) once, the first time a simulation
needs them, and never swaps or removes them: they serve every hydraulic actuator of every
model, on every path and thread, from what the model and data carry themselves
(:mod:`~hydromj.bridge.blocks`). Two simulations therefore never share state, a compile or a
new simulation in one thread cannot disturb a step in another, and copies of a model and its
data (rollouts, batches) step correctly.

Per step, for each hydraulic actuator, ``act_dyn`` integrates its block over the MuJoCo step
with the implicit integrator (the valve current held; the vane's angle and speed held, or a
folded actuator's rotor integrated too, the link turning at its speed) and writes
``act_dot = (y_next - y) / dt``, so MuJoCo's explicit-Euler activation update lands exactly on
the implicit solution (on the plain path, Python computes that step between ``mj_step1`` and
``mj_step2`` and the callback hands it over). ``gain`` is 0 and ``bias`` is the torque of the
current state on the driven joint: the vane's ``D_v (P1 - P2)``, or a folded actuator's shaft
torque (:func:`~hydromj.hydraulics.rotor.joint_torque`).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import threading
from collections.abc import Callable, Iterator
from functools import cache
from pathlib import Path

import mujoco

from hydromj.bridge import blocks, circuit_blocks
from hydromj.bridge.compile_cache import callbacks_cache_stamp, library_path
from hydromj.bridge.structs import struct_layout
from hydromj.errors import CallbackError
from hydromj.signals import held_signals

COMPILE_NOTICE_AFTER_S = 1.0
"""A compile still going after this long [s] is numba's first one (the cached load takes
about 0.3 s), and says so on stderr."""
QUIET_COMPILE = "HYDROMJ_COMPILE_NOTICE"
"""Set to ``0`` in the environment of processes that should not say it (a sweep's local
workers: the sweep compiles once in its own process first and says it there)."""


def _cache_is_fresh() -> bool:
    """Whether the native callbacks and the step they compile in will load from the cache."""
    from hydromj.hydraulics import compiled

    native = str(Path(__file__).with_name("native_callbacks.py"))
    callbacks = ("act_dyn", "act_gain", "act_bias")
    return compiled.cache_is_fresh(
        native, callbacks, callbacks_cache_stamp()
    ) and compiled.cache_is_fresh(
        compiled.__file__, ("step_activation",), source=compiled.integrator.__file__
    )


_NOTICE_SAID = threading.Event()
"""Set once the compile notice is said: the process's one flag of its own, so a first run
that compiles the callbacks, then a loop, says it once."""


@contextlib.contextmanager
def compiling(fresh: Callable[[], bool] = _cache_is_fresh) -> Iterator[None]:
    """Around numba's compile of the fast path (``fresh``: whether its cache will load):
    a one-line notice on stderr when it takes long and a compile it is (not a slow load of
    a fresh cache: that is said nowhere), and
    SIGINT/SIGTERM held until it ends, then delivered (an interrupt inside numba's compiler
    was swallowed in some tries, or turned into a RuntimeError)."""

    def say() -> None:
        if not _NOTICE_SAID.is_set():  # once a process: a first run compiles several pieces
            _NOTICE_SAID.set()
            print(
                "hydromj: compiling the fast path with numba (once, about 10 s; then cached)",
                file=sys.stderr,
                flush=True,
            )

    notice = threading.Timer(COMPILE_NOTICE_AFTER_S, say)
    notice.daemon = True
    with held_signals():
        if os.environ.get(QUIET_COMPILE, "1") != "0" and not fresh():
            notice.start()
        try:
            yield
        finally:
            notice.cancel()


@cache
def native_callbacks() -> tuple:
    """The three cfuncs ``(act_dyn, act_gain, act_bias)``, compiled (or from the cache)."""
    if struct_layout() is None:
        raise CallbackError(
            f"this MuJoCo build ({mujoco.__version__}): mjModel/mjData layout not recognised"
        )
    with compiling():
        try:
            from hydromj.bridge import native_callbacks as compiled
        except Exception as exc:  # numba's on-disk cache unreadable (corrupt, truncated)
            _drop_cache(exc)
            try:
                from hydromj.bridge import native_callbacks as compiled
            except Exception as again:  # nor writable (a full disk): go without it
                compiled = _uncached(again)
    return compiled.act_dyn, compiled.act_gain, compiled.act_bias


def _uncached(exc: Exception):
    """The native callbacks compiled without numba's disk cache, saying so once."""
    from hydromj.hydraulics import compiled

    print(
        f"hydromj: numba's cache of the fast path cannot be used ({type(exc).__name__}: "
        f"{exc}); compiling without it (about 10 s at every start)",
        file=sys.stderr,
        flush=True,
    )
    os.environ[compiled.NO_CACHE] = "0"
    compiled.compiled_step_activation.cache_clear()
    compiled.compiled_step_circuit.cache_clear()
    compiled.compiled_advance.cache_clear()
    sys.modules.pop("hydromj.bridge.native_callbacks", None)
    try:
        from hydromj.bridge import native_callbacks
    except Exception as again:
        raise CallbackError(
            f"the fast path does not compile ({type(again).__name__}: {again}); use the plain "
            "path (run.fast_path=false)"
        ) from None
    return native_callbacks


def _drop_cache(exc: Exception) -> None:
    """Clear numba's cache of the fast path after it failed to load, saying so once."""
    from hydromj.hydraulics import compiled, integrator

    sys.modules.pop("hydromj.bridge.native_callbacks", None)
    for module_file in (integrator.__file__, str(Path(__file__).with_name("native_callbacks.py"))):
        compiled.clear_cache(module_file)
    print(
        f"hydromj: numba's cache of the fast path failed ({type(exc).__name__}: {exc}); "
        "cleared it, compiling again",
        file=sys.stderr,
        flush=True,
    )


class CallbackHub:
    """Owner of MuJoCo's global actuator callbacks (the native ones, installed once) and of
    the count of models they serve."""

    def __init__(self) -> None:
        self._served: set[int] = set()
        self._lock = threading.Lock()
        self._installed: tuple | None = None  # the C addresses, once installed
        self._objects: tuple = (None, None, None)  # the ctypes objects handed to MuJoCo
        self._previous: list = [None, None, None]  # the callbacks there before (kept alive)

    def install(self) -> None:
        """Compile (or load) the native callbacks and install them; where MuJoCo's actuator
        callbacks are not ours (the first time, or after something replaced or cleared
        them), what is there is kept as the previous callbacks (:mod:`.chain`), which then
        serve every actuator that is not ours."""
        if self.is_installed():
            return
        native = native_callbacks()
        from hydromj.bridge import chain  # numba's: loaded with the callbacks, not before

        with self._lock:
            if self.is_installed():
                return
            mine = tuple(c.ctypes for c in native)
            addresses = tuple(c.address for c in native)
            current = _current_callbacks()
            for k, (obj, address) in enumerate(current):
                if address in addresses:
                    continue  # ours already (a partial replacement): keep the previous one
                if obj is not None and not _is_native(obj):
                    raise CallbackError(python_callback_message([_NAMES[k]]))
                chain.PREVIOUS[k] = address or 0
                self._previous[k] = obj  # kept alive while MuJoCo may call it
            for setter, callback in zip(_SETTERS, mine, strict=True):
                setter(callback)
            self._objects = mine
            self._installed = addresses
            clear_builtin_timer()

    def is_installed(self) -> bool:
        """True when MuJoCo's three actuator callbacks are the native ones installed here
        (checked every tick: the very objects set first, their addresses only otherwise)."""
        if self._installed is None:
            return False
        current = (
            mujoco.get_mjcb_act_dyn(),
            mujoco.get_mjcb_act_gain(),
            mujoco.get_mjcb_act_bias(),
        )
        if all(c is mine for c, mine in zip(current, self._objects, strict=True)):
            return True
        return tuple(_address_of(c) for c in current) == self._installed

    def require_installed(self) -> None:
        """Make sure the callbacks are installed: where something replaced or cleared them
        since, install them again (what replaced them serves the actuators that are not
        ours); :class:`CallbackError` if that cannot be done."""
        if not self.is_installed():
            self.install()

    def register(self, model: mujoco.MjModel, data: mujoco.MjData, actuator, mode: float) -> None:
        """Serve ``actuator`` of ``model`` (a private copy: its parameter block is written
        here), checked with ``data``, on the compiled or the handed-over step (``mode``)."""
        self._prepare(model, data)
        blocks.write_block(model, actuator, mode)
        with self._lock:
            self._served.add(model._address)

    def register_circuit(
        self, model: mujoco.MjModel, data: mujoco.MjData, spec, substep_s: float
    ) -> None:
        """Serve the circuit ``spec`` (a :class:`~hydromj.bridge.circuit_blocks.CircuitSpec`)
        of ``model`` (a private copy), checked with ``data``, on the compiled step."""
        self._prepare(model, data)
        circuit_blocks.write_circuit(model, spec, blocks.MODE_COMPILED, substep_s)
        with self._lock:
            self._served.add(model._address)

    def unregister_circuit(self, model: mujoco.MjModel, spec) -> None:
        """Stop serving ``model``'s circuit: stepping it anyway is a NaN."""
        circuit_blocks.clear_circuit(model, spec)
        with self._lock:
            self._served.discard(model._address)

    def _prepare(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Room for the blocks, the callbacks installed, the structs readable."""
        layout = struct_layout()
        if not blocks.reserved(model):
            raise CallbackError(
                "the model was not compiled with room for the hydraulic actuator's blocks "
                "(compile scenes with hydromj.model.mjcf.compile_model)"
            )
        self.install()
        if layout is None or not layout.matches(model, data):
            raise CallbackError(
                f"this MuJoCo build ({mujoco.__version__}): the callbacks cannot read this "
                "model's structs"
            )

    def unregister(self, model: mujoco.MjModel, actuator_id: int) -> None:
        """Stop serving ``model``: its block is unmarked, so stepping it anyway is a NaN."""
        blocks.clear_block(model, actuator_id)
        with self._lock:
            self._served.discard(model._address)

    @property
    def served_models(self) -> int:
        """How many models the hub serves now."""
        return len(self._served)


_NAMES = ("mjcb_act_dyn", "mjcb_act_gain", "mjcb_act_bias")
_SETTERS = (mujoco.set_mjcb_act_dyn, mujoco.set_mjcb_act_gain, mujoco.set_mjcb_act_bias)
_GETTERS = (mujoco.get_mjcb_act_dyn, mujoco.get_mjcb_act_gain, mujoco.get_mjcb_act_bias)


def _current_callbacks() -> list[tuple[object, int | None]]:
    """MuJoCo's three actuator callbacks now: the object the bindings hold and its C
    address (a C-level one set outside the bindings has no object)."""
    found = []
    for name, getter in zip(_NAMES, _GETTERS, strict=True):
        obj = getter()
        address = _address_of(obj) if obj is not None else _c_global(name)
        found.append((obj, address))
    return found


def python_callbacks() -> list[str]:
    """The names of MuJoCo's actuator callbacks that are Python functions now."""
    return [
        name
        for name, getter in zip(_NAMES, _GETTERS, strict=True)
        if getter() is not None and not _is_native(getter())
    ]


def python_callback_message(names: list[str]) -> str:
    """Why a Python function as an actuator callback is refused."""
    return (
        f"a Python function is installed as MuJoCo's {', '.join(names)}: hydromj passes the "
        "actuators that are not its own to native callbacks only (a ctypes CFUNCTYPE or a "
        "numba cfunc), and MuJoCo calls it on every model it compiles; install it as one"
    )


def _is_native(callback) -> bool:
    """A C function the callbacks can call: a ctypes function pointer (numba's cfunc
    ``.ctypes`` is one)."""
    return isinstance(callback, ctypes._CFuncPtr)


@cache
def _library() -> ctypes.CDLL:
    """The MuJoCo library the bindings loaded (the same soname gives the same instance)."""
    return ctypes.CDLL(library_path())


KEEP_TIMER_ENV = "HYDROMJ_MUJOCO_TIMER"
"""Set to 1 to keep MuJoCo's built-in profiling timer (``mjData.timer``)."""


def clear_builtin_timer() -> bool:
    """Clear the profiling timer callback the MuJoCo wheel installs in C (``mjcb_time``):
    it times every stage of every step for ``mjData.timer`` and costs about 0.6 µs of a
    5 µs hydraulic step (docs/timings.json). A timer set through the bindings
    (``mujoco.set_mjcb_time``) is the user's and stays, as does the built-in one with
    :data:`KEEP_TIMER_ENV` = 1. Returns whether it cleared one."""
    if os.environ.get(KEEP_TIMER_ENV) == "1" or mujoco.get_mjcb_time() is not None:
        return False
    try:
        pointer = ctypes.c_void_p.in_dll(_library(), "mjcb_time")
    except (OSError, ValueError):
        return False
    if pointer.value is None:
        return False
    pointer.value = None
    return True


def _c_global(name: str) -> int | None:
    """The C value of MuJoCo's global callback pointer ``name`` (None when unset)."""
    try:
        return ctypes.c_void_p.in_dll(_library(), name).value
    except (OSError, ValueError):
        return None


def _address_of(callback) -> int | None:
    """The C address of an installed callback (None when none is)."""
    if callback is None:
        return None
    try:
        return ctypes.cast(callback, ctypes.c_void_p).value
    except (TypeError, ctypes.ArgumentError):
        return None


HUB = CallbackHub()
"""The one hub: MuJoCo's callbacks are process-global, so there is exactly one owner."""
