"""Small dense LU with partial pivoting, written out so numba compiles it inline: the
simplified-Newton matrix of a step is factored once and reused by every iteration."""

from __future__ import annotations

import numpy as np

from hydromj.hydraulics.jit import jitable


@jitable
def lu_factor(a: np.ndarray, pivots: np.ndarray) -> bool:
    """Factor square ``a`` in place into L (unit, below) and U; row swaps in ``pivots``.
    False if ``a`` is singular (a zero pivot)."""
    n = a.shape[0]
    for k in range(n):
        best = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[best, k]):
                best = i
        pivots[k] = best
        if a[best, k] == 0.0:
            return False
        if best != k:
            for j in range(n):
                a[k, j], a[best, j] = a[best, j], a[k, j]
        for i in range(k + 1, n):
            a[i, k] /= a[k, k]
            factor = a[i, k]
            for j in range(k + 1, n):
                a[i, j] -= factor * a[k, j]
    return True


@jitable
def lu_solve(lu: np.ndarray, pivots: np.ndarray, b: np.ndarray) -> None:
    """Solve ``A x = b`` in place in ``b`` from :func:`lu_factor`'s output."""
    n = lu.shape[0]
    for k in range(n):
        swap = pivots[k]
        if swap != k:
            b[k], b[swap] = b[swap], b[k]
    for i in range(n):
        for j in range(i):
            b[i] -= lu[i, j] * b[j]
    for i in range(n - 1, -1, -1):
        for j in range(i + 1, n):
            b[i] -= lu[i, j] * b[j]
        b[i] /= lu[i, i]
