"""The numbers shown over the scene while it runs: plain ASCII (the viewer's font has no
Greek, nor ·: N m for N·m), in the units every output shows (:mod:`hydromj.display`: bar
for pressure)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from hydromj.display import scale, shown

BAR = scale("pressure")
"""Pa to the shown pressure unit."""

KEYS_HELP = (
    ("space", "pause / resume"),
    ("right arrow", "one tick, paused"),
    ("backspace", "reset"),
    ("push", "double-click a body, ctrl + right-drag"),
    ("tab, shift + tab", "MuJoCo's panels"),
)

Lines = list[tuple[str, str]]


def session_lines(time_s: float, status: str, rate: float) -> Lines:
    """The session's own lines: its time [s], its ``status`` (running, paused...) and its
    achieved ``rate`` [simulated s per wall s]."""
    return [("time", f"{time_s:.3f} s, {status}"), ("speed", f"{rate:.2f} x real time")]


def elbow_lines(row: Mapping[str, float], push_nm: float) -> Lines:
    """The elbow's lines for the tick ``row`` (its traces by name, SI units) and the mouse's
    push on the joint now ``push_nm`` [N·m]."""
    reference = "theta_imp_rad" if "theta_imp_rad" in row else "theta_des_rad"
    return [
        ("link angle theta", f"{row['theta_rad']:+.4f} rad"),
        ("theta_I" if reference == "theta_imp_rad" else "theta_d", f"{row[reference]:+.4f} rad"),
        ("valve current", f"{row['current_a']:+.3f} A"),
        ("P1 / P2", f"{row['p1_pa'] * BAR:.1f} / {shown('pressure', row['p2_pa'], '.1f')}"),
        ("load pressure", shown("pressure", row["load_pressure_pa"], "+.1f")),
        ("tau_e on the link", f"{row['contact_torque_nm']:+.2f} N m"),
        ("of it, the push", f"{push_nm:+.2f} N m"),
    ]


def machine_lines(
    actuators: Sequence[tuple[str, str, float, float, float, float, float, float]],
    supply_pa: float,
    task: tuple[float, float, float, float] | None,
    push_n: float,
    push_nm: float,
) -> Lines:
    """A circuit's lines: per actuator ``(name, kind, position, reference, cap and rod
    pressures [Pa], current [A], force)`` (a cylinder's in m and N, a vane's in rad and N·m),
    the supply's pressure [Pa], an arm's task point and wrench from outside ``(x, z [m],
    F_x, F_z [N])``, and the size of the forces [N] and torques [N·m] pushed on from
    outside."""
    lines: Lines = []
    for name, kind, x, reference, cap, rod, current, force in actuators:
        unit, load = (
            ("mm", shown("force", force, "+.0f"))
            if kind == "cylinder"
            else ("mrad", f"{force:+.1f} N m")
        )
        where = f"{x * 1e3:.1f} {unit} (ref {reference * 1e3:.1f})"
        lines.append((name, f"{where}, {load}, {current:+.3f} A"))
        lines.append(("  cap / rod", f"{cap * BAR:.1f} / {shown('pressure', rod, '.1f')}"))
    lines.append(("supply", shown("pressure", supply_pa, ".1f")))
    if task is not None:
        x, z, fx, fz = task
        lines.append(("task point x, z", f"{x:.4f}, {z:.4f} m"))
        lines.append(("wrench from outside", f"F_x {fx:+.2f} N, F_z {fz:+.2f} N"))
    lines.append(("pushed from outside", f"{push_n:.1f} N, {push_nm:.2f} N m"))
    return lines


def columns(lines: Lines) -> tuple[str, str]:
    """The overlay's two columns (labels, values), a line each."""
    return "\n".join(k for k, _ in lines), "\n".join(v for _, v in lines)


def keys_text() -> tuple[str, str]:
    """The keys' help, as the overlay's two columns."""
    return columns(list(KEYS_HELP))
