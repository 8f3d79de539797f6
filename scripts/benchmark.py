"""Benchmark: wall time of the paper's contact experiment with and without logging.

    python scripts/benchmark.py [--duration S] [--repeats N] [--json FILE]

Variants are interleaved (A B C A B C ...) so drifts of the machine hit them alike; the
table shows the median of the repeats. Start-up (imports, scene compile) is timed apart.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

START = time.perf_counter()

import mujoco  # noqa: E402
import rerun  # noqa: E402

from hydromj import __version__  # noqa: E402
from hydromj.logging import NpzSink, RerunSink  # noqa: E402
from hydromj.paper.experiments import experiment  # noqa: E402
from hydromj.sim import RunConfig, Simulation, load_scene  # noqa: E402

IMPORT_S = time.perf_counter() - START


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def run_once(variant: str, duration_s: float, folder: Path) -> float:
    exp = experiment("contact_cycloid")
    scene = load_scene(exp.scene)
    sim = Simulation(scene, exp.controller(scene), RunConfig(duration_s=duration_s))
    sinks = []
    if variant in ("rerun", "rerun+npz"):
        sinks.append(RerunSink(folder / f"{variant}.rrd", model=scene.model))
    if variant == "rerun+npz":
        sinks.append(NpzSink(folder / f"{variant}.npz"))
    start = time.perf_counter()
    sim.run(sinks)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="simulated s per run")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", help="write the numbers here")
    args = parser.parse_args()
    start = time.perf_counter()
    load_scene("torsional_wall")
    compile_s = time.perf_counter() - start
    variants = ("no logging", "rerun", "rerun+npz")
    times: dict[str, list[float]] = {v: [] for v in variants}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeats):
            for variant in variants:
                times[variant].append(run_once(variant, args.duration, Path(tmp)))
    steps = args.duration / 1e-4
    base = statistics.median(times["no logging"])
    rows = []
    for variant in variants:
        wall = statistics.median(times[variant])
        rows.append(
            {
                "variant": variant,
                "wall_s": wall,
                "wall_s_per_sim_s": wall / args.duration,
                "real_time_factor": args.duration / wall,
                "us_per_mujoco_step": wall / steps * 1e6,
                "overhead_vs_no_logging": wall / base - 1,
                "repeats_s": times[variant],
            }
        )
    machine = {
        "cpu": cpu_name(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "rerun": rerun.__version__,
        "hydromj": __version__,
    }
    print(f"machine: {machine}")
    print(f"start-up: imports {IMPORT_S:.2f} s, scene compile {compile_s:.3f} s")
    print(
        f"contact experiment (impedance control, plain Python path), {args.duration:g} s "
        f"simulated, median of {args.repeats}"
    )
    header = ("variant", "wall s", "s/sim s", "RTF", "µs/step", "overhead")
    print(f"{header[0]:12s} " + " ".join(f"{h:>8s}" for h in header[1:]))
    for r in rows:
        print(
            f"{r['variant']:12s} {r['wall_s']:8.2f} {r['wall_s_per_sim_s']:8.2f} "
            f"{r['real_time_factor']:7.3f} {r['us_per_mujoco_step']:8.0f} "
            f"{100 * r['overhead_vs_no_logging']:8.1f} %"
        )
    if args.json:
        report = {
            "machine": machine,
            "startup_s": {"imports": IMPORT_S, "scene_compile": compile_s},
            "duration_s": args.duration,
            "repeats": args.repeats,
            "logging": rows,
        }
        Path(args.json).write_text(json.dumps(report, indent=2) + "\n")


if __name__ == "__main__":
    main()
