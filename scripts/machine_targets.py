"""Benchmark: every shipped machine's run with its recording against the one-machine speed
targets, in one interleaved run on this machine.

    python scripts/machine_targets.py [--repeats N] [--json FILE] [--small]

Each shipped arm scene and boom scene runs its own description (its default duration) with
its ``.rrd`` written, as ``hydromj run`` writes it; the elbow's default scene runs through
its own code and through the one machine's (the elbow read as a one-branch circuit, the same
controller). One round runs every scene once at its duration and once at twice it, the
rounds repeat, and each scene keeps its best round of each: "x real time" is the simulated
time over the wall time of ``run`` (the build before the clock), and "beyond the fixed cost"
the longer run's extra simulated time over its extra wall time (the recording's opening and
closing are a fixed cost of tens of milliseconds, a large share of a short run). Beside
each, the bound MuJoCo's step sets alone (:func:`machine_batch.run_step_bound`: the plant's
step from the run's start, no controller, no rows). The arm's batch (64 runs of 0.5 s on 1
and 2 threads, the same bits on both) is :mod:`machine_batch`'s, measured here again.
``--small`` (the test's) runs one arm scene, one boom scene and the elbow for 0.05 s, once,
and a batch of 4 runs: it proves the script runs, not what a run costs.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

from machine_batch import measure, run_step_bound
from script_help import machine, said, script_parser

import hydromj
from hydromj.logging import RerunSink
from hydromj.model.catalog import builtin_scenes

ROOT = Path(__file__).resolve().parents[1]
ELBOW_SCENE = "torsional_wall"
TARGETS = {"arm": 30.0, "boom": 60.0}
"""The one-machine issue's targets [x real time] for every arm and boom scene's run with
its recording; the elbow's is its own code's speed (no slower)."""
ARM_BATCH_TARGET = 1.8
"""``run_batch`` of 64 arm runs from 1 to 2 threads [x], the same bits."""


def machine_scenes(small: bool) -> list[tuple[str, str]]:
    """``(machine, scene)`` of every shipped arm and boom scene, by name (``arm_*``: three
    folded vanes on a pump; ``boom_*``: three cylinders on a pump); ``small``: one of each."""
    found = [
        (s.name.split("_", 1)[0], s.name)
        for s in builtin_scenes("circuit")
        if s.name.startswith(("arm_", "boom_"))
    ]
    if small:
        return [next(f for f in found if f[0] == kind) for kind in ("arm", "boom")]
    return found


def _elbow_as_circuit(duration_s: float | None):
    """The elbow's default run through the one machine's code: the same scene read as a
    circuit, the paper's controller on its vane as the elbow's own run sets it."""
    from hydromj.sim.circuit_scene import load_circuit_scene
    from hydromj.sim.machine_control import JointImpedance
    from hydromj.sim.machine_run import MachineRun

    spec = hydromj.RunSpec(scene=ELBOW_SCENE)
    if duration_s is not None:
        spec = spec.with_changes({"run.duration_s": duration_s})
    with spec.build() as sim:
        c = sim.controller
        duration = sim.config.duration_s
    vane = JointImpedance.like(c)
    return MachineRun(
        load_circuit_scene(ELBOW_SCENE), duration_s=duration, impedance={"valve": vane}
    )


def _build(kind: str, scene: str, duration_s: float | None):
    """A built run of one entry (``duration_s``: None, the scene's own)."""
    if kind == "elbow (one machine)":
        return _elbow_as_circuit(duration_s)
    changes = {} if duration_s is None else {"run.duration_s": repr(duration_s)}
    return hydromj.describe(scene, changes).build()


def timed_run(kind: str, scene: str, duration_s: float | None, folder: Path) -> dict:
    """One run with its recording: its simulated time [s], the wall time of ``run`` [s]
    and the loop that ran it."""
    with _build(kind, scene, duration_s) as run:
        sink = RerunSink(
            folder / f"{scene}.rrd",
            model=run.model,
            plots=run.recording_views,
            markers=run.markers(),
        )
        start = time.perf_counter()
        result = run.run([sink], keep_traces=False)
        wall = time.perf_counter() - start
    period = result.metadata.get("control_period_s") or 1.0 / run.config.control_rate_hz
    return {"simulated_s": result.ticks * period, "wall_s": wall, "loop": result.metadata["loop"]}


def step_bound(kind: str, scene: str, steps: int) -> dict:
    """The entry's plant step alone, from its run's start (:func:`machine_batch.
    run_step_bound`)."""
    with _build(kind, scene, None) as run:
        return run_step_bound(run, steps)


def measure_runs(entries: list[tuple[str, str]], duration_s: float | None, repeats: int) -> list:
    """Every entry's run at its duration and at twice it, interleaved over ``repeats``
    rounds, each entry's best round of each kept: the whole run's speed, and the speed
    beyond the fixed cost (the recording's opening and closing, the first tick's set-up):
    the second run's extra simulated time over its extra wall time."""
    best: dict[tuple[str, str, int], dict] = {}
    with tempfile.TemporaryDirectory() as folder:
        for kind, scene in entries:  # compile or load every path first, untimed
            timed_run(kind, scene, 0.01, Path(folder))
        lengths = {
            (kind, scene): timed_run(kind, scene, duration_s, Path(folder))["simulated_s"]
            for kind, scene in entries
        }
        for _ in range(repeats):
            for kind, scene in entries:
                for times in (1, 2):
                    found = timed_run(kind, scene, times * lengths[(kind, scene)], Path(folder))
                    kept = best.get((kind, scene, times))
                    if kept is None or found["wall_s"] < kept["wall_s"]:
                        best[(kind, scene, times)] = found
    rows = []
    for kind, scene in entries:
        one, two = best[(kind, scene, 1)], best[(kind, scene, 2)]
        extra_wall = two["wall_s"] - one["wall_s"]
        rows.append(
            {
                "machine": kind,
                "scene": scene,
                **one,
                "real_time": one["simulated_s"] / one["wall_s"],
                "marginal_real_time": (two["simulated_s"] - one["simulated_s"]) / extra_wall
                if extra_wall > 0
                else None,
                "target_real_time": TARGETS.get(kind),
                **step_bound(kind, scene, 200 if duration_s else 4000),
            }
        )
    return rows


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path, default=ROOT / "docs" / "machine_targets.json")
    parser.add_argument("--small", action="store_true")
    args = parser.parse_args()
    small = args.small
    entries = [
        ("elbow", ELBOW_SCENE),
        ("elbow (one machine)", ELBOW_SCENE),
        *machine_scenes(small),
    ]
    duration, repeats = (0.05, 1) if small else (None, args.repeats)
    runs = said("runs", lambda: measure_runs(entries, duration, repeats))
    runs_count, run_s, batch_repeats = (4, 0.05, 1) if small else (64, 0.5, args.repeats)
    batch = said("arm_batch", lambda: measure(runs_count, run_s, batch_repeats, ("arm",))[0])
    report = {
        "machine": machine(),
        "repeats": repeats,
        "runs": runs,
        "arm_batch": {**batch, "target_speedup_2_threads": ARM_BATCH_TARGET},
    }
    args.json.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    for row in runs:
        print(
            f"{row['machine']:20s} {row['scene']:16s} {row['real_time']:6.1f} x real time, "
            f"{row['marginal_real_time'] or float('nan'):6.1f} x beyond the fixed cost "
            f"({row['loop']}; its step alone bounds it at "
            f"{row['plant_step_bound_real_time']:.0f} x)",
            file=sys.stderr,
        )


if __name__ == "__main__":
    main()
