"""The full-loop design rule against the plant on the README's points (θ_e = 0.15 rad, the
§5.2 impedance unless a point says otherwise): every number into docs/full_loop.json.

    python scripts/full_loop_table.py [--json docs/full_loop.json]
"""

from __future__ import annotations

import json
from pathlib import Path

from script_help import script_parser

from hydromj.paper.experiments import SPECS_DIR
from hydromj.spec import RunSpec
from hydromj.study.validation import agreement, validate, wall_point

POINTS = (  # K_e [N·m/rad], K_f, B_d [N·m·s/rad] (None: the paper's)
    (300.0, 20.0, None),
    (300.0, 28.0, None),
    (300.0, 35.0, None),
    (300.0, 40.0, None),
    (250.0, 50.0, None),
    (300.0, 50.0, 160.0),
    (500.0, 10.0, None),
    (500.0, 25.0, None),
    (1000.0, 5.0, None),
    (1000.0, 15.0, None),
)


def specs() -> dict[str, RunSpec]:
    base = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
    return {
        f"K_e {stiffness:g}, K_f {gain:g}, B_d {damping or 'paper'}": wall_point(
            base, stiffness, gain, damping
        )
        for stiffness, gain, damping in POINTS
    }


def paper_set() -> dict:
    """`hydromj design` of the paper's set against 300 N·m/rad at 0.15 rad (its edges)."""
    from hydromj.design.full_loop import Contact
    from hydromj.design.report import design_report

    spec = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml").with_changes(
        {"environment.stiffness_nm_rad": 300.0, "environment.angle_rad": 0.15}
    )
    report = design_report(spec, 300.0, 300.0, Contact(300.0, 0.15), "the README's wall")
    return report.to_dict()


def main() -> None:
    parser = script_parser(__doc__)
    default = Path(__file__).resolve().parents[1] / "docs" / "full_loop.json"
    parser.add_argument("--json", default=str(default), help="where to write the numbers")
    args = parser.parse_args()
    rows = validate(specs())
    agreed, total = agreement(rows)
    hand_built, _ = agreement(rows, "hand_built")
    for row in rows:
        print(
            f"{row['point']:32s} rule {row['full_loop']:11s} plant "
            f"{'smooth' if row['plant_smooth'] else 'oscillating':11s} "
            f"ripple {100 * row['ripple_fraction']:7.3f} % losses {row['contact_losses']}"
        )
    print(
        f"the full loop agrees with the plant on {agreed} of {total} (the hand-built plant: "
        f"{hand_built})"
    )
    report = {"agreed": agreed, "hand_built_agreed": hand_built, "points": total, "rows": rows}
    report["paper_set"] = paper_set()
    Path(args.json).write_text(json.dumps(report, indent=2, allow_nan=True) + "\n")


if __name__ == "__main__":
    main()
