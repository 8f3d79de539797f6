"""Benchmark: ``hydromj.run_batch`` over many runs of each machine (the elbow, the boom, the
arm) on 1 and 2 threads, interleaved; every run's traces hashed, and the hashes compared
between the thread counts (the same bits, or the script fails).

    python scripts/machine_batch.py [--runs N] [--run-s S] [--repeats N] [--json FILE] [--small]

The runs of one machine differ by a gain (the elbow's torque gain K_f, the boom's position
gain, the arm's task force gain K_f), so no two are the same run. A batch's wall time is the
median over the repeats; "x real time" is the simulated time of all its runs over that wall
time. Every machine ticks in a compiled loop that frees the GIL, the arm's with its
controller (its inverse dynamics and kinematics MuJoCo's C functions called from the loop).
Start-up (imports, numba's compile or cache load) happens before the timing.
``--small`` (the test's) runs 4 runs of 0.05 s once: it proves the script runs, not what a
batch costs.
"""

from __future__ import annotations

import hashlib
import json
import statistics
import sys
import time
from pathlib import Path

import numba
from script_help import machine, said, script_parser

import hydromj
from hydromj.bridge.mujoco_c import mj_step

ROOT = Path(__file__).resolve().parents[1]
MACHINES = {
    "elbow": ("torsional_wall", "impedance.torque_gain", 20.0, 80.0),
    "boom": ("boom_ground", "servo.position_gain_a_per_m", 0.10, 0.20),
    "arm": ("arm_wall_press", "controller.task.force_gain", 0.5, 1.5),
}
"""Each machine's scene, the gain its runs vary and that gain's range."""


def machine_specs(name: str, runs: int, run_s: float) -> list:
    """``runs`` run descriptions of one machine, ``run_s`` long, the gain spread evenly."""
    scene, key, low, high = MACHINES[name]
    gains = [low + (high - low) * k / max(runs - 1, 1) for k in range(runs)]
    if name == "elbow":
        base = hydromj.RunSpec(scene=scene).with_changes({"run.duration_s": run_s})
        return [base.with_changes({key: g}) for g in gains]
    cls = hydromj.ArmSpec if name == "arm" else hydromj.MachineSpec
    base = cls(scene).with_changes({"run.duration_s": repr(run_s)})
    return [base.with_changes({key: repr(g)}) for g in gains]


def traces_hash(spec, result) -> str:
    """A hash of every trace of a run, its error and its length: the run's bits."""
    digest = hashlib.sha256(f"{result.error}|{result.ticks}".encode())
    for name in sorted(result.traces):
        digest.update(name.encode() + result.traces[name].tobytes())
    return digest.hexdigest()


def measure(
    runs: int, run_s: float, repeats: int, machines: tuple[str, ...] = tuple(MACHINES)
) -> list[dict]:
    """Each machine's batch (every one of :data:`MACHINES` unless ``machines`` names some)
    on 1 and 2 threads, interleaved over ``repeats``."""
    specs = {name: machine_specs(name, runs, run_s) for name in machines}
    for batch in specs.values():  # compile or load every path first, untimed
        hydromj.run_batch(batch[:1], threads=1)
    walls: dict[tuple[str, int], list[float]] = {}
    hashes: dict[tuple[str, int], list[str]] = {}
    for _ in range(repeats):
        for name, batch in specs.items():
            for threads in (1, 2):
                start = time.perf_counter()
                found = hydromj.run_batch(batch, threads=threads, each=traces_hash)
                walls.setdefault((name, threads), []).append(time.perf_counter() - start)
                hashes.setdefault((name, threads), found)
                if found != hashes[(name, threads)]:
                    raise SystemExit(f"{name}: a repeat on {threads} thread(s) gave other bits")
    rows = []
    for name, batch in specs.items():
        one, two = (statistics.median(walls[(name, t)]) for t in (1, 2))
        identical = hashes[(name, 1)] == hashes[(name, 2)]
        if not identical:
            raise SystemExit(f"{name}: 2 threads gave other bits than 1")
        rows.append(
            {
                "machine": name,
                "scene": MACHINES[name][0],
                "runs": len(batch),
                "run_s": run_s,
                "compiled": bool(batch[0].ticks_compiled()),
                "wall_1_thread_s": one,
                "wall_2_threads_s": two,
                "speedup_2_threads": one / two,
                "real_time_1_thread": len(batch) * run_s / one,
                "real_time_2_threads": len(batch) * run_s / two,
                "bit_identical": identical,
                **plant_step_bound(batch[0], 200 if run_s < 0.1 else 4000),
            }
        )
    return rows


def _steps(model_address: int, data_address: int, steps: int) -> None:
    """``steps`` of MuJoCo's C ``mj_step``, called as the compiled loops call it (no Python
    binding's cost per step)."""
    for _ in range(steps):
        mj_step(model_address, data_address)


def plant_step_bound(spec, steps: int) -> dict:
    """What MuJoCo's step of the machine costs alone (the hydraulics integrated inside it by
    the native callbacks, no controller, no rows, the valves at null), from the run's start
    state, called from compiled code as the loops call it, and the real-time factor that
    bounds a tick loop at the scene's timestep: the median of three consecutive timings of
    ``steps`` steps."""
    with spec.build() as run:
        return run_step_bound(run, steps)


def run_step_bound(run, steps: int) -> dict:
    """:func:`plant_step_bound` of a run already built (its plant stepped from where it is)."""
    stepper = numba.njit(_steps)
    m, d = run.plant.model, run.plant.data
    stepper(m._address, d._address, 1)  # compiled before the clock starts
    times = []
    for _ in range(3):
        start = time.perf_counter()
        stepper(m._address, d._address, steps)
        times.append((time.perf_counter() - start) / steps)
    step_s = statistics.median(times)
    return {
        "timestep_s": m.opt.timestep,
        "plant_step_us": step_s * 1e6,
        "plant_step_bound_real_time": m.opt.timestep / step_s,
    }


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("--runs", type=int, default=64)
    parser.add_argument("--run-s", type=float, default=0.5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", type=Path, default=ROOT / "docs" / "machine_batch.json")
    parser.add_argument("--small", action="store_true")
    args = parser.parse_args()
    runs, run_s, repeats = (4, 0.05, 1) if args.small else (args.runs, args.run_s, args.repeats)
    rows = said("batches", lambda: measure(runs, run_s, repeats))
    report = {"machine": machine(), "repeats": repeats, "batches": rows}
    args.json.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    for row in rows:
        print(
            f"{row['machine']:6s} {row['runs']} runs of {row['run_s']:g} s: "
            f"{row['wall_1_thread_s']:.2f} s on 1 thread, {row['wall_2_threads_s']:.2f} s on 2 "
            f"({row['speedup_2_threads']:.2f} x; {row['real_time_1_thread']:.1f} x real time "
            f"on 1; MuJoCo's step alone bounds it at {row['plant_step_bound_real_time']:.0f} x), "
            f"bit-identical: {row['bit_identical']}",
            file=sys.stderr,
        )


if __name__ == "__main__":
    main()
