"""The numbers shown over the scene while it runs: plain ASCII (the viewer's font has no
Greek), pressures in MPa, SI otherwise."""

from __future__ import annotations

from collections.abc import Mapping

KEYS_HELP = (
    ("space", "pause / resume"),
    ("right arrow", "one tick, paused"),
    ("backspace", "reset"),
    ("push", "double-click the link, ctrl + right-drag"),
    ("tab, shift + tab", "MuJoCo's panels"),
)


def overlay_text(
    row: Mapping[str, float], status: str, rate: float, push_nm: float
) -> tuple[str, str]:
    """The two columns (labels, values) of the overlay for the tick ``row`` (its traces by
    name, SI units), the session's ``status`` (running, paused...), its achieved ``rate``
    [simulated s per wall s] and the mouse's push on the joint now ``push_nm`` [N·m]."""
    reference = "theta_imp_rad" if "theta_imp_rad" in row else "theta_des_rad"
    lines = [
        ("time", f"{row['time_s']:.3f} s, {status}"),
        ("speed", f"{rate:.2f} x real time"),
        ("link angle theta", f"{row['theta_rad']:+.4f} rad"),
        ("theta_I" if reference == "theta_imp_rad" else "theta_d", f"{row[reference]:+.4f} rad"),
        ("valve current", f"{row['current_a']:+.3f} A"),
        ("P1 / P2", f"{row['p1_pa'] / 1e6:.2f} / {row['p2_pa'] / 1e6:.2f} MPa"),
        ("load pressure", f"{row['load_pressure_pa'] / 1e6:+.2f} MPa"),
        ("tau_e on the link", f"{row['contact_torque_nm']:+.2f} N m"),
        ("of it, the push", f"{push_nm:+.2f} N m"),
    ]
    return _columns(lines)


def keys_text() -> tuple[str, str]:
    """The keys' help, as the overlay's two columns."""
    return _columns(KEYS_HELP)


def _columns(lines) -> tuple[str, str]:
    return "\n".join(k for k, _ in lines), "\n".join(v for _, v in lines)
