"""The native callbacks themselves (compiled when this module is imported; cached on disk).
Import through :func:`hydromj.bridge.hub.native_callbacks`, never directly."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from hydromj.bridge import slots
from hydromj.bridge.slots import (
    CHECK_MASK,
    D_CHECK,
    D_FLOATS,
    D_INTS,
    D_SLOT,
    D_TAG,
    DYNPRM_TAG,
    DYNPRM_WIDTH,
    F_DT,
    F_FAILED_INPUTS,
    F_INPUTS,
    F_PARAMS,
    F_SCALE,
    F_SUBSTEP,
    I_ACT,
    I_ACT_ADR,
    I_ACT_DOT,
    I_ACTUATOR,
    I_CTRL,
    I_DATA,
    I_DOF_ADR,
    I_FAILED,
    I_QPOS,
    I_QPOS_ADR,
    I_QVEL,
    N_FLOATS,
    N_INTS,
    SLOTS,
)
from hydromj.hydraulics.compiled import compiled_step_activation, guard_cache
from hydromj.hydraulics.layout import N_STATES
from hydromj.hydraulics.truth_model import actuator_torque

OFFSET = slots.dynprm_offset()
"""Byte offset of ``actuator_dynprm`` in this MuJoCo build's ``mjModel`` (a constant here)."""
# The slot layout constants of slots.py are compiled in as constants: hash that file too.
_LAYOUT = hashlib.sha256(Path(slots.__file__).read_bytes()).hexdigest()[:16]
guard_cache(__file__, f"dynprm offset {OFFSET} layout {_LAYOUT}")
_step = compiled_step_activation()
_SIGNATURE = types.float64(types.voidptr, types.voidptr, types.int32)


@intrinsic
def _address(typingctx, ptr):
    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], ir.IntType(64))

    return types.int64(types.voidptr), codegen


@intrinsic
def _f64(typingctx, address):
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.DoubleType().as_pointer())

    return types.CPointer(types.float64)(types.int64), codegen


@intrinsic
def _i64(typingctx, address):
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.IntType(64).as_pointer())

    return types.CPointer(types.int64)(types.int64), codegen


@numba.njit(cache=True)
def _slot(m, d, actuator_id):
    """(ints, floats, slot) of this actuator; slot -1 if not registered for this data. No
    address is followed before the tag and the checksum prove it was written by the
    registry (a model that is not ours keeps MuJoCo from crashing)."""
    dynprm = numba.carray(_i64(_address(m) + OFFSET), (1,))[0]
    row = numba.carray(_f64(dynprm), ((actuator_id + 1) * DYNPRM_WIDTH,))
    base = actuator_id * DYNPRM_WIDTH
    ints_address = np.int64(row[base + D_INTS])
    floats_address = np.int64(row[base + D_FLOATS])
    slot = np.int64(row[base + D_SLOT])
    ints = numba.carray(_i64(ints_address), (SLOTS, N_INTS))  # not read unless proven ours
    floats = numba.carray(_f64(floats_address), (SLOTS, N_FLOATS))
    if row[base + D_TAG] != DYNPRM_TAG or slot < 0 or slot >= SLOTS:
        return ints, floats, -1
    check = (ints_address ^ floats_address ^ (slot * 1000003 + 12345)) & CHECK_MASK
    if np.float64(check) != row[base + D_CHECK] or ints_address == 0 or floats_address == 0:
        return ints, floats, -1
    if ints[slot, I_DATA] != _address(d) or ints[slot, I_ACTUATOR] != actuator_id:
        return ints, floats, -1
    return ints, floats, slot


@numba.cfunc(_SIGNATURE, cache=True)
def act_dyn(m, d, actuator_id):
    ints, floats, slot = _slot(m, d, actuator_id)
    if slot < 0:
        return 0.0
    adr = ints[slot, I_ACT_ADR]
    ok = _step(
        numba.carray(_f64(ints[slot, I_ACT]), (adr + N_STATES,)),
        numba.carray(_f64(ints[slot, I_ACT_DOT]), (adr + N_STATES,)),
        numba.carray(_f64(ints[slot, I_CTRL]), (actuator_id + 1,)),
        numba.carray(_f64(ints[slot, I_QPOS]), (ints[slot, I_QPOS_ADR] + 1,)),
        numba.carray(_f64(ints[slot, I_QVEL]), (ints[slot, I_DOF_ADR] + 1,)),
        actuator_id,
        adr,
        ints[slot, I_QPOS_ADR],
        ints[slot, I_DOF_ADR],
        floats[slot, F_PARAMS:F_SCALE],
        floats[slot, F_SCALE:F_INPUTS],
        floats[slot, F_DT],
        floats[slot, F_SUBSTEP],
        floats[slot, F_INPUTS:F_FAILED_INPUTS],
        np.empty(N_STATES),
    )
    if not ok and ints[slot, I_FAILED] == 0:  # keep the first failure's inputs
        floats[slot, F_FAILED_INPUTS:N_FLOATS] = floats[slot, F_INPUTS:F_FAILED_INPUTS]
        ints[slot, I_FAILED] = 1
    return 0.0


@numba.cfunc(_SIGNATURE, cache=True)
def act_gain(m, d, actuator_id):
    return 0.0


@numba.cfunc(_SIGNATURE, cache=True)
def act_bias(m, d, actuator_id):
    ints, floats, slot = _slot(m, d, actuator_id)
    if slot < 0:
        return np.nan  # a user actuator nobody registered: fail loudly
    adr = ints[slot, I_ACT_ADR]
    act = numba.carray(_f64(ints[slot, I_ACT]), (adr + N_STATES,))
    return actuator_torque(act[adr : adr + N_STATES], floats[slot, F_PARAMS:F_SCALE])
