"""A linear second-order filter ``m x'' + b x' + k x = u``, discretised exactly for a
zero-order-hold input at a fixed period."""

from __future__ import annotations

import functools

import numpy as np
from scipy.linalg import expm

from hydromj.errors import ParameterError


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
        self._phi, self._gamma = step[:, :2], step[:, 2]
        self._phi_half, self._gamma_half = half[:, :2], half[:, 2]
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
        a = (u - self.damping * v - self.stiffness * x) / self.mass
        return a, (u_rate - self.damping * a - self.stiffness * v) / self.mass

    def midpoint(self, u: float) -> tuple[float, float]:
        """``(x, x')`` half a period ahead with ``u`` held: where the tick is on average."""
        phi, gamma = self._phi_half, self._gamma_half
        x, v = self.position, self.velocity
        return (
            phi[0, 0] * x + phi[0, 1] * v + gamma[0] * u,
            phi[1, 0] * x + phi[1, 1] * v + gamma[1] * u,
        )

    def advance(self, u: float) -> None:
        """Hold ``u`` for one period and move the state to the end of it."""
        phi, gamma = self._phi, self._gamma
        x, v = self.position, self.velocity
        self.position = phi[0, 0] * x + phi[0, 1] * v + gamma[0] * u
        self.velocity = phi[1, 0] * x + phi[1, 1] * v + gamma[1] * u
