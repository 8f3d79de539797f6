"""The design rule on the boom against its plant, on a held-out grid picked before any of it
ran: boom_press's bucket edge pressing soil of three stiffnesses (loose soil, compacted
soil, a concrete slab), under three force gains and three task dampings of the z axis, 27
points. Each point runs the plant through the press (held from 1.3 s to 2.4 s) and asks
the rule (``hydromj design``'s: the machine's tick linearised where the press holds still);
the plant settles where the pressing force ripples less than 1 % of itself over the
plateau's last third (a sweep's row of each point: ``hydromj sweep boom_press`` maps the
same). Every number into docs/boom_design.json.

    python scripts/boom_design_check.py [--json docs/boom_design.json] [--small]

The soils, as the edge meets them: the grounds' stiffnesses (:mod:`hydromj.environments.
ground`: a subgrade modulus times the edge's bearing area, 0.5 m of edge 5 cm deep, 0.025
m^2). Loose soil 10 MN/m^3 (2.5e5 N/m), compacted soil 80 MN/m^3 (2e6 N/m, the scene's
own), a slab on its bed 4 GN/m^3 (1e8 N/m); one damping on all three, 2e4 N·s/m (the grid
was picked, and run, with it: the grounds' own dashpots came after, and the slab's, 2e5
N·s/m, needs a step of 0.25 ms, boom_press_slab's). ``--small`` (the test's) judges one
point.
"""

from __future__ import annotations

import itertools
import json
import sys
from pathlib import Path

from script_help import machine, said, script_parser

from hydromj.arm_spec import ArmSpec
from hydromj.environments.ground import GROUNDS
from hydromj.study.sweep import ARM_ROW, study_kind

ROOT = Path(__file__).resolve().parents[1]
SOILS = {
    "loose soil": GROUNDS["loose_soil"].stiffness_n_m(),
    "compacted soil": GROUNDS["compacted_soil"].stiffness_n_m(),
    "concrete slab": GROUNDS["concrete_slab"].stiffness_n_m(),
}
"""The ground's stiffness under the edge [N/m] (the docstring's reasoning)."""
DAMPING_N_S_M = 2e4
"""The ground's damping on every point [N·s/m] (the docstring's)."""
FORCE_GAINS = (0.1, 1.0, 10.0)
"""K_f of the z axis: the scene's 0.1, and ten and a hundred times it."""
DAMPINGS = (3e3, 1.1e4, 3e4)
"""B_d of the z axis [N·s/m]: the scene's 1.1e4 (critical at 300 kg, 1e5 N/m), and about a
third and three times it."""


def point(soil: str, force_gain: float, damping: float) -> dict:
    """The plant's and the rule's verdicts on one point, as a sweep's row has them
    (:func:`~hydromj.study.sweep.study_kind`; said on stderr)."""
    print(f"{soil}, K_f {force_gain:g}, B_d {damping:g} N·s/m", file=sys.stderr, flush=True)
    spec = ArmSpec.of_scene("boom_press").with_changes(
        {
            "surface.stiffness_n_m": str(SOILS[soil]),
            "surface.damping_n_s_m": str(DAMPING_N_S_M),
            "controller.task.force_gain": str(force_gain),
            "controller.task.damping_n_s_m": str(damping),
            "run.duration_s": "2.4",
        }
    )
    row = study_kind(ARM_ROW).row(spec)
    settles = row["oscillating"] is False and not row["diverged"]
    return {
        "soil": soil,
        "stiffness_n_m": SOILS[soil],
        "force_gain": force_gain,
        "damping_n_s_m": damping,
        "plant_settles": bool(settles),
        "pressing_force_n": row["pressing_force_n"],
        "pressing_ripple_n": row["pressing_ripple_n"],
        "error": row["error"],
        "rule": row["rule"],
        "rule_frequency_hz": row["rule_frequency_hz"],
        "rule_damping_ratio": row["rule_damping_ratio"],
        "agrees": bool((row["rule"] == "smooth") == settles),
    }


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("--json", type=Path, default=ROOT / "docs" / "boom_design.json")
    parser.add_argument("--small", action="store_true")
    args = parser.parse_args()
    grid = list(itertools.product(SOILS, FORCE_GAINS, DAMPINGS))
    if args.small:
        grid = [("compacted soil", 0.1, 1.1e4)]
    rows = said("rows", lambda: [point(*p) for p in grid])
    result = {
        "machine": machine(),
        "points": len(rows),
        "agreed": sum(r["agrees"] for r in rows),
        "plant_settled": sum(r["plant_settles"] for r in rows),
        "rule_smooth": sum(r["rule"] == "smooth" for r in rows),
        "rows": rows,
    }
    args.json.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    print(f"the rule agrees with the plant on {result['agreed']} of {len(rows)} points")
    for r in rows:
        if not r["agrees"]:
            print(f"  disagrees: {r['soil']}, K_f {r['force_gain']:g}, B_d {r['damping_n_s_m']:g}:")
            print(f"    plant settles {r['plant_settles']}, rule {r['rule']}")


if __name__ == "__main__":
    main()
