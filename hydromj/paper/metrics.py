"""Numbers measured from a run's traces: tracking, current use and contact behaviour."""

from __future__ import annotations

import numpy as np

from hydromj.design.settled import CONTACT_THRESHOLD_NM
from hydromj.sim import Result

SETTLED_WINDOW_S = 0.5
"""The last this-many seconds of a run are its settled part [s]."""


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def tracking(result: Result, current_limit_a: float, settled_from_s: float | None = None) -> dict:
    """Tracking of θ_I (or θ_d for the PD servo) and the current the valve took."""
    t = result["time_s"]
    reference = result.get("theta_imp_rad", result.get("theta_des_rad"))
    error = result["theta_rad"] - reference
    start = t[-1] - SETTLED_WINDOW_S if settled_from_s is None else settled_from_s
    out = {
        "max_error_rad": float(np.max(np.abs(error))),
        "settled_error_rad": float(np.max(np.abs(error[t >= start]))),
        "final_error_rad": float(error[-1]),
        "max_current_a": float(np.max(np.abs(result["current_a"]))),
        "saturated_fraction": float(
            np.mean(np.abs(result["current_unsaturated_a"]) > current_limit_a)
        ),
    }
    if "current_ff_a" in result:
        out["rms_current_ff_a"] = _rms(result["current_ff_a"])
        out["rms_current_fb_a"] = _rms(result["current_fb_a"])
    return out


def reversals(signal: np.ndarray, band: float) -> int:
    """How often ``signal`` turns back by more than ``band`` from its last extreme: a count of
    swings that ignores ripple smaller than ``band``."""
    count = 0
    direction = 0  # +1 rising, -1 falling, 0 not yet moved by a band
    extreme = float(signal[0])
    for value in signal[1:]:
        value = float(value)
        if direction == 0:
            if abs(value - extreme) > band:
                direction, extreme = (1 if value > extreme else -1), value
        elif direction * (value - extreme) > 0:
            extreme = value
        elif abs(value - extreme) > band:
            count += 1
            direction, extreme = -direction, value
    return count


def contact(result: Result, swing_band_fraction: float = 0.02) -> dict:
    """First contact, bounces, peak and settled torque on the environment (``−τ_e``)."""
    t = result["time_s"]
    torque = -result["contact_torque_nm"]  # what the link applies to the environment
    touching = np.abs(torque) > CONTACT_THRESHOLD_NM
    if not touching.any():
        return {"first_contact_s": None, "bounces": 0, "peak_torque_nm": 0.0}
    first = int(np.argmax(touching))
    after = touching[first:]
    losses = int(np.count_nonzero(np.diff(after.astype(int)) == -1))
    settled = float(np.mean(torque[t >= t[-1] - SETTLED_WINDOW_S]))
    peak = float(np.max(torque))
    return {
        "first_contact_s": float(t[first]),
        "bounces": losses,
        "peak_torque_nm": peak,
        "settled_torque_nm": settled,
        "overshoot_fraction": (peak - settled) / settled if settled > 0 else float("inf"),
        "swings": reversals(torque[first:], swing_band_fraction * max(abs(settled), 1e-9)),
    }


def settled_ripple(result: Result) -> float:
    """Half the peak-to-peak of the torque on the environment over the settled window,
    relative to its mean there (0 for a steady contact; inf with no mean torque)."""
    t = result["time_s"]
    torque = -result["contact_torque_nm"][t >= t[-1] - SETTLED_WINDOW_S]
    mean = float(np.mean(torque))
    return float(np.ptp(torque)) / 2 / mean if mean > CONTACT_THRESHOLD_NM else float("inf")


def sinusoid_amplitude(time_s: np.ndarray, values: np.ndarray, frequency_hz: float) -> float:
    """Amplitude of the ``frequency_hz`` component of ``values`` (least squares on a sine,
    a cosine and a constant) [the unit of ``values``]."""
    w = 2 * np.pi * frequency_hz
    basis = np.column_stack([np.sin(w * time_s), np.cos(w * time_s), np.ones_like(time_s)])
    coeffs, *_ = np.linalg.lstsq(basis, values, rcond=None)
    return float(np.hypot(coeffs[0], coeffs[1]))


STOPPED_RAD_S = 0.01
"""|θ̇| below this, and staying below, counts as stopped [rad/s]."""


def break_response(result: Result, current_limit_a: float) -> dict | None:
    """What the joint does after an environment gives way (``environment_broken``): when,
    at what torque, how far θ runs past where it was, the peak current, the time to stop."""
    broken = result.get("environment_broken")
    if broken is None or not np.any(broken > 0):
        return None
    t, theta, omega = result["time_s"], result["theta_rad"], result["omega_rad_s"]
    k = int(np.argmax(broken > 0))
    moving = np.flatnonzero(np.abs(omega[k:]) >= STOPPED_RAD_S)
    stop = k + int(moving[-1]) + 1 if moving.size else k
    return {
        "break_time_s": float(t[k]),
        "torque_at_break_nm": float(-result["contact_torque_nm"][k]),
        "torque_tick_before_nm": float(-result["contact_torque_nm"][k - 1]) if k else 0.0,
        "angle_at_break_rad": float(theta[k]),
        "overshoot_rad": float(np.max(theta[k:]) - theta[-1]),
        "peak_current_after_a": float(np.max(np.abs(result["current_a"][k:]))),
        "saturated_after_fraction": float(
            np.mean(np.abs(result["current_unsaturated_a"][k:]) > current_limit_a)
        ),
        "time_to_stop_s": float(t[stop] - t[k]) if stop < len(t) else None,
    }
