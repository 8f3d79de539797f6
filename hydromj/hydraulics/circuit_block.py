"""A circuit's implicit block: its states (:mod:`.circuit_layout`) and each cylinder's
extension, moving over the step at its step-start rate (as the folded elbow's link angle,
:mod:`.rotor`), so that the chambers' volumes follow the rods within the step."""

from __future__ import annotations

import numpy as np

from hydromj.hydraulics.circuit import circuit_rhs
from hydromj.hydraulics.circuit_layout import (
    EXTENSION,
    EXTENSION_RATE,
    branch_count,
    circuit_size,
    input_base,
)
from hydromj.hydraulics.jit import jitable


@jitable
def circuit_block_rhs(y: np.ndarray, u: np.ndarray, p: np.ndarray, out: np.ndarray) -> None:
    """dy/dt of the block: the circuit's right-hand side at the block's extensions (``u``'s
    are ignored), and each extension's rate, ``u``'s."""
    n = branch_count(p)
    size = circuit_size(n)
    inputs = u.copy()
    for k in range(n):
        inputs[input_base(k) + EXTENSION] = y[size + k]
        out[size + k] = u[input_base(k) + EXTENSION_RATE]
    circuit_rhs(y, inputs, p, out)
