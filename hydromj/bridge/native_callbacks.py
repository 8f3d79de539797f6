"""The native callbacks themselves (compiled when this module is imported; cached on disk).
Import through :func:`hydromj.bridge.hub.native_callbacks`, never directly.

Each is a pure function of the ``(m, d, actuator_id)`` MuJoCo hands it: it reads the sizes,
the timestep and the array pointers at the offsets of :mod:`~hydromj.bridge.structs`, and
the actuator's parameter block (:mod:`~hydromj.bridge.blocks`) from ``actuator_user``. It
follows nothing until the block's tag and checksum prove the actuator is ours and every
address it will touch lies inside the arrays; any other actuator gets a NaN (loud) answer.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from hydromj.bridge import blocks, structs
from hydromj.bridge.blocks import (
    D_FAILED,
    D_HANDED,
    D_INPUTS,
    D_RATE,
    MODE_COMPILED,
    MODE_HANDED,
    TAG,
    U_ACT_ADR,
    U_CHECK,
    U_DOF_ADR,
    U_MODE,
    U_PARAMS,
    U_QPOS_ADR,
    U_SCALE,
    U_SUBSTEP,
    U_TAG,
    U_USERDATA_ADR,
    USER_WIDTH,
    USERDATA_WIDTH,
    block_check,
)
from hydromj.hydraulics.compiled import compiled_step_activation, guard_cache
from hydromj.hydraulics.layout import N_STATES
from hydromj.hydraulics.truth_model import actuator_torque

_LAYOUT = structs.struct_layout()
if _LAYOUT is None:
    raise ImportError("this MuJoCo build's mjModel/mjData layout is not recognised")
NQ, NV, NU, NA, NUSERDATA, NUSER = _LAYOUT.model_sizes
TIMESTEP = _LAYOUT.timestep
(ACTUATOR_USER,) = _LAYOUT.model_arrays
QPOS, QVEL, ACT, ACT_DOT, CTRL, USERDATA = _LAYOUT.data_arrays
# The offsets and the block layout are compiled in as constants: they key the cache too.
_BLOCKS = hashlib.sha256(Path(blocks.__file__).read_bytes()).hexdigest()[:16]
guard_cache(__file__, f"layout {_LAYOUT.describe()} blocks {_BLOCKS}")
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
def _word(base, offset):
    return numba.carray(_i64(base + offset), (1,))[0]


@numba.njit(cache=True)
def _array(base, offset, size):
    """The float64 array whose pointer sits at ``base + offset``, ``size`` long."""
    return numba.carray(_f64(_word(base, offset)), (max(size, 1),))


@numba.njit(cache=True)
def _block(m, actuator_id):
    """The actuator's parameter block, and whether it is ours and its addresses in range."""
    model = _address(m)
    nuser = _word(model, NUSER)
    nu = _word(model, NU)
    if nuser < USER_WIDTH or actuator_id < 0 or actuator_id >= nu:
        return np.empty(0), False
    user = _array(model, ACTUATOR_USER, nu * nuser)
    start = actuator_id * nuser + nuser - USER_WIDTH
    block = user[start : start + USER_WIDTH]
    if block[U_TAG] != TAG:
        return block, False
    act_adr = np.int64(block[U_ACT_ADR])
    qpos_adr = np.int64(block[U_QPOS_ADR])
    dof_adr = np.int64(block[U_DOF_ADR])
    data_adr = np.int64(block[U_USERDATA_ADR])
    check = block_check(act_adr, qpos_adr, dof_adr, data_adr, np.int64(block[U_MODE]))
    ok = (
        check == block[U_CHECK]
        and 0 <= act_adr
        and act_adr + N_STATES <= _word(model, NA)
        and 0 <= qpos_adr < _word(model, NQ)
        and 0 <= dof_adr < _word(model, NV)
        and 0 <= data_adr
        and data_adr + USERDATA_WIDTH <= _word(model, NUSERDATA)
    )
    return block, ok


@numba.cfunc(_SIGNATURE, cache=True)
def act_dyn(m, d, actuator_id):
    block, ours = _block(m, actuator_id)
    if not ours:
        return math.nan  # a user actuator that is not ours: fail loudly
    model = _address(m)
    data = _address(d)
    na = _word(model, NA)
    act_dot = _array(data, ACT_DOT, na)
    adr = np.int64(block[U_ACT_ADR])
    userdata = _array(data, USERDATA, _word(model, NUSERDATA))
    start = np.int64(block[U_USERDATA_ADR])
    if block[U_MODE] == MODE_HANDED:  # the plain path computed the step: hand it over once
        fresh = userdata[start + D_HANDED] == 1.0
        userdata[start + D_HANDED] = 0.0
        for i in range(N_STATES):
            act_dot[adr + i] = userdata[start + D_RATE + i] if fresh else math.nan
        return 0.0
    if block[U_MODE] != MODE_COMPILED:
        for i in range(N_STATES):
            act_dot[adr + i] = math.nan
        return math.nan
    inputs = np.empty(3)
    ok = _step(
        _array(data, ACT, na),
        act_dot,
        _array(data, CTRL, _word(model, NU)),
        _array(data, QPOS, _word(model, NQ)),
        _array(data, QVEL, _word(model, NV)),
        actuator_id,
        adr,
        np.int64(block[U_QPOS_ADR]),
        np.int64(block[U_DOF_ADR]),
        block[U_PARAMS:U_SCALE],
        block[U_SCALE:USER_WIDTH],
        numba.carray(_f64(model + TIMESTEP), (1,))[0],
        block[U_SUBSTEP],
        inputs,
        np.empty(N_STATES),
    )
    if not ok and userdata[start + D_FAILED] == 0.0:  # keep the first failure's inputs
        userdata[start + D_FAILED] = 1.0
        for i in range(3):
            userdata[start + D_INPUTS + i] = inputs[i]
    return 0.0


@numba.cfunc(_SIGNATURE, cache=True)
def act_gain(m, d, actuator_id):
    _, ours = _block(m, actuator_id)
    return 0.0 if ours else math.nan


@numba.cfunc(_SIGNATURE, cache=True)
def act_bias(m, d, actuator_id):
    block, ours = _block(m, actuator_id)
    if not ours:
        return math.nan  # a user actuator that is not ours: fail loudly
    adr = np.int64(block[U_ACT_ADR])
    act = _array(_address(d), ACT, _word(_address(m), NA))
    return actuator_torque(act[adr : adr + N_STATES], block[U_PARAMS:U_SCALE])
