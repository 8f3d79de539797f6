"""The one numerical Jacobian of the design rules: central differences of a vector function,
column by column (the elbow's hand-built loop and its MuJoCo tick, a machine's tick)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np


def central_differences(
    f: Callable[[np.ndarray], np.ndarray],
    x: np.ndarray,
    steps: Sequence[float] | np.ndarray,
    known: np.ndarray | None = None,
) -> np.ndarray:
    """The columns ``df/dx_j = (f(x + h_j e_j) - f(x - h_j e_j)) / (2 h_j)``, ``h_j`` =
    ``steps[j]`` in ``x_j``'s units; where ``known[j]`` is False the column is zero and
    ``f`` is not called (a state held as it is)."""
    columns = []
    for j, h in enumerate(steps):
        if known is not None and not known[j]:
            columns.append(np.zeros(len(x)))
            continue
        up, down = x.copy(), x.copy()
        up[j] += h
        down[j] -= h
        columns.append((f(up) - f(down)) / (2 * h))
    return np.column_stack(columns)
