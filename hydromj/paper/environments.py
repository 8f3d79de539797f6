"""The paper's §5.2 controller in every built-in environment (and a stiffer wall): does
contact settle, how often is it lost, how much does the valve saturate, and the torque
against the analytic value. Measured as it is: where the paper's set fails, it shows."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hydromj.control.design import contact_torque_response, settled_contact_torque
from hydromj.paper.metrics import (
    SETTLED_WINDOW_S,
    break_response,
    contact,
    settled_ripple,
    sinusoid_amplitude,
    tracking,
)
from hydromj.spec import RunSpec

SETTLED_RIPPLE = 0.02
"""A contact counts as settled when its torque ripples less than this (half peak-to-peak
over the last 0.5 s, relative to its mean) and it is never lost after first contact."""

CASES: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("torsional_wall", "the paper's wall", {}),
    (
        "torsional_wall",
        "a stiffer wall: 300 N·m/rad at 0.15 rad",
        {"environment.stiffness_nm_rad": 300.0, "environment.angle_rad": 0.15},
    ),
    ("damped_wall", "the wall with B_e = 5 N·m·s/rad", {}),
    ("spring_paddle", "a paddle on a spring, its face 2000 N·m/rad", {}),
    (
        "spring_paddle",
        "the paddle with a soft face: 150 N·m/rad",
        {"environment.contact_stiffness_nm_rad": 150.0},
    ),
    ("swaying_pole", "a pole swaying ±0.01 rad at 1 Hz", {}),
    ("brittle_roof", "a roof giving way at 1.5 N·m", {}),
    ("free_space", "free space", {}),
)
"""``(scene, what, changes)`` of each row, under the paper's §5.2 set (the defaults)."""


def measure(spec: RunSpec) -> dict[str, Any]:
    """Run ``spec`` and measure it (the numbers of one row)."""
    with spec.build() as sim:
        result = sim.run()
    limit = spec.feedback.current_limit_a
    row: dict[str, Any] = {"tracking": tracking(result, limit), "contact": contact(result)}
    env = spec.environment
    if env is not None and env.face_body is not None:
        final = spec.trajectory(spec.run.duration_s).angle_rad
        tau_d = spec.desired_torque(spec.run.duration_s).torque_nm
        stiffness = env.stiffness_felt_nm_rad()
        row["felt_stiffness_nm_rad"] = stiffness
        row["analytic_settled_torque_nm"] = settled_contact_torque(
            spec.impedance, stiffness, env.contact_angle_rad, final, tau_d
        )
        row["ripple_fraction"] = settled_ripple(result)
        if env.kind == "swaying_pole" and env.sway_frequency_hz > 0:
            t = result["time_s"]
            period = 1.0 / env.sway_frequency_hz
            whole = period * max(1, int(2 * SETTLED_WINDOW_S / period))  # whole periods
            window = t >= t[-1] - whole
            torque = -result["contact_torque_nm"][window]
            row["mean_torque_nm"] = float(torque.mean())
            row["ripple_amplitude_nm"] = sinusoid_amplitude(
                t[window], torque, env.sway_frequency_hz
            )
            row["predicted_ripple_amplitude_nm"] = env.sway_amplitude_rad * abs(
                contact_torque_response(spec.impedance, stiffness, env.sway_frequency_hz)
            )
    row["break"] = break_response(result, limit)
    touched = row["contact"]["first_contact_s"] is not None
    row["settles"] = (
        touched
        and row["contact"]["bounces"] == 0
        and row["ripple_fraction"] < SETTLED_RIPPLE
        and row["break"] is None
    )
    return row


def environment_table(progress: Callable[[str], None] = lambda line: None) -> list[dict]:
    """Every row of :data:`CASES`, measured."""
    rows = []
    for scene, what, changes in CASES:
        spec = RunSpec(scene=scene).with_changes(changes)
        row = {"scene": scene, "what": what, "changes": changes, **measure(spec)}
        rows.append(row)
        progress(f"{scene:16s} {what}")
    return rows


def _f(value: float | None, digits: int = 3) -> str:
    return "—" if value is None else f"{value:.{digits}g}"


def table_markdown(rows: list[dict]) -> str:
    """The README's table of the rows."""
    lines = [
        "| scene | environment | settles | contact lost after first | saturated | peak torque "
        "[N·m] | settled torque [N·m] | analytic [N·m] | ripple |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        c, tr = r["contact"], r["tracking"]
        if c["first_contact_s"] is None:
            lines.append(
                f"| `{r['scene']}` | {r['what']} | no contact | — | "
                f"{100 * tr['saturated_fraction']:.1f} % | — | — | — | — |"
            )
            continue
        brk = r["break"]
        settles = "yes" if r["settles"] else ("breaks" if brk else "no")
        settled = c["settled_torque_nm"] if brk is None else None
        ripple = "—" if brk else f"{100 * r['ripple_fraction']:.1f} %"
        if "ripple_amplitude_nm" in r and c["bounces"] == 0:  # a moving environment
            settles, settled = "keeps contact", r["mean_torque_nm"]
            ripple = (
                f"± {r['ripple_amplitude_nm']:.3f} N·m (linear model "
                f"{r['predicted_ripple_amplitude_nm']:.3f})"
            )
        lines.append(
            f"| `{r['scene']}` | {r['what']} | {settles} | {c['bounces']} | "
            f"{100 * tr['saturated_fraction']:.1f} % | {_f(c['peak_torque_nm'])} | "
            f"{_f(settled)} | {_f(r.get('analytic_settled_torque_nm'))} | "
            f"{ripple} |"
        )
    return "\n".join(lines) + "\n"
