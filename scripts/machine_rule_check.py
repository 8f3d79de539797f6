"""The machine's design rule on the elbow's held-out points: what the elbow's own rule
(eq. 18 and its full loop, kicked) would become if ``hydromj design`` judged the elbow as
the one machine's code judges a circuit (its tick linearised where the run holds still, no
kick). Each point of ``design_check.py`` runs through the elbow read as a one-branch circuit
under the same controller; the machine's verdict is set against the plant's and the elbow
rule's, both from ``docs/design_check.json`` (the plants are the same runs: the elbow's and
the circuit's traces agree to 1e-9 of the swing). Every number into
docs/machine_rule_check.json.

    python scripts/machine_rule_check.py [--json docs/machine_rule_check.json] [--small]

``--small`` (the test's) checks the first point only.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from design_check import specs
from script_help import said, script_parser

from hydromj.design.machine_kick import contact_verdict
from hydromj.design.machine_loop import machine_loop_verdict
from hydromj.errors import HydromjError
from hydromj.sim.circuit_scene import load_circuit_scene
from hydromj.sim.machine_control import JointImpedance
from hydromj.sim.machine_run import MachineRun
from hydromj.sim.scene import rebuilt_text
from hydromj.study.validation import agrees

ROOT = Path(__file__).resolve().parents[1]


def machine_verdict(spec, folder: Path) -> dict:
    """The machine's rule on one held-out point: the elbow's scene (its environment rebuilt
    from the point's numbers) read as a circuit, the paper's controller as the elbow's own
    run sets it, judged where the run holds still."""
    with spec.build() as sim:
        controller = sim.controller
        duration_s = sim.config.duration_s
        scene = sim.scene
    path = scene.path
    if spec.environment is not None:  # the point's environment, written as the elbow's is
        path = folder / f"{scene.name}.xml"
        path.write_text(rebuilt_text(spec.environment, scene.name, scene.path), encoding="utf-8")
    vane = JointImpedance.like(controller)

    def fresh() -> MachineRun:
        return MachineRun(
            load_circuit_scene(path), duration_s=duration_s, impedance={"valve": vane}
        )

    def linear_only():
        with fresh() as run:
            return machine_loop_verdict(run)

    found = {}
    for key, judge in (
        ("linear", linear_only),
        ("machine", lambda: contact_verdict(fresh)),
        ("machine_at_state", lambda: contact_verdict(fresh, at_state=True)),
    ):
        try:
            verdict = judge()
        except HydromjError as exc:
            found |= {key: "infeasible", f"{key}_reason": str(exc)}
            continue
        found |= {
            key: verdict.state,
            f"{key}_reason": "",
            f"{key}_frequency_hz": verdict.frequency_hz,
            f"{key}_damping_ratio": verdict.damping_ratio,
        }
    return found


def check(labels=None) -> list[dict]:
    """Every held-out point's three verdicts (those of ``labels``, or all), in order."""
    stored = json.loads((ROOT / "docs" / "design_check.json").read_text(encoding="utf-8"))
    plant = {row["point"]: row for row in stored["rows"]}
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for label, spec in specs(labels).items():
            elbow = plant[label]
            found = machine_verdict(spec, Path(folder))
            rows.append(
                {
                    "point": label,
                    "plant": elbow["plant"],
                    "elbow_rule": elbow["full_loop"],
                    "elbow_frequency_hz": elbow["full_loop_frequency_hz"],
                    "elbow_damping_ratio": elbow["full_loop_damping_ratio"],
                    **found,
                    "elbow_agrees": agrees(elbow["full_loop"], elbow["plant"]),
                    "linear_agrees": agrees(found["linear"], elbow["plant"]),
                    "machine_agrees": agrees(found["machine"], elbow["plant"]),
                    "machine_at_state_agrees": agrees(found["machine_at_state"], elbow["plant"]),
                }
            )
    return rows


def main() -> None:
    parser = script_parser(__doc__)
    default = ROOT / "docs" / "machine_rule_check.json"
    parser.add_argument("--json", default=str(default), help="where to write the numbers")
    parser.add_argument("--small", action="store_true", help="the first point only")
    args = parser.parse_args()
    labels = (next(iter(specs())),) if args.small else None
    rows = said("the held-out points", lambda: check(labels))
    for row in rows:
        print(
            f"{row['point']:44s} plant {row['plant']:11s} elbow's rule {row['elbow_rule']:11s}"
            f" linear {row['linear']:11s} machine's {row['machine']:11s}"
            f"{'' if row['machine_agrees'] else '(wrong)':8s} at the state "
            f"{row['machine_at_state']:11s}{'' if row['machine_at_state_agrees'] else '(wrong)'}"
        )

    def shifts(key: str) -> list[float]:
        """The verdict's least damped mode's ζ less the elbow rule's, where both damp it."""
        both = [r for r in rows if f"{key}_damping_ratio" in r and r["elbow_damping_ratio"] > 0]
        return [r[f"{key}_damping_ratio"] - r["elbow_damping_ratio"] for r in both]

    def frequency_shift(key: str) -> float | None:
        """The largest relative difference of the verdict's contact mode from the elbow's."""
        both = [r for r in rows if f"{key}_frequency_hz" in r and r["elbow_frequency_hz"] > 0]
        changes = [abs(r[f"{key}_frequency_hz"] / r["elbow_frequency_hz"] - 1) for r in both]
        return max(changes) if changes else None

    def wrong(key: str, elbow_rule: str) -> int:
        """The points the verdict gets wrong where the elbow's rule says ``elbow_rule``."""
        return sum(not r[f"{key}_agrees"] and r["elbow_rule"] == elbow_rule for r in rows)

    lagged, at_state = shifts("linear"), shifts("machine_at_state")
    report = {
        "points": len(rows),
        "elbow_agreed": sum(r["elbow_agrees"] for r in rows),
        # the linear loop alone, read as the run reads (a MuJoCo step behind the state)
        "linear_agreed": sum(r["linear_agrees"] for r in rows),
        "linear_wrong_quiet": wrong("linear", "quiet"),
        "linear_wrong_smooth": wrong("linear", "smooth"),
        "linear_wrong_infeasible": wrong("linear", "infeasible"),
        # its least damped mode's ζ less the elbow rule's, where both damp it
        "lowest_shift_in_damping_ratio": min(lagged) if lagged else None,
        "highest_shift_in_damping_ratio": max(lagged) if lagged else None,
        "largest_drop_in_damping_ratio": -min(lagged) if lagged else None,
        "largest_frequency_shift": frequency_shift("linear"),
        # the machine's rule: its currents checked, its contact kicked
        "machine_agreed": sum(r["machine_agrees"] for r in rows),
        # the same, the readings taken at the state as the elbow's rule takes them
        "at_state_agreed": sum(r["machine_at_state_agrees"] for r in rows),
        "at_state_largest_shift_in_damping_ratio": max(abs(v) for v in at_state)
        if at_state
        else None,
        "at_state_largest_frequency_shift": frequency_shift("machine_at_state"),
        "rows": rows,
    }
    print(f"the machine's rule agrees with the plant on {report['machine_agreed']} of {len(rows)}")
    Path(args.json).write_text(json.dumps(report, indent=2, allow_nan=True) + "\n")


if __name__ == "__main__":
    main()
