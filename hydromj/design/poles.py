"""The one pole analysis of the design rules: a closed-loop tick map's pole ``z`` as a
continuous mode (``s = ln z / T``), and a map's modes (:func:`loop_modes`): its spectral
radius, its least damped oscillatory mode, and a folded vane's rotor's own mode told apart
from the loop's, for the elbow's rule and any machine's alike."""

from __future__ import annotations

import cmath
import dataclasses
import math
from collections.abc import Sequence

import numpy as np

ROTOR_SHARE = 0.9
"""A mode is the rotor's when the shaft's twist rate carries at least this share of its
motion, ``|ω_v − ω| / (|ω_v − ω| + |ω|)`` (the contact's modes turn rotor and link
together: a share near 0; the rotor's swings it against a link 180 times heavier: near 1)."""


@dataclasses.dataclass(frozen=True)
class LoopModes:
    """What a closed-loop tick map's poles say: the spectral radius, the least damped
    oscillatory mode of the loop [Hz, 1] ((0, 1) where none oscillates), and the least
    damped of the folded rotors' own modes (nan where there is none)."""

    spectral_radius: float
    frequency_hz: float
    damping_ratio: float
    rotor_frequency_hz: float = math.nan
    rotor_damping_ratio: float = math.nan


def loop_modes(
    matrix: np.ndarray, period_s: float, speeds: Sequence[tuple[int, int]] = ()
) -> LoopModes:
    """The modes of a closed-loop tick ``matrix`` at a tick of ``period_s`` [s]; ``speeds``:
    where each folded vane's link speed and rotor speed sit in its state, to tell a rotor's
    own mode (:data:`ROTOR_SHARE` of its motion in a shaft's twist, the shaft that twists
    most) from the loop's. One of each conjugate pair is read; a pole at the origin (a mode
    faster than the tick) is none."""
    poles, vectors = np.linalg.eig(matrix)
    radius = float(np.max(np.abs(poles)))
    frequency, damping = 0.0, 1.0
    rotor_frequency, rotor_damping = math.nan, math.nan
    for k, z in enumerate(poles):
        if z.imag <= 1e-12 or abs(z) < 1e-9:  # one of each pair; modes faster than the tick
            continue
        hz, zeta = continuous_mode(z, period_s)
        if speeds:
            twist, link = max(
                (abs(vectors[rotor, k] - vectors[hinge, k]), abs(vectors[hinge, k]))
                for hinge, rotor in speeds
            )
            if twist >= ROTOR_SHARE * (twist + link):
                if math.isnan(rotor_damping) or zeta < rotor_damping:  # the least damped
                    rotor_frequency, rotor_damping = hz, float(zeta)
                continue
        if zeta < damping:
            frequency, damping = hz, zeta
    return LoopModes(radius, frequency, float(damping), rotor_frequency, rotor_damping)


def continuous_mode(z: complex, period_s: float) -> tuple[float, float]:
    """The frequency [Hz] and damping ratio of a tick map's pole ``z`` at a tick of
    ``period_s`` [s], through its continuous equivalent ``s = ln z / T``."""
    s = cmath.log(z) / period_s
    return abs(s.imag) / (2 * math.pi), -s.real / abs(s)
