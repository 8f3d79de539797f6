"""The slots through which the native callbacks (:mod:`hydromj.bridge.native_callbacks`:
numba ``cfunc``s that MuJoCo calls directly, no Python, no GIL) find their actuators.

A callback only gets ``(m, d, actuator_id)``. It finds its actuator's data through the
model: the private model copy of each simulation carries, in ``actuator_dynprm[id, 0:2]``
(unused by MuJoCo for ``dyntype="user"``), the address of this process's registry and the
actuator's slot in it. The slot holds the raw pointers of that simulation's ``MjData``
arrays, the addresses in them, the packed parameters, the step and sub-step. The one number
read from MuJoCo's structs is the offset of ``actuator_dynprm`` in ``mjModel``, found by
scanning and checked on every model registered; where that check fails the simulation runs
on the Python callbacks instead. Nothing process-specific is compiled in, so the callbacks
are cached on disk like the rest of the fast path.

The registry is process-global state forced by MuJoCo's process-global callbacks; the
:class:`~hydromj.bridge.hub.CallbackHub` owns it, like the callbacks themselves.
"""

from __future__ import annotations

import ctypes
from functools import cache

import mujoco
import numpy as np

from hydromj.hydraulics.layout import N_PARAMS, N_STATES

SLOTS = 64
"""Hydraulic actuators that can run natively at once in one process."""
# Integer columns of a slot.
I_DATA, I_ACTUATOR, I_ACT, I_ACT_DOT, I_CTRL, I_QPOS, I_QVEL, I_ACT_ADR, I_QPOS_ADR, I_DOF_ADR = (
    range(10)
)
I_FAILED = 10  # set to 1 by the callback when the implicit step did not converge
N_INTS = 11
# Float columns: step, sub-step, packed parameters, state scale, the step's inputs (work
# space) and the inputs of the first step that failed.
F_DT, F_SUBSTEP = 0, 1
F_PARAMS = 2
F_SCALE = F_PARAMS + N_PARAMS
F_INPUTS = F_SCALE + N_STATES
F_FAILED_INPUTS = F_INPUTS + 3
N_FLOATS = F_FAILED_INPUTS + 3
DYNPRM_WIDTH = 10  # mjNDYN
# Columns of actuator_dynprm that point a model at its slot. A callback reads addresses from
# them only after the tag and the checksum prove they were written here: any other model's
# dynprm (a user's own dyntype="user" actuator with dynprm="0.5 2", say) is never followed.
D_INTS, D_FLOATS, D_SLOT, D_TAG, D_CHECK = range(5)
DYNPRM_TAG = -7.130095402381793e-101
"""A value no user writes into dynprm by chance, marking the columns as ours."""
CHECK_MASK = (1 << 52) - 1


def dynprm_check(ints_address: int, floats_address: int, slot: int) -> float:
    """The checksum of a slot's columns (exact in a double; the same in numba's int64)."""
    return float((ints_address ^ floats_address ^ (slot * 1000003 + 12345)) & CHECK_MASK)


def _scan_offset(struct_address: int, target: int, words: int = 1 << 16) -> list[int]:
    """Byte offsets in a struct whose 8-byte word equals ``target``."""
    block = np.ctypeslib.as_array((ctypes.c_uint64 * words).from_address(struct_address))
    return [int(i) * 8 for i in np.flatnonzero(block == target)]


def _probe_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><joint name="a"/><geom size=".1"/></body>'
        '<body mocap="true"/></worldbody>'
        '<actuator><general joint="a" dyntype="filter" dynprm="0.1"/>'
        '<general joint="a" dyntype="user" gaintype="user" biastype="user" actdim="2"/>'
        "</actuator></mujoco>"
    )


@cache
def dynprm_offset() -> int | None:
    """Offset of the ``actuator_dynprm`` pointer in ``mjModel``: the candidates of two
    differently built models, intersected; None if not unique."""
    common: set[int] | None = None
    for model in (
        _probe_model(),
        mujoco.MjModel.from_xml_string(
            '<mujoco><worldbody><body><joint name="b"/><geom size=".1"/></body></worldbody>'
            '<actuator><motor joint="b"/></actuator></mujoco>'
        ),
    ):
        found = set(_scan_offset(model._address, model.actuator_dynprm.ctypes.data))
        common = found if common is None else common & found
    return next(iter(common)) if common is not None and len(common) == 1 else None


def _read_word(address: int) -> int:
    return ctypes.c_uint64.from_address(address).value


class NativeRegistry:
    """The slots the native callbacks read; one per process, owned by the callback hub."""

    def __init__(self) -> None:
        self.ints = np.zeros((SLOTS, N_INTS), dtype=np.int64)
        self.floats = np.zeros((SLOTS, N_FLOATS))
        self._free = list(range(SLOTS))

    def register(self, model: mujoco.MjModel, data: mujoco.MjData, actuator) -> int | None:
        """Take a slot for ``actuator`` of ``(model, data)`` and point the model at it;
        None (run on Python callbacks) if the struct offset does not check out or all
        slots are taken."""
        offset = dynprm_offset()
        if offset is None or not self._free:
            return None
        if _read_word(model._address + offset) != model.actuator_dynprm.ctypes.data:
            return None
        slot = self._free.pop(0)
        ints = self.ints[slot]
        ints[:] = 0
        ints[I_DATA] = data._address
        ints[I_ACTUATOR] = actuator.actuator_id
        ints[I_ACT] = data.act.ctypes.data
        ints[I_ACT_DOT] = data.act_dot.ctypes.data
        ints[I_CTRL] = data.ctrl.ctypes.data
        ints[I_QPOS] = data.qpos.ctypes.data
        ints[I_QVEL] = data.qvel.ctypes.data
        ints[I_ACT_ADR] = actuator.act_adr
        ints[I_QPOS_ADR] = actuator.qpos_adr
        ints[I_DOF_ADR] = actuator.dof_adr
        floats = self.floats[slot]
        floats[F_DT] = model.opt.timestep
        floats[F_SUBSTEP] = actuator.max_substep_s
        floats[F_PARAMS:F_SCALE] = actuator.vector
        floats[F_SCALE:F_INPUTS] = actuator.scale
        row = model.actuator_dynprm[actuator.actuator_id]
        row[D_INTS] = float(self.ints.ctypes.data)  # < 2^47: exact in a double
        row[D_FLOATS] = float(self.floats.ctypes.data)
        row[D_SLOT] = float(slot)
        row[D_TAG] = DYNPRM_TAG
        row[D_CHECK] = dynprm_check(self.ints.ctypes.data, self.floats.ctypes.data, slot)
        return slot

    def release(self, slot: int) -> None:
        self.ints[slot] = 0
        self._free.append(slot)
        self._free.sort()

    def failed(self, slot: int) -> np.ndarray | None:
        """The inputs of the step that failed in ``slot``, or None."""
        return self.floats[slot, F_FAILED_INPUTS:] if self.ints[slot, I_FAILED] else None
