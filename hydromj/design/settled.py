"""A settled contact judged from its torque: the ripple about the trend, the mean, the
strongest frequency, and whether it oscillates (one test for a run's settled part and for
the design rule's kicked contact, so the two judge alike)."""

from __future__ import annotations

import dataclasses

import numpy as np

CONTACT_THRESHOLD_NM = 1e-6
"""|τ_e| above this counts as touching [N·m] (the wall's force is exactly zero apart)."""
OSCILLATION_FRACTION = 0.01
"""A settled contact oscillates when its ripple (half the peak-to-peak) passes 1 % of its
mean torque, or when it loses contact there."""


@dataclasses.dataclass(frozen=True)
class SettledTorque:
    """The torque on the environment over a settled window."""

    mean_nm: float  # its mean [N·m]
    ripple_nm: float  # half the peak-to-peak about a straight-line trend [N·m]
    frequency_hz: float  # the strongest frequency about the trend (0: not oscillating) [Hz]
    touching: bool  # in contact over the whole window
    oscillating: bool  # ripple over OSCILLATION_FRACTION of the mean, or contact lost


def strongest_frequency(values: np.ndarray, period_s: float) -> float:
    """The strongest non-zero frequency of ``values`` sampled every ``period_s`` [Hz] (0 for
    fewer than 8 samples or a constant)."""
    if len(values) < 8 or np.ptp(values) == 0:
        return 0.0
    spectrum = np.abs(np.fft.rfft(values - values.mean()))
    frequencies = np.fft.rfftfreq(len(values), period_s)
    return float(frequencies[1 + int(np.argmax(spectrum[1:]))])


def judge_settled(torque_nm: np.ndarray, period_s: float) -> SettledTorque:
    """Judge ``torque_nm`` (the torque on the environment, −τ_e, sampled every
    ``period_s`` [s]) over a settled window. About its trend: a contact still creeping
    slowly to rest is no ripple."""
    tail = np.asarray(torque_nm, dtype=float)
    ticks = np.arange(len(tail))
    trend = np.polyval(np.polyfit(ticks, tail, 1), ticks) if len(tail) > 2 else tail
    ripple = float(np.ptp(tail - trend) / 2)
    mean = float(tail.mean())
    touching = bool((np.abs(tail) > CONTACT_THRESHOLD_NM).all())
    oscillating = not touching or ripple > OSCILLATION_FRACTION * abs(mean)
    frequency = strongest_frequency(tail - trend, period_s) if oscillating else 0.0
    return SettledTorque(mean, ripple, frequency, touching, oscillating)
