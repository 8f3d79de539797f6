"""MuJoCo's C functions callable from both paths of one jitable source: plain Python calls
them through ctypes, numba-compiled code as the externals of :mod:`.mujoco_c` (an overload
of the very Python function, so the compiled code caches). Every argument is an address
(``model._address``, ``data._address``, ``array.ctypes.data``), so the controller's code
reads the same in both paths and never holds a MuJoCo object."""

from __future__ import annotations

import ctypes

from numba.extending import overload

from hydromj.bridge import mujoco_c
from hydromj.bridge.compile_cache import library_path

_LIBRARY = ctypes.CDLL(library_path())
_P = ctypes.c_void_p
for _name, _args in (
    ("mj_kinematics", [_P, _P]),
    ("mj_comPos", [_P, _P]),
    ("mj_inverse", [_P, _P]),
    ("mj_jacSite", [_P, _P, _P, _P, ctypes.c_int]),
):
    getattr(_LIBRARY, _name).argtypes = _args
    getattr(_LIBRARY, _name).restype = None


def kinematics(model: int, data: int) -> None:
    """``mj_kinematics``: the bodies' and sites' poses from ``qpos``."""
    _LIBRARY.mj_kinematics(model, data)


def com_pos(model: int, data: int) -> None:
    """``mj_comPos``: the centres of mass (after :func:`kinematics`)."""
    _LIBRARY.mj_comPos(model, data)


def inverse(model: int, data: int) -> None:
    """``mj_inverse``: ``qfrc_inverse`` from ``qpos``, ``qvel`` and ``qacc``."""
    _LIBRARY.mj_inverse(model, data)


def jac_site(model: int, data: int, jacp: int, jacr: int, site: int) -> None:
    """``mj_jacSite``: a site's translational and rotational 3 × nv Jacobians, written at
    the addresses ``jacp`` and ``jacr``."""
    _LIBRARY.mj_jacSite(model, data, jacp, jacr, site)


@overload(kinematics)
def _kinematics(model, data):
    return lambda model, data: mujoco_c.mj_kinematics(model, data)


@overload(com_pos)
def _com_pos(model, data):
    return lambda model, data: mujoco_c.mj_com_pos(model, data)


@overload(inverse)
def _inverse(model, data):
    return lambda model, data: mujoco_c.mj_inverse(model, data)


@overload(jac_site)
def _jac_site(model, data, jacp, jacr, site):
    return lambda model, data, jacp, jacr, site: mujoco_c.mj_jac_site(model, data, jacp, jacr, site)
