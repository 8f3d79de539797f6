"""The one Newton of the design rules: a tick map's fixed point ``tick(x) = x``, with the
differenced Jacobian (:mod:`hydromj.design.differences`), for the elbow's MuJoCo loop and
any machine's alike.

Every state is measured on its own scale (pressures in MPa-sized units, flows in 1e-5 m³/s,
angles in rad alike): unscaled, the system spans 20 decades and the solve loses the step.
A step that does not lower the residual is halved until one does; when none does, the state
is as settled as Newton gets it (a limit cycle's average: the contact is far from linear
there, and full steps swing the residual without end).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hydromj.errors import HydromjError

ITERATIONS = 12
"""Newton's steps at most."""
TOLERANCE = 1e-9
"""The scaled residual where Newton stops."""
SETTLED_RESIDUAL = 1e-6
"""Largest scaled residual a state may keep and still count as settled (a fixed point)."""
HALVINGS = 12
"""A step is halved at most this many times in search of a lower residual."""
IDENTITY_ATOL = 1e-12
"""A Jacobian's row within this of the identity's is a state the tick does not move."""


def scale_of(x: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """Each state's scale: its size, and never less than a thousand of its difference
    steps (a state at 0, a small angle)."""
    return np.maximum(np.abs(x), steps * 1e3)


def residual(
    tick: Callable[[np.ndarray], np.ndarray],
    x: np.ndarray,
    scale: np.ndarray,
    known: np.ndarray | None = None,
) -> float:
    """The largest scaled move ``|tick(x) - x| / scale`` over the ``known`` states (all when
    None); inf where the tick leaves the plant's domain (a pressure below 0)."""
    try:
        moved = tick(x) - x
    except HydromjError:
        return np.inf
    if known is not None:
        moved, scale = moved[known], scale[known]
    return float(np.max(np.abs(moved) / scale))


def moving(jacobian: np.ndarray, known: np.ndarray | None = None) -> np.ndarray:
    """The states the tick moves (a mask): a row within :data:`IDENTITY_ATOL` of the
    identity's is a state held as it is (the ideal supply, a washout held, an unused
    filter: a pole at exactly 1 that nothing excites); a state not ``known`` is left out."""
    n = len(jacobian)
    still = np.all(np.abs(jacobian - np.eye(n)) <= IDENTITY_ATOL, axis=1)
    return ~still if known is None else ~still & known


def fixed_point(
    tick: Callable[[np.ndarray], np.ndarray],
    x: np.ndarray,
    scale: np.ndarray,
    jacobian: Callable[[np.ndarray], np.ndarray],
    known: np.ndarray | None = None,
) -> tuple[np.ndarray, float]:
    """Newton on ``tick(x) = x`` from ``x`` over the ``known`` states (the rest held as
    they are), ``jacobian(x)`` the tick's: the state it ends at and its scaled residual
    (:func:`residual`; a fixed point when under :data:`SETTLED_RESIDUAL`)."""
    x = x.copy()
    now = residual(tick, x, scale, known)
    for _ in range(ITERATIONS):
        if now < TOLERANCE:
            break
        a = jacobian(x)
        keep = moving(a, known)
        s = scale[keep]
        system = (a[np.ix_(keep, keep)] - np.eye(int(keep.sum()))) * s[None, :] / s[:, None]
        step = np.zeros_like(x)
        step[keep] = s * np.linalg.lstsq(system, -(tick(x) - x)[keep] / s, rcond=None)[0]
        for _ in range(HALVINGS):
            trial = residual(tick, x + step, scale, known)
            if trial < now:
                x, now = x + step, trial
                break
            step = step / 2
        else:
            break  # no step lowers it: as settled as it gets
    return x, now
