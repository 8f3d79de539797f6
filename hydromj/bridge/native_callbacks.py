"""The native callbacks themselves (compiled when this module is imported; cached on disk).
Import through :func:`hydromj.bridge.hub.native_callbacks`, never directly.

Each is a pure function of the ``(m, d, actuator_id)`` MuJoCo hands it: it reads the sizes,
the timestep and the array pointers at the offsets of :mod:`~hydromj.bridge.structs`, and
the actuator's parameter block (:mod:`~hydromj.bridge.blocks`) from ``actuator_user``. It
follows nothing until the block's tag and checksum prove the actuator is ours and every
address it will touch lies inside the arrays. A hydraulic actuator of ours that no simulation
serves (tagged ``UNSERVED``), or whose block does not check out, gets a NaN (loud) answer;
any other user actuator goes to the callbacks installed before ours (:mod:`.chain`).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types

from hydromj.bridge import structs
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
    U_CTRL_ADR,
    U_DOF_ADR,
    U_MODE,
    U_PARAMS,
    U_QPOS_ADR,
    U_SCALE,
    U_SUBSTEP,
    U_TAG,
    U_USERDATA_ADR,
    UNSERVED,
    USER_WIDTH,
    USERDATA_WIDTH,
    block_check,
)
from hydromj.bridge.chain import BIAS, DYN, GAIN, call_callback, previous_callback
from hydromj.bridge.hub import callbacks_cache_stamp
from hydromj.bridge.pointers import address as _address
from hydromj.bridge.pointers import f64 as _f64
from hydromj.bridge.pointers import i32 as _i32
from hydromj.bridge.pointers import i64 as _i64
from hydromj.hydraulics.compiled import caching, compiled_step_activation, guard_cache
from hydromj.hydraulics.layout import N_BLOCK_STATES, activation_size
from hydromj.hydraulics.rotor import joint_torque

_LAYOUT = structs.struct_layout()
if _LAYOUT is None:
    raise ImportError("this MuJoCo build's mjModel/mjData layout is not recognised")
NQ, NV, NU, NACTUATOR, NA, NUSERDATA, NUSER = _LAYOUT.model_sizes
TIMESTEP = _LAYOUT.timestep
ACTUATOR_USER, ACTUATOR_ACTNUM, ACTUATOR_ACTADR = _LAYOUT.model_arrays
QPOS, QVEL, ACT, ACT_DOT, CTRL, USERDATA = _LAYOUT.data_arrays
# The offsets and the block layout are compiled in as constants: they key the cache too.
guard_cache(__file__, callbacks_cache_stamp())
_step = compiled_step_activation()
CACHE = caching()
_SIGNATURE = types.float64(types.voidptr, types.voidptr, types.int32)


@numba.njit(cache=CACHE)
def _word(base, offset):
    return numba.carray(_i64(base + offset), (1,))[0]


@numba.njit(cache=CACHE)
def _array(base, offset, size):
    """The float64 array whose pointer sits at ``base + offset``, ``size`` long."""
    return numba.carray(_f64(_word(base, offset)), (max(size, 1),))


@numba.njit(cache=CACHE)
def _int(base, offset, index):
    """Entry ``index`` of the int32 array whose pointer sits at ``base + offset``."""
    return numba.carray(_i32(_word(base, offset)), (index + 1,))[index]


OURS, SPOILED, FOREIGN = 0, 1, 2
"""What :func:`_block` finds: our served actuator, ours but unserved or inconsistent (NaN),
or not ours at all (the previous callbacks answer)."""


@numba.njit(cache=CACHE)
def _block(m, actuator_id):
    """The actuator's parameter block, and whose it is (:data:`OURS`, :data:`SPOILED` or
    :data:`FOREIGN`); OURS only with every address in range."""
    model = _address(m)
    nuser = _word(model, NUSER)
    nactuator = _word(model, NACTUATOR)
    if actuator_id < 0 or actuator_id >= nactuator:
        return np.empty(0), SPOILED  # MuJoCo never asks this: refuse to read anything
    if nuser < USER_WIDTH:
        return np.empty(0), FOREIGN
    user = _array(model, ACTUATOR_USER, nactuator * nuser)
    start = actuator_id * nuser + nuser - USER_WIDTH
    block = user[start : start + USER_WIDTH]
    if block[U_TAG] == UNSERVED:
        return block, SPOILED
    if block[U_TAG] != TAG:
        return block, FOREIGN
    act_adr = np.int64(block[U_ACT_ADR])
    qpos_adr = np.int64(block[U_QPOS_ADR])
    dof_adr = np.int64(block[U_DOF_ADR])
    data_adr = np.int64(block[U_USERDATA_ADR])
    ctrl_adr = np.int64(block[U_CTRL_ADR])
    check = block_check(act_adr, qpos_adr, dof_adr, data_adr, ctrl_adr, np.int64(block[U_MODE]))
    ok = (
        check == block[U_CHECK]
        and 0 <= act_adr
        and act_adr + activation_size(block[U_PARAMS:U_SCALE]) <= _word(model, NA)
        and 0 <= qpos_adr < _word(model, NQ)
        and 0 <= dof_adr < _word(model, NV)
        and 0 <= ctrl_adr < _word(model, NU)
        and 0 <= data_adr
        and data_adr + USERDATA_WIDTH <= _word(model, NUSERDATA)
    )
    return block, OURS if ok else SPOILED


@numba.njit(cache=CACHE)
def _foreign_dyn(m, d, actuator_id):
    """An actuator that is not ours: the previous ``act_dyn``, else MuJoCo's answer without
    one (no rate: an activation of one is left as it is, of several untouched)."""
    previous = previous_callback(DYN)
    if previous != 0:
        return call_callback(previous, m, d, actuator_id)
    model = _address(m)
    if _int(model, ACTUATOR_ACTNUM, actuator_id) == 1:
        adr = _int(model, ACTUATOR_ACTADR, actuator_id)
        return _array(_address(d), ACT_DOT, _word(model, NA))[adr]
    return 0.0


@numba.cfunc(_SIGNATURE, cache=CACHE)
def act_dyn(m, d, actuator_id):
    block, whose = _block(m, actuator_id)
    if whose == FOREIGN:
        return _foreign_dyn(m, d, actuator_id)
    if whose == SPOILED:
        return math.nan  # ours, but unserved or inconsistent: fail loudly
    model = _address(m)
    data = _address(d)
    na = _word(model, NA)
    act_dot = _array(data, ACT_DOT, na)
    adr = np.int64(block[U_ACT_ADR])
    userdata = _array(data, USERDATA, _word(model, NUSERDATA))
    start = np.int64(block[U_USERDATA_ADR])
    size = activation_size(block[U_PARAMS:U_SCALE])
    if block[U_MODE] == MODE_HANDED:  # the plain path computed the step: hand it over once
        fresh = userdata[start + D_HANDED] == 1.0
        userdata[start + D_HANDED] = 0.0
        for i in range(size):
            act_dot[adr + i] = userdata[start + D_RATE + i] if fresh else math.nan
        return 0.0
    if block[U_MODE] != MODE_COMPILED:
        for i in range(size):
            act_dot[adr + i] = math.nan
        return math.nan
    inputs = np.empty(D_RATE - D_INPUTS)
    ok = _step(
        _array(data, ACT, na),
        act_dot,
        _array(data, CTRL, _word(model, NU)),
        _array(data, QPOS, _word(model, NQ)),
        _array(data, QVEL, _word(model, NV)),
        np.int64(block[U_CTRL_ADR]),
        adr,
        np.int64(block[U_QPOS_ADR]),
        np.int64(block[U_DOF_ADR]),
        block[U_PARAMS:U_SCALE],
        block[U_SCALE:USER_WIDTH],
        numba.carray(_f64(model + TIMESTEP), (1,))[0],
        block[U_SUBSTEP],
        inputs,
        np.empty(N_BLOCK_STATES),
    )
    if not ok and userdata[start + D_FAILED] == 0.0:  # keep the first failure's inputs
        userdata[start + D_FAILED] = 1.0
        for i in range(D_RATE - D_INPUTS):
            userdata[start + D_INPUTS + i] = inputs[i]
    return 0.0


@numba.cfunc(_SIGNATURE, cache=CACHE)
def act_gain(m, d, actuator_id):
    _, whose = _block(m, actuator_id)
    if whose == FOREIGN:
        previous = previous_callback(GAIN)
        return call_callback(previous, m, d, actuator_id) if previous != 0 else 1.0
    return 0.0 if whose == OURS else math.nan


@numba.cfunc(_SIGNATURE, cache=CACHE)
def act_bias(m, d, actuator_id):
    block, whose = _block(m, actuator_id)
    if whose == FOREIGN:
        previous = previous_callback(BIAS)
        return call_callback(previous, m, d, actuator_id) if previous != 0 else 0.0
    if whose == SPOILED:
        return math.nan  # ours, but unserved or inconsistent: fail loudly
    model = _address(m)
    data = _address(d)
    return joint_torque(
        _array(data, ACT, _word(model, NA)),
        np.int64(block[U_ACT_ADR]),
        _array(data, QPOS, _word(model, NQ))[np.int64(block[U_QPOS_ADR])],
        _array(data, QVEL, _word(model, NV))[np.int64(block[U_DOF_ADR])],
        block[U_PARAMS:U_SCALE],
    )
