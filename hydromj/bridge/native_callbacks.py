"""The native callbacks themselves (compiled when this module is imported; cached on disk).
Import through :func:`hydromj.bridge.hub.native_callbacks`, never directly.

Each is a pure function of the ``(m, d, actuator_id)`` MuJoCo hands it: it reads the sizes,
the timestep and the array pointers at the offsets of :mod:`~hydromj.bridge.structs`, and
the actuator's parameter block (:mod:`~hydromj.bridge.blocks`) from ``actuator_user``. It
follows nothing until the block's tag and checksum prove the actuator is ours and every
address it will touch lies inside the arrays. A hydraulic actuator of ours that no simulation
serves (tagged ``UNSERVED``), or whose block does not check out, gets a NaN answer, and
every force of ours that is not finite is also counted and said as MuJoCo's
``mjWARN_BADQACC``: MuJoCo 4.2's constraint solver turns a NaN smooth acceleration into
``qacc = 0`` without a word wherever the model has a constraint row (a joint's friction loss
is one), so a NaN left to MuJoCo's own checks froze the model silently. Any other user
actuator goes to the callbacks installed before ours (:mod:`.chain`).
"""

from __future__ import annotations

import math

import mujoco
import numba
import numpy as np
from numba import types

from hydromj.bridge import structs
from hydromj.bridge.blocks import (
    D_FAILED,
    D_HANDED,
    D_INPUTS,
    D_RATE,
    D_STEP,
    MODE_COMPILED,
    MODE_HANDED,
    TAG,
    U_ACT_ADR,
    U_CHECK,
    U_CTRL_ADR,
    U_DOF_ADR,
    U_END,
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
from hydromj.bridge.circuit_blocks import (
    C_ACT_ADR,
    C_CHECK,
    C_COUNT,
    C_CTRL_ADR,
    C_INDEX,
    C_LEADER,
    C_MEMBERS,
    C_MODE,
    C_PARAMS,
    C_ROLE,
    C_SUBSTEP,
    C_USERDATA_ADR,
    CIRCUIT_TAG,
    MAX_BRANCHES,
    ROLE_BRANCH,
    ROLE_SUPPLY,
    circuit_check,
    member_cap_offset,
    member_size,
    member_states,
)
from hydromj.bridge.compile_cache import callbacks_cache_stamp
from hydromj.bridge.mujoco_c import mj_warning
from hydromj.bridge.pointers import address as _address
from hydromj.bridge.pointers import f64 as _f64
from hydromj.bridge.pointers import i32 as _i32
from hydromj.bridge.pointers import i64 as _i64
from hydromj.hydraulics.circuit import branch_force
from hydromj.hydraulics.circuit_layout import (
    B_RETRACTED_LENGTH,
    B_ROTOR_INERTIA,
    N_BRANCH_PARAMS,
    N_SUPPLY_PARAMS,
    param_base,
)
from hydromj.hydraulics.circuit_rotor import circuit_shaft_torque
from hydromj.hydraulics.compiled import (
    caching,
    compiled_step_activation,
    compiled_step_circuit,
    guard_cache,
)
from hydromj.hydraulics.layout import N_BLOCK_STATES, activation_size
from hydromj.hydraulics.rotor import joint_torque

_LAYOUT = structs.struct_layout()
if _LAYOUT is None:
    raise ImportError("this MuJoCo build's mjModel/mjData layout is not recognised")
NQ, NV, NU, NACTUATOR, NA, NUSERDATA, NUSER = _LAYOUT.model_sizes
TIMESTEP = _LAYOUT.timestep
ACTUATOR_USER, ACTUATOR_ACTNUM, ACTUATOR_ACTADR = _LAYOUT.model_arrays
QPOS, QVEL, ACT, ACT_DOT, CTRL, USERDATA, ACTUATOR_LENGTH, ACTUATOR_VELOCITY = _LAYOUT.data_arrays
# The offsets and the block layout are compiled in as constants: they key the cache too.
guard_cache(__file__, callbacks_cache_stamp())
_step = compiled_step_activation()
_circuit_step = compiled_step_circuit()
CACHE = caching()
_SIGNATURE = types.float64(types.voidptr, types.voidptr, types.int32)
BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)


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


OURS, SPOILED, FOREIGN, CIRCUIT = 0, 1, 2, 3
"""What :func:`_block` finds: our served actuator, ours but unserved or inconsistent (NaN),
not ours at all (the previous callbacks answer), or a circuit member (checked by
:func:`_member_ok`)."""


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
    if block[U_TAG] == CIRCUIT_TAG:
        return block, CIRCUIT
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


@numba.njit(cache=CACHE)
def _user_row(model, actuator_id):
    """Actuator ``actuator_id``'s block (in range: the caller checked)."""
    nuser = _word(model, NUSER)
    user = _array(model, ACTUATOR_USER, _word(model, NACTUATOR) * nuser)
    start = actuator_id * nuser + nuser - USER_WIDTH
    return user[start : start + USER_WIDTH]


@numba.njit(cache=CACHE)
def _member_ok(model, row, actuator_id, leader, count):
    """A circuit member's block checks out: ours (tag, checksum), of this circuit (its
    leader and size), every address in range, its activation where MuJoCo put it."""
    if row[U_TAG] != CIRCUIT_TAG or circuit_check(row) != row[C_CHECK]:
        return False
    if row[C_LEADER] != leader or row[C_COUNT] != count or not 0 <= count <= MAX_BRANCHES:
        return False
    role = row[C_ROLE]
    if role != ROLE_SUPPLY and role != ROLE_BRANCH:
        return False
    act_adr = np.int64(row[C_ACT_ADR])
    size = member_size(row)
    data_adr = np.int64(row[C_USERDATA_ADR])
    return (
        0 <= act_adr
        and act_adr + size <= _word(model, NA)
        and _int(model, ACTUATOR_ACTNUM, actuator_id) == size
        and _int(model, ACTUATOR_ACTADR, actuator_id) == act_adr
        and 0 <= np.int64(row[C_CTRL_ADR]) < _word(model, NU)
        and 0 <= data_adr
        and data_adr + USERDATA_WIDTH <= _word(model, NUSERDATA)
    )


@numba.njit(cache=CACHE)
def _circuit_dyn(m, d, actuator_id, row):
    """A circuit member's ``act_dyn``: the leader integrates the circuit and writes every
    member's rate; the others leave theirs to it. NaN where anything fails to check out."""
    model = _address(m)
    data = _address(d)
    na = _word(model, NA)
    act_dot = _array(data, ACT_DOT, na)
    own = np.int64(row[C_ACT_ADR])
    leader = row[C_LEADER]
    count = row[C_COUNT]
    if not _member_ok(model, row, actuator_id, leader, count) or row[C_MODE] != MODE_COMPILED:
        if 0 <= own < na:
            act_dot[own] = math.nan
        return math.nan
    if actuator_id != np.int64(leader):
        return 0.0
    n = np.int64(count)
    nactuator = _word(model, NACTUATOR)
    p = np.empty(N_SUPPLY_PARAMS + n * N_BRANCH_PARAMS)
    act_adrs = np.empty(n, dtype=np.int64)
    ctrl_adrs = np.empty(n, dtype=np.int64)
    ids = np.empty(n, dtype=np.int64)
    supply_adr = -1
    for k in range(n + 1):
        member = np.int64(row[C_MEMBERS + k])
        if not 0 <= member < nactuator:
            act_dot[own] = math.nan
            return math.nan
        other = _user_row(model, member)
        role = ROLE_SUPPLY if k == 0 else ROLE_BRANCH
        if (
            not _member_ok(model, other, member, leader, count)
            or other[C_ROLE] != role
            or other[C_INDEX] != k - 1.0
        ):
            act_dot[own] = math.nan
            return math.nan
        if k == 0:
            supply_adr = np.int64(other[C_ACT_ADR])
            p[:N_SUPPLY_PARAMS] = other[C_PARAMS : C_PARAMS + N_SUPPLY_PARAMS]
        else:
            base = param_base(k - 1)
            p[base : base + N_BRANCH_PARAMS] = other[C_PARAMS : C_PARAMS + N_BRANCH_PARAMS]
            act_adrs[k - 1] = np.int64(other[C_ACT_ADR])
            ctrl_adrs[k - 1] = np.int64(other[C_CTRL_ADR])
            ids[k - 1] = member
    dt = numba.carray(_f64(model + TIMESTEP), (1,))[0]
    ok = _circuit_step(
        _array(data, ACT, na),
        act_dot,
        _array(data, CTRL, _word(model, NU)),
        _array(data, ACTUATOR_LENGTH, nactuator),
        _array(data, ACTUATOR_VELOCITY, nactuator),
        supply_adr,
        act_adrs,
        ctrl_adrs,
        ids,
        p,
        dt,
        row[C_SUBSTEP],
    )
    userdata = _array(data, USERDATA, _word(model, NUSERDATA))
    start = np.int64(row[C_USERDATA_ADR])
    if not ok and userdata[start + D_FAILED] == 0.0:  # keep the first failure's inputs
        userdata[start + D_FAILED] = 1.0
        userdata[start + D_INPUTS] = count
        userdata[start + D_STEP] = dt
        userdata[start + D_STEP + 1] = row[C_SUBSTEP]
    return act_dot[own] if row[C_ROLE] == ROLE_SUPPLY else 0.0


@numba.njit(cache=CACHE)
def _circuit_bias(m, d, actuator_id, row):
    """A circuit member's force: a cylinder's along its transmission, the supply's none.
    The pressures are the step's end, ``act + dt act_dot`` (every ``act_dyn`` has run: MuJoCo
    computes all rates before any force), so the rod feels the pressures its own motion
    over the step built: the oil column is then stepped symplectically, stable to
    ``omega dt < 2`` where the step-start pressures are not (measured: they diverge at 0.5 ms
    on a 200 kg rod). A folded vane's is its shaft's torque at the step's start, as the folded
    elbow's (:func:`~hydromj.hydraulics.rotor.joint_torque`): the rotor's state is MuJoCo's
    activation, the link's its actuator length and velocity."""
    model = _address(m)
    if not _member_ok(model, row, actuator_id, row[C_LEADER], row[C_COUNT]):
        return math.nan
    if row[C_ROLE] == ROLE_SUPPLY:
        return 0.0
    data = _address(d)
    na = _word(model, NA)
    nactuator = _word(model, NACTUATOR)
    act = _array(data, ACT, na)
    act_dot = _array(data, ACT_DOT, na)
    dt = numba.carray(_f64(model + TIMESTEP), (1,))[0]
    adr = np.int64(row[C_ACT_ADR])
    params = row[C_PARAMS:]
    if params[B_ROTOR_INERTIA] > 0.0:  # folded: the shaft at the step's start, as the elbow's
        rotor = adr + member_states(row)
        return circuit_shaft_torque(
            act[rotor],
            act[rotor + 1],
            _array(data, ACTUATOR_LENGTH, nactuator)[actuator_id] - params[B_RETRACTED_LENGTH],
            _array(data, ACTUATOR_VELOCITY, nactuator)[actuator_id],
            params,
            0,
        )
    cap = adr + member_cap_offset(row)
    return branch_force(
        act[cap] + dt * act_dot[cap],
        act[cap + 1] + dt * act_dot[cap + 1],
        _array(data, ACTUATOR_LENGTH, nactuator)[actuator_id] - params[B_RETRACTED_LENGTH],
        _array(data, ACTUATOR_VELOCITY, nactuator)[actuator_id],
        params,
        0,
    )


@numba.cfunc(_SIGNATURE, cache=CACHE)
def act_dyn(m, d, actuator_id):
    block, whose = _block(m, actuator_id)
    if whose == CIRCUIT:
        return _circuit_dyn(m, d, actuator_id, block)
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
        block[U_SCALE:U_END],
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
    block, whose = _block(m, actuator_id)
    if whose == FOREIGN:
        previous = previous_callback(GAIN)
        return call_callback(previous, m, d, actuator_id) if previous != 0 else 1.0
    if whose == CIRCUIT:
        ok = _member_ok(_address(m), block, actuator_id, block[C_LEADER], block[C_COUNT])
        return 0.0 if ok else math.nan
    return 0.0 if whose == OURS else math.nan


@numba.njit(cache=CACHE)
def _loud(d, force):
    """``force`` as it is; counted and said as MuJoCo's ``mjWARN_BADQACC`` when it is not
    finite, so that no MuJoCo version can step on from it in silence."""
    if not math.isfinite(force):
        mj_warning(d, BADQACC, 0)
    return force


@numba.cfunc(_SIGNATURE, cache=CACHE)
def act_bias(m, d, actuator_id):
    block, whose = _block(m, actuator_id)
    if whose == CIRCUIT:
        return _loud(d, _circuit_bias(m, d, actuator_id, block))
    if whose == FOREIGN:
        previous = previous_callback(BIAS)
        return call_callback(previous, m, d, actuator_id) if previous != 0 else 0.0
    if whose == SPOILED:
        return _loud(d, math.nan)  # ours, but unserved or inconsistent: fail loudly
    model = _address(m)
    data = _address(d)
    return _loud(
        d,
        joint_torque(
            _array(data, ACT, _word(model, NA)),
            np.int64(block[U_ACT_ADR]),
            _array(data, QPOS, _word(model, NQ))[np.int64(block[U_QPOS_ADR])],
            _array(data, QVEL, _word(model, NV))[np.int64(block[U_DOF_ADR])],
            block[U_PARAMS:U_SCALE],
        ),
    )
