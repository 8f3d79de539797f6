"""A linear second-order filter ``m x'' + b x' + k x = u``, discretised exactly for a
zero-order-hold input at a fixed period."""

from __future__ import annotations

import functools

import numpy as np
from scipy.linalg import expm

from hydromj.errors import ParameterError
from hydromj.hydraulics.jit import jitable


@functools.lru_cache(maxsize=1024)
def _transitions(
    mass: float, damping: float, stiffness: float, period_s: float
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    block = np.zeros((3, 3))
    block[0, 1] = 1.0
    block[1, 0] = -stiffness / mass
    block[1, 1] = -damping / mass
    block[1, 2] = 1.0 / mass
    step = expm(block * period_s)
    half = expm(block * period_s / 2)
    return tuple(step[:2].ravel()), tuple(half[:2].ravel())


def held_transitions(
    mass: float, damping: float, stiffness: float, period_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """``[Φ | Γ]`` (2 × 3) of the filter held over one period and over half of one: the
    matrix exponential of the augmented system, computed once per parameter set. SciPy's
    ``expm`` leaves OpenBLAS's worker threads spinning after each call, which every
    controller reset paid: 0.1 s of CPU for 0.5 ms of wall time (docs/timings.json)."""
    step, half = _transitions(float(mass), float(damping), float(stiffness), float(period_s))
    return np.array(step).reshape(2, 3), np.array(half).reshape(2, 3)


@jitable
def held_step(transition, offset: int, x: float, v: float, u: float) -> tuple[float, float]:
    """``(x, x')`` after holding ``u`` for the period of ``transition[offset : offset + 6]``,
    the ``[Φ | Γ]`` rows of :func:`held_transitions` flattened (any indexable of floats)."""
    t, o = transition, offset
    return (
        t[o] * x + t[o + 1] * v + t[o + 2] * u,
        t[o + 3] * x + t[o + 4] * v + t[o + 5] * u,
    )


@jitable
def accelerations(
    mass: float, damping: float, stiffness: float, x: float, v: float, u: float, u_rate: float
) -> tuple[float, float]:
    """Second and third derivatives of x at ``(x, x')`` for the input ``u`` and its rate."""
    a = (u - damping * v - stiffness * x) / mass
    return a, (u_rate - damping * a - stiffness * v) / mass


class SecondOrderFilter:
    """State ``(x, x')`` advanced by the matrix exponential of one period, so a piecewise
    constant input gives the continuous solution at the sample times exactly (to rounding).

    ``m``, ``b``, ``k`` are in any consistent units; ``m`` must be positive.
    """

    def __init__(self, mass: float, damping: float, stiffness: float, period_s: float) -> None:
        if not mass > 0 or not period_s > 0:
            raise ParameterError(
                f"SecondOrderFilter: mass ({mass!r}) and period_s ({period_s!r}) must be > 0"
            )
        self.mass, self.damping, self.stiffness = mass, damping, stiffness
        self.period_s = period_s
        step, half = held_transitions(mass, damping, stiffness, period_s)
        self.step = tuple(step.ravel().tolist())  # [Φ | Γ] over one period, flattened
        self.half = tuple(half.ravel().tolist())  # and over half of one
        self.position = 0.0
        self.velocity = 0.0

    def reset(self, position: float, velocity: float = 0.0) -> None:
        """Set the state ``(x, x')``."""
        self.position, self.velocity = float(position), float(velocity)

    def derivatives(
        self, u: float, u_rate: float = 0.0, state: tuple[float, float] | None = None
    ) -> tuple[float, float]:
        """Second and third derivatives of x for the input ``u`` and its rate, at the current
        state or at ``state = (x, dx/dt)``."""
        x, v = (self.position, self.velocity) if state is None else state
        return accelerations(self.mass, self.damping, self.stiffness, x, v, u, u_rate)

    def midpoint(self, u: float) -> tuple[float, float]:
        """``(x, x')`` half a period ahead with ``u`` held: where the tick is on average."""
        return held_step(self.half, 0, self.position, self.velocity, u)

    def advance(self, u: float) -> None:
        """Hold ``u`` for one period and move the state to the end of it."""
        self.position, self.velocity = held_step(self.step, 0, self.position, self.velocity, u)
