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
DATA_ARRAYS = ("qpos", "qvel", "act", "act_dot", "ctrl", "userdata")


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
    the scan looks for non-empty, so no two share an address)."""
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
        "</worldbody><actuator>"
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
    """Pointer offsets in ``mjData``: scanned in growing windows and stopped as soon as every
    array is found in every probe (the pointers sit far into the struct, after its inline
    arrays; the scan never reads much past them)."""
    window = DATA_STEP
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
            return offsets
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
