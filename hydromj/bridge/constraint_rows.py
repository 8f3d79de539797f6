"""The torque the environment applies to a joint, read by the compiled loops from MuJoCo's
constraint rows through the data's pointers (this build's offsets,
:func:`~hydromj.bridge.structs.loop_layout`): the Python loop's
:func:`~hydromj.sim.measure.environment_torque`, the same function
(:func:`~hydromj.bridge.readings.constraint_torque`) on the same rows."""

from __future__ import annotations

import numba

from hydromj.bridge.pointers import f64, i32, int32_at, word
from hydromj.bridge.readings import constraint_torque
from hydromj.bridge.structs import loop_layout
from hydromj.hydraulics.jit import jitable

_LAYOUT = loop_layout()
if _LAYOUT is None:
    raise ImportError("this MuJoCo build's mjData layout is not recognised for the loop")
NEFC = _LAYOUT.nefc
EFC_TYPE, EFC_ROWNNZ, EFC_ROWADR, EFC_COLIND, EFC_J, EFC_FORCE = _LAYOUT.efc_arrays


@jitable
def _i32_pointer(base, offset):
    """The int32 array whose pointer sits at ``base + offset``."""
    return i32(word(base, offset))


@jitable
def _f64_pointer(base, offset):
    """The float64 array whose pointer sits at ``base + offset``."""
    return f64(word(base, offset))


@jitable
def environment_torque(data_address, qfrc_constraint, dof, nv, sparse):
    """τ_e on ``dof`` [N·m] as the Python loop measures it, on the constraint rows of the
    data at ``data_address`` (``sparse``: MuJoCo's sparse Jacobian)."""
    nefc = int32_at(data_address, NEFC)
    rows = max(nefc, 1)  # an empty arena array: a row never read
    kinds = numba.carray(_i32_pointer(data_address, EFC_TYPE), (rows,))
    force = numba.carray(_f64_pointer(data_address, EFC_FORCE), (rows,))
    rownnz = numba.carray(_i32_pointer(data_address, EFC_ROWNNZ), (rows,))
    rowadr = numba.carray(_i32_pointer(data_address, EFC_ROWADR), (rows,))
    if sparse:
        nnz = max(rowadr[nefc - 1] + rownnz[nefc - 1], 1) if nefc else 1
    else:
        nnz = max(nefc * nv, 1)
    colind = numba.carray(_i32_pointer(data_address, EFC_COLIND), (nnz if sparse else 1,))
    jacobian = numba.carray(_f64_pointer(data_address, EFC_J), (nnz,))
    return constraint_torque(
        qfrc_constraint, kinds, force, jacobian, rownnz, rowadr, colind, nefc, dof, nv, sparse
    )
