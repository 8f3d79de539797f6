"""What the relays the linear loop leaves out do: map points where the linearised loop and
the plant disagree (and three that agree), each kicked at its settled contact in the scene
with every relay in place, without Coulomb friction (the joints' and the feed-forward's term
for it), without the torque motor's play, and without both; beside the linear loop's
verdict, the rule's and the plant's own 3 s run. Every number into docs/relays.json.

    python scripts/relay_check.py [--json docs/relays.json]
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from script_help import script_parser

from hydromj.design.full_loop import SETTLING
from hydromj.design.kick import kick_settled
from hydromj.design.linearise import settled_state
from hydromj.design.settled import OSCILLATION_FRACTION
from hydromj.spec import RunSpec
from hydromj.study.validation import validate, wall_point

KE = np.geomspace(100.0, 1000.0, 8)  # the maps' grids (README, "Studies")
KF = np.geomspace(5.0, 50.0, 8)
BD = np.geomspace(20.0, 320.0, 8)
POINTS = {  # label: (variant, K_e, K_f or None, B_d or None)
    "K_e 268, K_f 36": ("paper", KE[3], KF[6], None),
    "K_e 373, K_f 25.9": ("paper", KE[4], KF[5], None),
    "K_e 268, B_d 320": ("paper", KE[3], None, BD[7]),
    "K_e 518, K_f 18.6": ("paper", KE[5], KF[4], None),
    "K_e 300, K_f 50": ("paper", 300.0, 50.0, None),
    "robust, K_e 1000, K_f 25.9": ("robust", KE[7], KF[5], None),
    "robust, K_e 518, B_d 97.5": ("robust", KE[5], None, BD[4]),
    "robust, K_e 100, B_d 20": ("robust", KE[0], None, BD[0]),
    "robust, K_e 193, B_d 29.7": ("robust", KE[2], None, BD[1]),
    "the paper's wall": ("paper", None, None, None),
}
VARIANTS = ("all_relays", "no_friction", "no_play", "neither")


def spec_of(variant: str, stiffness, gain, damping) -> RunSpec:
    base = RunSpec(scene="torsional_wall")
    if variant == "robust":
        base = base.with_changes({"controller.variant": "robust"})
    if stiffness is None:
        return base
    return wall_point(base, float(stiffness), float(gain or 50.0), damping)


def kicked_ripples(spec: RunSpec) -> dict[str, dict]:
    """The largest kick's ripple (a fraction of the settled torque) with each relay in or
    out of the scene."""
    settled = settled_state(spec)
    if settled is None:
        raise SystemExit(f"relay_check: no settled state to kick at {spec.environment}")
    no_play = spec.with_changes({"hydraulics.hysteresis_half_width_a": 0.0})
    # Friction out: the joints' and the feed-forward's term for it (kept alone, that term
    # pushes a frictionless joint: a relay of its own).
    unfeed = {"model.friction_torque_nm": 0.0}
    cases = {
        "all_relays": (spec, True),
        "no_friction": (spec.with_changes(unfeed), False),
        "no_play": (no_play, True),
        "neither": (no_play.with_changes(unfeed), False),
    }
    out = {}
    for name, (variant, friction) in cases.items():
        largest = kick_settled(variant, settled, 1.0 if friction else 0.0)[-1]
        out[name] = {
            "rings": largest.rings,
            "ripple_fraction": largest.ripple_nm / abs(largest.torque_nm),
            "frequency_hz": largest.frequency_hz,
            "kick_rad_s": largest.speed_rad_s,
        }
    return out


def main() -> None:
    parser = script_parser(__doc__)
    default = Path(__file__).resolve().parents[1] / "docs" / "relays.json"
    parser.add_argument("--json", default=str(default), help="where to write the numbers")
    args = parser.parse_args()
    specs = {label: spec_of(*point) for label, point in POINTS.items()}
    # The plant's run, the rule's verdict and its linear loop's, from the sweep's metrics.
    rows = [
        {
            "point": row["point"],
            "linear": row["linear"],
            "linear_frequency_hz": row["full_loop_frequency_hz"],
            "linear_damping_ratio": row["full_loop_damping_ratio"],
            "rule": row["full_loop"],
            "plant": row["plant"],
            "plant_ripple_fraction": row["ripple_fraction"],
            "friction_margin": row["full_loop_friction_margin"],
            "kicked": kicked_ripples(specs[row["point"]]),
        }
        for row in validate(specs)
    ]
    quiet = [r for r in rows if r["rule"] == "quiet"]
    stable = [r for r in rows if r["linear"] != "unstable"]
    summary = {
        "points": len(rows),
        "oscillation_fraction": OSCILLATION_FRACTION,
        "rule_agreed": sum((r["rule"] in SETTLING) == (r["plant"] == "smooth") for r in rows),
        "linear_agreed": sum((r["linear"] == "smooth") == (r["plant"] == "smooth") for r in rows),
        "quiet": len(quiet),
        "quiet_friction_margin_range": [
            min((r["friction_margin"] for r in quiet), default=None),
            max((r["friction_margin"] for r in quiet), default=None),
        ],
        **{
            f"quiet_ringing_{name}": sum(r["kicked"][name]["rings"] for r in quiet)
            for name in VARIANTS[1:]
        },
        "stable_points": len(stable),
        **{
            f"stable_ringing_{name}": sum(r["kicked"][name]["rings"] for r in stable)
            for name in VARIANTS
        },
        "no_friction_ripple_range": [
            min(
                r["kicked"]["no_friction"]["ripple_fraction"]
                for r in stable
                if r["kicked"]["no_friction"]["rings"]
            ),
            max(r["kicked"]["no_friction"]["ripple_fraction"] for r in stable),
        ],
        "rows": rows,
    }
    Path(args.json).write_text(json.dumps(summary, indent=2) + "\n")
    for r in rows:
        kicked = "  ".join(f"{name}: {v['ripple_fraction']:.2%}" for name, v in r["kicked"].items())
        print(
            f"{r['point']:28s} linear {r['linear']:11s} rule {r['rule']:11s} plant "
            f"{r['plant']:11s} ({r['plant_ripple_fraction']:.2%}) | {kicked}"
        )


if __name__ == "__main__":
    main()
