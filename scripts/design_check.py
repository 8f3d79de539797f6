"""The design rule against the plant on a held-out set the rule was not tuned on: walls at
other angles, stiffnesses, gains and dampings, non-zero desired torques, damped walls,
spring paddles, the swaying pole, both controller variants, and eight walls the linear loop
alone finds lightly damped (3 s runs of the §5.2 cycloid).
Every number into docs/design_check.json.

    python scripts/design_check.py [--json docs/design_check.json] [--small]

``--small`` (the test's) checks two points only: the first and the first lightly damped one.
"""

from __future__ import annotations

import json
from pathlib import Path

from script_help import said, script_parser

from hydromj.paper.experiments import SPECS_DIR
from hydromj.spec import RunSpec
from hydromj.study.validation import agreement, validate

ROBUST = {"controller.variant": "robust"}
POINTS = {  # label: (scene, changes)
    "wall 0.08 rad, K_e 80": (
        "torsional_wall",
        {"environment.angle_rad": 0.08, "environment.stiffness_nm_rad": 80.0},
    ),
    "wall 0.20 rad, K_e 900, K_f 5": (
        "torsional_wall",
        {
            "environment.angle_rad": 0.2,
            "environment.stiffness_nm_rad": 900.0,
            "impedance.torque_gain": 5.0,
        },
    ),
    "wall 0.12 rad, K_e 300, K_f 80": (
        "torsional_wall",
        {
            "environment.angle_rad": 0.12,
            "environment.stiffness_nm_rad": 300.0,
            "impedance.torque_gain": 80.0,
        },
    ),
    "wall 0.15 rad, K_e 150, B_d 900": (
        "torsional_wall",
        {
            "environment.angle_rad": 0.15,
            "environment.stiffness_nm_rad": 150.0,
            "impedance.damping_nm_s_rad": 900.0,
        },
    ),
    "wall, B_d 150, tau_d 1": (
        "torsional_wall",
        {"impedance.damping_nm_s_rad": 150.0, "desired_torque.torque_nm": 1.0},
    ),
    "wall 0.15 rad, K_e 400, K_f 20, tau_d -0.5": (
        "torsional_wall",
        {
            "environment.angle_rad": 0.15,
            "environment.stiffness_nm_rad": 400.0,
            "impedance.torque_gain": 20.0,
            "desired_torque.torque_nm": -0.5,
        },
    ),
    "wall 0.15 rad, K_e 1000, K_f 0": (
        "torsional_wall",
        {
            "environment.angle_rad": 0.15,
            "environment.stiffness_nm_rad": 1000.0,
            "impedance.torque_gain": 0.0,
        },
    ),
    # The two held-out walls whose settled torque is furthest from eq. 19's (issue 32).
    "wall 0.20 rad, K_e 130, K_f 70, tau_d -0.5": (
        "torsional_wall",
        {
            "environment.angle_rad": 0.2,
            "environment.stiffness_nm_rad": 130.0,
            "impedance.torque_gain": 70.0,
            "desired_torque.torque_nm": -0.5,
        },
    ),
    "wall 0.13 rad, K_e 1500, K_f 3": (
        "torsional_wall",
        {
            "environment.angle_rad": 0.13,
            "environment.stiffness_nm_rad": 1500.0,
            "impedance.torque_gain": 3.0,
        },
    ),
    "damped wall B_e 3": ("damped_wall", {"environment.damping_nm_s_rad": 3.0}),
    "damped wall B_e 5": ("damped_wall", {}),
    "damped wall B_e 5, K_f 10": ("damped_wall", {"impedance.torque_gain": 10.0}),
    "paddle, face 2000": ("spring_paddle", {}),
    "paddle K 150, face 400, 0.14 rad": (
        "spring_paddle",
        {
            "environment.stiffness_nm_rad": 150.0,
            "environment.contact_stiffness_nm_rad": 400.0,
            "environment.angle_rad": 0.14,
        },
    ),
    "paddle, face 150": ("spring_paddle", {"environment.contact_stiffness_nm_rad": 150.0}),
    "paddle, face 5000, robust": (
        "spring_paddle",
        {"environment.contact_stiffness_nm_rad": 5000.0, **ROBUST},
    ),
    "pole": ("swaying_pole", {}),
    "robust, wall 0.15 rad, K_e 800, K_f 30": (
        "torsional_wall",
        {
            "environment.angle_rad": 0.15,
            "environment.stiffness_nm_rad": 800.0,
            "impedance.torque_gain": 30.0,
            **ROBUST,
        },
    ),
}
# Lightly damped by the linear loop alone (ζ 0.03-0.11), where the play and the friction
# decide: picked by that verdict alone, before any of them was run, and all kept.
LIGHTLY_DAMPED = {  # label: (variant changes, θ_e [rad], K_e [N·m/rad], field, value)
    "wall 0.10 rad, K_e 230, K_f 40": ({}, 0.10, 230.0, "impedance.torque_gain", 40.0),
    "wall 0.18 rad, K_e 350, K_f 28": ({}, 0.18, 350.0, "impedance.torque_gain", 28.0),
    "wall 0.12 rad, K_e 600, K_f 15": ({}, 0.12, 600.0, "impedance.torque_gain", 15.0),
    "wall 0.15 rad, K_e 240, B_d 250": ({}, 0.15, 240.0, "impedance.damping_nm_s_rad", 250.0),
    "robust, wall 0.15 rad, K_e 850, K_f 32": (
        ROBUST,
        0.15,
        850.0,
        "impedance.torque_gain",
        32.0,
    ),
    "robust, wall 0.12 rad, K_e 600, B_d 80": (
        ROBUST,
        0.12,
        600.0,
        "impedance.damping_nm_s_rad",
        80.0,
    ),
    "robust, wall 0.18 rad, K_e 450, B_d 60": (
        ROBUST,
        0.18,
        450.0,
        "impedance.damping_nm_s_rad",
        60.0,
    ),
    "robust, wall 0.10 rad, K_e 300, B_d 35": (
        ROBUST,
        0.10,
        300.0,
        "impedance.damping_nm_s_rad",
        35.0,
    ),
}
POINTS |= {
    label: (
        "torsional_wall",
        {
            **variant,
            "environment.angle_rad": angle,
            "environment.stiffness_nm_rad": stiffness,
            field: value,
        },
    )
    for label, (variant, angle, stiffness, field, value) in LIGHTLY_DAMPED.items()
}


def specs(labels=None) -> dict[str, RunSpec]:
    """The held-out points' run descriptions (those of ``labels``, or all), by label."""
    base = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml").to_dict()
    points = {}
    for label, (scene, changes) in POINTS.items():
        if labels is not None and label not in labels:
            continue
        data = {**base, "scene": scene, "environment": {}}
        points[label] = RunSpec.from_dict(data).with_changes(changes)
    return points


def settled_torque_error(rows: list[dict]) -> dict | None:
    """The settled torque against eq. 19's over the points that settle smoothly: the lowest
    and highest relative error, where, and the steady tracking error θ − θ_I there (the
    cause: the valve's hysteresis and leakage hold the joint a little off θ_I)."""
    settled = [r for r in rows if r["settled_torque_error"] == r["settled_torque_error"]]
    if not settled:
        return None
    low = min(settled, key=lambda r: r["settled_torque_error"])
    high = max(settled, key=lambda r: r["settled_torque_error"])
    return {
        "points": len(settled),
        "min": low["settled_torque_error"],
        "min_point": low["point"],
        "min_tracking_rad": low["settled_tracking_error_rad"],
        "max": high["settled_torque_error"],
        "max_point": high["point"],
        "max_tracking_rad": high["settled_tracking_error_rad"],
        "max_abs_tracking_rad": max(abs(r["settled_tracking_error_rad"]) for r in settled),
    }


def main() -> None:
    parser = script_parser(__doc__)
    default = Path(__file__).resolve().parents[1] / "docs" / "design_check.json"
    parser.add_argument("--json", default=str(default), help="where to write the numbers")
    parser.add_argument("--small", action="store_true", help="two points only")
    args = parser.parse_args()
    labels = (next(iter(POINTS)), next(iter(LIGHTLY_DAMPED))) if args.small else None
    rows = said("the held-out points", lambda: validate(specs(labels)))
    for row in rows:
        print(
            f"{row['point']:44s} plant {row['plant']:11s} rule {row['full_loop']:11s}"
            f"{'' if row['full_loop_agrees'] else '(wrong)':8s} hand-built "
            f"{row['hand_built']:11s}{'' if row['hand_built_agrees'] else '(wrong)':8s}"
            f" peak {row['peak_torque_nm']:.3f} predicted {row['predicted_peak_torque_nm']:.3f}"
        )
    report = {"points": len(rows), "rows": rows}
    smooth = [
        r for r in rows if r["plant"] == "smooth" and r["environment"]["kind"] != "swaying_pole"
    ]
    report["smooth_points"] = len(smooth)
    report["settled_torque_error"] = settled_torque_error(smooth)
    errors = sorted(abs(r["peak_torque_error"]) for r in smooth)
    report["max_abs_peak_torque_error"] = errors[-1] if errors else None
    report["peaks_within_1_percent"] = sum(e <= 0.01 for e in errors)
    light = [r for r in rows if r["point"] in LIGHTLY_DAMPED]
    report["lightly_damped_points"] = len(light)
    report["lightly_damped_full_loop_agreed"] = agreement(light)[0]
    report["lightly_damped_linear_agreed"] = agreement(light, "linear")[0]
    report["quiet_points"] = sum(r["full_loop"] == "quiet" for r in rows)
    for rule in ("full_loop", "linear", "hand_built"):
        agreed, total = agreement(rows, rule)
        report[f"{rule}_agreed"] = agreed
        print(f"{rule}: agrees with the plant on {agreed} of {total}")
    Path(args.json).write_text(json.dumps(report, indent=2, allow_nan=True) + "\n")


if __name__ == "__main__":
    main()
