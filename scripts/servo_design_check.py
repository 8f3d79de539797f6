"""The design rule on a circuit's position servos against the plant: the boom's verdict
(``hydromj design``, :func:`hydromj.design.machine_loop.machine_loop_verdict`) at five
servo settings in free space and on the ground, beside what the plant does when run; and
the linearisation's prediction of a small kick.

    python scripts/servo_design_check.py [--json FILE] [--small]

Each point's verdict is taken where its run holds still (3 s, every waypoint behind it);
the plant then runs 6 s and the table gives each point's largest peak-to-peak cylinder
swing over its last second. The kick: the boom joint's rate kicked by 1e-3 and 1e-4 rad/s
at the held state in free space, the nonlinear tick map against the Jacobian's powers over
300 ticks (the largest disagreement over the largest predicted deviation, each state scaled
by its difference step). ``--small`` (the test's) judges the first point only, and kicks
over 20 ticks.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from script_help import machine, said, script_parser

from hydromj.design.machine_loop import MachineLoop, linearised, machine_loop_verdict
from hydromj.errors import InfeasibleError
from hydromj.machine_spec import MachineSpec

ROOT = Path(__file__).resolve().parents[1]
POINTS = [
    ("boom_free_space", {}),
    ("boom_ground", {}),
    ("boom_free_space", {"servo.velocity_gain_a_s_per_m": "0.005"}),
    ("boom_free_space", {"servo.position_gain_a_per_m": "0.6"}),
    ("boom_ground", {"servo.position_gain_a_per_m": "0.6"}),
    ("boom_free_space", {"servo.position_gain_a_per_m": "2"}),
]
"""The points judged: the shipped servos, a velocity gain the position gain's source says
limit-cycled, a position gain four times the shipped one, and one the rule finds no held
state for."""
CYLINDERS = ("boom", "stick", "tool")
RUN_S = 6.0
"""How long the plant runs for its swing [s]."""


def point(scene: str, changes: dict[str, str]) -> dict:
    """The verdict at one point, and the plant's largest swing over its last second [m]."""
    row: dict = {"scene": scene, "changes": changes}
    with MachineSpec(scene).with_changes(changes).build() as run:
        try:
            verdict = machine_loop_verdict(run)
            row |= {
                "state": verdict.state,
                "spectral_radius": verdict.spectral_radius,
                "frequency_hz": verdict.frequency_hz,
                "damping_ratio": verdict.damping_ratio,
            }
        except InfeasibleError as exc:
            row |= {"state": "infeasible", "reason": str(exc)}
    result = (
        MachineSpec(scene).with_changes({**changes, "run.duration_s": repr(RUN_S)}).build().run()
    )
    last = round(1.0 / (result["time_s"][1] - result["time_s"][0]))
    swings = [float(np.ptp(result[f"position/{c}/actual_m"][-last:])) for c in CYLINDERS]
    row["plant_swing_m"] = max(swings)
    return row


def kick_errors(kick_rad_s: float, ticks: int) -> float:
    """The largest disagreement of the nonlinear tick map with the linear prediction over
    ``ticks`` after a kick of the boom joint's rate (relative to the predicted deviation)."""
    with MachineSpec("boom_free_space").build() as run:
        linear = linearised(run, 3.0, "the boom's loop")
        loop = MachineLoop(run)
        scale = loop.steps().copy()
        scale[scale == 0] = np.inf
        kick = np.zeros_like(linear.state)
        kick[run.plant.model.nq] = kick_rad_s
        x, predicted, worst = linear.state + kick, kick.copy(), 0.0
        for _ in range(ticks):
            x = loop.tick(x, linear.time_s, linear.warmstart)
            predicted = linear.jacobian @ predicted
            measured, expected = (x - linear.state) / scale, predicted / scale
            worst = max(worst, float(np.abs(measured - expected).max() / np.abs(expected).max()))
    return worst


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("--json", type=Path, default=ROOT / "docs" / "servo_design.json")
    parser.add_argument("--small", action="store_true")
    args = parser.parse_args()
    points = POINTS[:1] if args.small else POINTS
    ticks = 20 if args.small else 300
    rows = said("points", lambda: [point(scene, changes) for scene, changes in points])
    kicks = said("kicks", lambda: {f"{k:g}": kick_errors(k, ticks) for k in (1e-3, 1e-4)})
    report = {
        "machine": machine(),
        "run_s": RUN_S,
        "points": rows,
        "kick_ticks": ticks,
        "kick_error": kicks,
    }
    args.json.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
