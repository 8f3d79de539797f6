"""The study's findings in numbers, from the sweep tables in docs/study/ (README, "Studies"):
every number into docs/study.json.

    python scripts/study_summary.py [--json docs/study.json]
"""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.csv as pa_csv
from script_help import script_parser

from hydromj.control.design import settled_contact_torque
from hydromj.spec import RunSpec
from hydromj.study.findings import agreements, monte_carlo, settled_edges, torque_and_saturation

STUDY = Path(__file__).resolve().parents[1] / "docs" / "study"
MAPS = {  # table: the two swept fields
    "ke_kf": ("environment.stiffness_nm_rad", "impedance.torque_gain"),
    "ke_bd": ("environment.stiffness_nm_rad", "impedance.damping_nm_s_rad"),
    "robust_ke_kf": ("environment.stiffness_nm_rad", "impedance.torque_gain"),
    "robust_ke_bd": ("environment.stiffness_nm_rad", "impedance.damping_nm_s_rad"),
}


def rows(name: str) -> list[dict]:
    table = pa_csv.read_csv(STUDY / f"{name}.csv").to_pylist()
    for row in table:
        row["error"] = row["error"] or ""
    return table


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("--json", default=str(STUDY.parent / "study.json"))
    args = parser.parse_args()
    report: dict = {}
    for name, (across, along) in MAPS.items():
        table = rows(name)
        edges = settled_edges(table, across, along)
        report[name] = {
            **agreements(table),
            **torque_and_saturation(table),
            "largest_settled_product": max(
                (e["product"] for e in edges if e["product"] == e["product"]), default=None
            ),
            "edges_by_stiffness": edges,
            "edges_by_second_field": settled_edges(table, along, across),
        }
    wall = RunSpec(scene="torsional_wall")
    env = wall.environment
    analytic = settled_contact_torque(
        wall.impedance,
        env.stiffness_felt_nm_rad(),
        env.contact_angle_rad,
        wall.trajectory(wall.run.duration_s).angle_rad,
        0.0,
    )
    report["mc"] = monte_carlo(rows("mc"), analytic)
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
    for name in MAPS:
        r = report[name]
        print(
            f"{name:13s} full loop settles {r['full_loop_settles']}/{r['points']} (linear loop "
            f"smooth {r['full_loop_smooth']}), stable "
            f"{r['full_loop_stable']}, eq. 18 {r['eq18']} ({r['eq18_fine_but_oscillating']} "
            f"fine but oscillating)"
        )


if __name__ == "__main__":
    main()
