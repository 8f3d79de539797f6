"""Where this MuJoCo build keeps the few ``mjModel`` / ``mjData`` fields the native callbacks
read: found once per process by scanning probe models' structs for values and addresses that
are known from Python, and checked against every model and data before a callback may rely
on them.

A callback gets only ``(m, d, actuator_id)``: raw pointers to the structs. The offsets here
let it read the sizes (``nq``, ``nv``, ``nu``, ``nactuator``, ``na``, ``nuserdata``,
``nuser_actuator``),
the timestep and the arrays it needs, so it is a pure function of what MuJoCo hands it: any
copy of a model and any ``MjData`` of it (a rollout's, a batch's) work the same.
"""

from __future__ import annotations

import ctypes
import dataclasses
from functools import cache

import mujoco
import numpy as np

MODEL_SIZES = ("nq", "nv", "nu", "nactuator", "na", "nuserdata", "nuser_actuator")
"""The int fields of ``mjModel`` the callbacks read (array bounds and the user row stride;
``nu`` counts controls, ``nactuator`` actuators: MuJoCo 4 actuators take 0 or several)."""
MODEL_ARRAYS = ("actuator_user", "actuator_actnum", "actuator_actadr")
DATA_ARRAYS = (
    "qpos",
    "qvel",
    "act",
    "act_dot",
    "ctrl",
    "userdata",
    "actuator_length",
    "actuator_velocity",
)
"""The ``mjData`` arrays the callbacks read: a cylinder's extension and rate are its
actuator's length and velocity, whatever MuJoCo transmission it uses."""


@dataclasses.dataclass(frozen=True)
class StructLayout:
    """Byte offsets in ``mjModel`` (sizes, ``opt.timestep``, array pointers) and ``mjData``
    (array pointers) of this MuJoCo build."""

    model_sizes: tuple[int, ...]  # in MODEL_SIZES order, int64 (mjtSize)
    timestep: int  # float64
    model_arrays: tuple[int, ...]  # in MODEL_ARRAYS order, pointers
    data_arrays: tuple[int, ...]  # in DATA_ARRAYS order, pointers

    def describe(self) -> str:
        """A stamp of the offsets (compiled into the callbacks: part of their cache key)."""
        return f"{self.model_sizes} {self.timestep} {self.model_arrays} {self.data_arrays}"

    def matches(self, model: mujoco.MjModel, data: mujoco.MjData | None = None) -> bool:
        """True when every offset reads back what Python sees in ``model`` (and ``data``)."""
        ints = [_read(model._address + o, ctypes.c_int64) for o in self.model_sizes]
        if ints != [int(getattr(model, n)) for n in MODEL_SIZES]:
            return False
        if _read(model._address + self.timestep, ctypes.c_double) != model.opt.timestep:
            return False
        for name, offset in zip(MODEL_ARRAYS, self.model_arrays, strict=True):
            if _read(model._address + offset, ctypes.c_uint64) != _pointer(getattr(model, name)):
                return False
        if data is None:
            return True
        return all(
            _read(data._address + offset, ctypes.c_uint64) == _pointer(getattr(data, name))
            for name, offset in zip(DATA_ARRAYS, self.data_arrays, strict=True)
        )


def _read(address: int, ctype) -> int | float:
    return ctype.from_address(address).value


def _pointer(array: np.ndarray) -> int:
    return int(array.ctypes.data)


def _probe(seed: int) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A small model whose sizes and timestep differ from the other probes' (every array
    the scan looks for non-empty, and the ones before them too, a tendon's among them, so
    no two share an address)."""
    links = 2 + seed
    chain = (
        "".join(
            f'<body pos="0 0 -.2"><joint name="h{k}" axis="0 1 0"/><geom size=".1" mass="1"/>'
            for k in range(links)
        )
        + "</body>" * links
    )
    motors = '<motor joint="h0"/>' * (6 + 5 * seed)
    motors += '<pid joint="h1" kp="1"/>' * (1 + seed)  # two controls each: nu != nactuator
    spec = mujoco.MjSpec.from_string(
        f'<mujoco><option timestep="{0.0012345 + 1e-4 * seed}"/>'
        f'<size nuserdata="{37 + 11 * seed}"/><worldbody>{chain}'
        '<body><freejoint/><geom size=".1"/></body>'
        "</worldbody>"
        '<tendon><fixed><joint joint="h0" coef="1"/></fixed></tendon><actuator>'
        f'<general joint="h0" dyntype="user" actdim="{11 + 6 * seed}"/>'
        f"{motors}</actuator></mujoco>"
    )
    spec.nuser_actuator = 43 + 13 * seed
    model = spec.compile()
    return model, mujoco.MjData(model)


def _candidates(address: int, target, dtype, window: int) -> set[int]:
    words = window // 8
    block = np.ctypeslib.as_array((ctypes.c_uint64 * words).from_address(address)).view(dtype)
    return {int(i) * np.dtype(dtype).itemsize for i in np.flatnonzero(block == target)}


def _first(found: list[set[int]]) -> int | None:
    """A size's offset: fields that agree on every probe (``nu`` and ``nactuator``, say)
    are equal in the models served too, and each model is checked."""
    common = set.intersection(*found)
    return min(common) if common else None


def _unique(found: list[set[int]]) -> int | None:
    common = set.intersection(*found)
    return next(iter(common)) if len(common) == 1 else None


def _last(found: list[set[int]]) -> int | None:
    """A pointer's offset: an empty array points where the next array starts, so two fields
    may hold one address; the array is the later of them (the empty one precedes it). Every
    model and data is checked against the result before it is relied on."""
    common = set.intersection(*found)
    return max(common) if common else None


MODEL_WINDOW = 1 << 16
"""The most of ``mjModel`` scanned for its fields [bytes]."""
DATA_STEP = 512
"""Bytes added to the ``mjData`` window per try: the scan stops within 512 bytes of the last
field it needs, which more than 64 pointer fields of the struct follow (it never reads
past the struct's end)."""


def _model_offsets(probes) -> tuple[int | None, list[int | None]]:
    """``opt.timestep`` and the pointer offsets in ``mjModel``, in growing windows (as for
    ``mjData``: the scan stops within 512 bytes of the last field it needs)."""
    window = DATA_STEP
    while window <= MODEL_WINDOW:
        timestep = _unique(
            [_candidates(m._address, m.opt.timestep, np.float64, window) for m, _ in probes]
        )
        arrays = [
            _last(
                [
                    _candidates(m._address, _pointer(getattr(m, n)), np.uint64, window)
                    for m, _ in probes
                ]
            )
            for n in MODEL_ARRAYS
        ]
        if timestep is not None and None not in arrays:
            return timestep, arrays
        window += DATA_STEP
    return None, [None] * len(MODEL_ARRAYS)


def _data_offsets(probes: list[tuple[mujoco.MjModel, mujoco.MjData]]) -> list[int | None]:
    """Pointer offsets in ``mjData``: scanned in growing windows, and once every array is
    found in every probe, one window further (an empty array just before a field shares its
    address: the field is the later of the two, which a window ending between them would
    miss); the pointers sit far into the struct, after its inline arrays, and the scan
    never reads much past them."""
    window = DATA_STEP
    found_at = None
    while window <= 1 << 20:
        offsets = [
            _last(
                [
                    _candidates(d._address, _pointer(getattr(d, name)), np.uint64, window)
                    for _, d in probes
                ]
            )
            for name in DATA_ARRAYS
        ]
        if all(o is not None for o in offsets):
            if found_at is not None:
                return offsets
            found_at = window
        window += DATA_STEP
    return [None] * len(DATA_ARRAYS)


@cache
def struct_layout() -> StructLayout | None:
    """This build's offsets, or None where a field is not found uniquely (the callbacks then
    refuse to serve: a simulation fails to start with a clear error)."""
    probes = [_probe(seed) for seed in range(3)]
    sizes = [
        _first([_candidates(m._address, getattr(m, n), np.int64, 1024) for m, _ in probes])
        for n in MODEL_SIZES
    ]
    timestep, arrays = _model_offsets(probes)
    data = _data_offsets(probes)
    if None in sizes or timestep is None or None in arrays or None in data:
        return None
    layout = StructLayout(tuple(sizes), timestep, tuple(arrays), tuple(data))
    return layout if all(layout.matches(m, d) for m, d in probes) else None


EFC_ARRAYS = ("efc_type", "efc_J_rownnz", "efc_J_rowadr", "efc_J_colind", "efc_J", "efc_force")
"""The constraint rows the compiled loop reads to measure τ_e (pointers into the arena)."""
VARIABLE_SIZES = ("ncon", "ne", "nf", "nl", "nefc", "nJ")
"""The int fields of ``mjData`` that follow its timer array, in declaration order."""


ARENA_SIZES = ("narena", "maxuse_stack", "maxuse_arena")
"""The int64 fields of ``mjData`` that say how full its arena has been."""


@dataclasses.dataclass(frozen=True)
class LoopLayout:
    """Byte offsets in ``mjData`` that the compiled tick loop reads: ``time`` (float64),
    ``nefc`` (int32), the constraint rows' pointers (in :data:`EFC_ARRAYS` order) and the
    arena's size and high-water marks (int64, :data:`ARENA_SIZES` order)."""

    time: int
    nefc: int
    efc_arrays: tuple[int, ...]
    arena_sizes: tuple[int, ...]

    def describe(self) -> str:
        return f"{self.time} {self.nefc} {self.efc_arrays} {self.arena_sizes}"

    def matches(self, data: mujoco.MjData) -> bool:
        """True when every offset reads back what Python sees in ``data`` now."""
        if _read(data._address + self.time, ctypes.c_double) != data.time:
            return False
        for name, offset in zip(ARENA_SIZES, self.arena_sizes, strict=True):
            if _read(data._address + offset, ctypes.c_int64) != getattr(data, name):
                return False
        if _read(data._address + self.nefc, ctypes.c_int32) != data.nefc:
            return False
        return all(
            _read(data._address + offset, ctypes.c_uint64) == _pointer(getattr(data, name))
            for name, offset in zip(EFC_ARRAYS, self.efc_arrays, strict=True)
            if getattr(data, name).size
        )


def _constrained_probe(seed: int) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A probe whose data holds constraint rows of three kinds (dry friction, a joint at its
    limit, contacts), in sparse form, their counts differing from the other probes'."""
    joints = "".join(
        f'<body pos="0 {0.5 * k} 1"><joint axis="1 0 0" frictionloss="0.1"/>'
        '<geom size=".05"/></body>'
        for k in range(2 + seed)
    )
    spec = mujoco.MjSpec.from_string(
        '<mujoco><option jacobian="sparse"/><worldbody><geom type="plane" size="5 5 .1"/>'
        f"{joints}"
        '<body pos="2 0 1"><joint axis="0 1 0" range="0 .1" limited="true" ref="0"/>'
        '<geom size=".05"/></body>'
        f'<body pos="-2 0 {0.099 - 0.001 * seed}"><freejoint/><geom type="box" size=".1 .1 .1"/>'
        "</body></worldbody></mujoco>"
    )
    model = spec.compile()
    data = mujoco.MjData(model)
    limited = model.jnt_qposadr[model.njnt - 2]
    data.qpos[limited] = -0.2  # past its range: a limit row
    data.time = 1234.5678 + seed
    mujoco.mj_forward(model, data)
    return model, data


def _pointer_fields() -> tuple[str, ...]:
    """The pointer fields of ``mjData`` from ``qpos`` to its end, in declaration order, as
    the wheel's own header declares them (every field there is a pointer: 8 bytes, no
    padding); empty if the header is not where the wheel keeps it."""
    import re
    from pathlib import Path

    header = Path(mujoco.__file__).parent / "include" / "mujoco" / "mjdata.h"
    try:
        text = header.read_text()
    except OSError:
        return ()
    body = text[text.find("typedef struct mjData_") :]
    body = body[: body.find("} mjData;")]
    names = re.findall(r"^\s*\w+\s*\*\s*(\w+)\s*;", body, flags=re.MULTILINE)
    return tuple(names[names.index("qpos") :]) if "qpos" in names else ()


@cache
def loop_layout() -> LoopLayout | None:
    """This build's offsets for the compiled loop, or None where one does not check out (the
    loop then stays in Python, and says why). Each is derived, then read back on probes
    whose data hold rows of three constraint kinds: ``time`` sits just before the inline
    ``energy`` array; the variable sizes follow the timer array in the header's order; the
    constraint pointers lie 8 bytes apart after ``qpos`` (found by :func:`struct_layout`);
    the arena's sizes are found by their values among the struct's first 128 bytes."""
    callbacks = struct_layout()
    pointers = _pointer_fields()
    if callbacks is None or not set(EFC_ARRAYS) <= set(pointers):
        return None
    qpos = callbacks.data_arrays[DATA_ARRAYS.index("qpos")]
    efc = tuple(qpos + 8 * pointers.index(name) for name in EFC_ARRAYS)
    probes = [_constrained_probe(seed) for seed in range(3)]
    if not all(d.nefc and d.ncon and d.nl for _, d in probes):
        return None
    time, sizes = set(), set()
    for _, d in probes:
        time.add(d.energy.ctypes.data - d._address - 8)
        timer = d.timer.duration
        sizes.add(timer.ctypes.data - d._address + timer.strides[0] * len(d.timer))
    if len(time) != 1 or len(sizes) != 1:
        return None
    start = sizes.pop()
    for _, d in probes:
        read = [_read(d._address + start + 4 * k, ctypes.c_int32) for k in range(6)]
        if read != [int(getattr(d, name)) for name in VARIABLE_SIZES]:
            return None
    arena = [
        _unique([_candidates(d._address, getattr(d, name), np.int64, 128) for _, d in probes])
        for name in ARENA_SIZES
    ]  # the struct's first fields
    if None in arena:
        return None
    layout = LoopLayout(time.pop(), start + 4 * VARIABLE_SIZES.index("nefc"), efc, tuple(arena))
    return layout if all(layout.matches(d) for _, d in probes) else None
