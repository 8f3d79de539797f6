"""One source, two paths: functions marked :func:`jitable` run as plain Python, and numba
compiles the very same functions (callees inlined) for the fast path.

Without numba installed, ``jitable`` is the identity and only the plain path exists.

On a step's hot path, read an array's entries before calling a function that branches, and
choose between values already read rather than read different arrays in different branches:
numba otherwise reference-counts the arrays there, an atomic increment and decrement on each
call (measured: 438 increments a MuJoCo step of the three-vane arm before, 259 after;
``circuit.supply_pressure`` alone cost two a call, in every branch of every right-hand side).
The order of the arithmetic is unchanged, so the results are the same bits.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable)

try:
    from numba.extending import register_jitable as _register
except ImportError:  # pragma: no cover - numba is a dependency; this keeps the plain path
    _register = None


def jitable(function: F) -> F:
    """Mark a plain function as callable from numba-compiled code (unchanged in Python)."""
    return function if _register is None else _register(function)


def numba_available() -> bool:
    """Whether the fast path can be compiled here."""
    return _register is not None
