"""MuJoCo's C functions for compiled code: the wheel's library (the one the bindings loaded,
so the hub's callbacks serve its steps) made visible to numba's JIT, and the functions the
compiled loops call, declared as numba externals (they cache; a ctypes function does not)."""

from __future__ import annotations

from llvmlite import binding
from numba import types

from hydromj.bridge.compile_cache import library_path

binding.load_library_permanently(library_path())

mj_step = types.ExternalFunction("mj_step", types.void(types.int64, types.int64))
"""``mj_step(m, d)`` on the addresses of an ``MjModel`` and an ``MjData``."""
mj_kinematics = types.ExternalFunction("mj_kinematics", types.void(types.int64, types.int64))
"""``mj_kinematics(m, d)``: the bodies' poses from ``d.qpos``."""
mj_warning = types.ExternalFunction(
    "mj_warning", types.void(types.voidptr, types.int32, types.int32)
)
"""``mj_warning(d, warning, info)``: count a warning in ``d.warning`` and say it (MuJoCo's
own text, printed the first time it is counted)."""
mj_com_pos = types.ExternalFunction("mj_comPos", types.void(types.int64, types.int64))
"""``mj_comPos(m, d)``: the centres of mass and the com-based frames (after kinematics)."""
mj_jac_site = types.ExternalFunction(
    "mj_jacSite",
    types.void(types.int64, types.int64, types.int64, types.int64, types.int32),
)
"""``mj_jacSite(m, d, jacp, jacr, site)``: a site's 3 × nv Jacobians into two arrays (their
addresses)."""
mj_inverse = types.ExternalFunction("mj_inverse", types.void(types.int64, types.int64))
"""``mj_inverse(m, d)``: ``d.qfrc_inverse`` from ``qpos``, ``qvel``, ``qacc``."""
