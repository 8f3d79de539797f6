"""The one pole analysis of the design rules: a closed-loop tick map's pole ``z`` as a
continuous mode (``s = ln z / T``), and the least damped oscillatory one among a map's poles
(the elbow's loop separates its rotor's own mode first: :func:`~hydromj.design.full_loop.
verdict`)."""

from __future__ import annotations

import cmath
import math

import numpy as np


def continuous_mode(z: complex, period_s: float) -> tuple[float, float]:
    """The frequency [Hz] and damping ratio of a tick map's pole ``z`` at a tick of
    ``period_s`` [s], through its continuous equivalent ``s = ln z / T``."""
    s = cmath.log(z) / period_s
    return abs(s.imag) / (2 * math.pi), -s.real / abs(s)


def least_damped(poles: np.ndarray, period_s: float) -> tuple[float, float]:
    """Frequency [Hz] and damping ratio of the least damped oscillatory pole; ``(0, 1)`` if
    none oscillates."""
    best = (0.0, 1.0)
    for z in poles:
        if abs(z.imag) < 1e-9 or abs(z) == 0.0:
            continue
        hz, zeta = continuous_mode(z, period_s)
        if zeta < best[1]:
            best = (hz, zeta)
    return best
