"""Timings the README quotes outside the benchmark's table: the wheel's profiling timer and
SciPy's expm spin (the two speed fixes), the design rule's cost (one
verdict, `hydromj design`, the README's 64-point map and 100-run Monte Carlo, in process)
and the start-up of `hydromj run`. Every number into docs/timings.json (measured, so not
re-checked by tests).

    python scripts/timings.py [--json docs/timings.json] [--small]

``--small`` (the test's) times each once, on a 2 x 2 map and a Monte Carlo of 4 runs.
"""

from __future__ import annotations

import json
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from script_help import said, script_parser

from hydromj.design.full_loop import Contact
from hydromj.design.judge import judge
from hydromj.spec import RunSpec

REPEATS = 3
WALL = {"environment.angle_rad": 0.15, "environment.stiffness_nm_rad": 300.0}


def median_s(action, repeats: int = REPEATS) -> float:
    """The median wall time of ``action()`` [s]."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        action()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def rule(repeats: int = REPEATS) -> dict:
    spec = RunSpec(scene="torsional_wall").with_changes(WALL)
    judge(spec)  # the callbacks, the scene and the caches warm
    _, state, _ = judge(spec, kick=False)
    near = Contact(305.0, 0.15)
    design = ["hydromj", "design", "torsional_wall"]
    return {
        "verdict_linear_s": median_s(lambda: judge(spec, kick=False), repeats),
        "verdict_linear_from_neighbour_s": median_s(
            lambda: judge(spec, near, state, kick=False), repeats
        ),
        "verdict_s": median_s(lambda: judge(spec), repeats),
        "design_s": median_s(
            lambda: subprocess.run(design, capture_output=True, check=False), repeats
        ),
    }


def sweeps(side: int = 8, samples: int = 100) -> dict:
    """The README's (K_e, K_f) map (``side`` x ``side`` points) and Monte Carlo (``samples``
    runs), as commands, in process [s]."""
    grid = ["--set", "environment.angle_rad=0.15"]
    grid += ["--grid", f"environment.stiffness_nm_rad=100:1000:{side}log"]
    grid += ["--grid", f"impedance.torque_gain=5:50:{side}log"]
    vary = ["--samples", str(samples), "--seed", "1", "--pin-model"]
    for name in ("bulk_modulus_pa", "tip_gain_m_per_a", "leakage_m3_per_s_pa"):
        vary += ["--vary", f"hydraulics.{name}=±20%"]
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for key, extra in (
            (f"map_{side * side}_points_s", grid),
            (f"monte_carlo_{samples}_runs_s", vary),
        ):
            command = ["hydromj", "sweep", "torsional_wall", "--out", str(Path(tmp) / key)]
            start = time.perf_counter()
            subprocess.run(command + extra, capture_output=True, check=True)
            out[key] = time.perf_counter() - start
    out["monte_carlo_runs_per_s"] = samples / out[f"monte_carlo_{samples}_runs_s"]
    return out


def startup(repeats: int = REPEATS) -> dict:
    """`hydromj run` as a whole process against importing NumPy and MuJoCo alone, and what
    its biggest imports cost (``-X importtime``, cumulative)."""
    with tempfile.TemporaryDirectory() as tmp:
        run = ["hydromj", "run", "--duration", "0.1", "--out", str(Path(tmp) / "x.rrd")]
        process = median_s(lambda: subprocess.run(run, capture_output=True, check=True), repeats)
    bare = [sys.executable, "-c", "import numpy, mujoco"]
    imports = {}
    for module in ("rerun", "numba", "scipy.optimize", "scipy.linalg"):
        proc = subprocess.run(
            [sys.executable, "-X", "importtime", "-c", f"import {module}"],
            capture_output=True,
            text=True,
            check=True,
        )
        last = proc.stderr.strip().splitlines()[-1]
        imports[module] = int(re.split(r"\s*\|\s*", last)[1]) * 1e-6
    return {
        "run_process_s": process,
        "numpy_mujoco_process_s": median_s(lambda: subprocess.run(bare, check=True), repeats),
        "imports_s": imports,
    }


def _cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def filter_construction() -> dict:
    """One impedance filter built, its held transitions computed afresh (as every controller
    reset did) and from the cache: wall and CPU time [s], the CPU counted until 0.3 s after
    (SciPy's expm leaves OpenBLAS threads spinning)."""
    from hydromj.control import second_order

    out = {}
    for name, fresh in (("fresh", True), ("cached", False)):
        second_order.held_transitions(0.113, 79.1, 553.6, 1e-3)  # the cache warm
        if fresh:
            second_order._transitions.cache_clear()
        time.sleep(0.5)  # the threads of the last call quiet
        cpu, wall = _cpu_s(), time.perf_counter()
        second_order.SecondOrderFilter(0.113, 79.1, 553.6, 1e-3)
        wall = time.perf_counter() - wall
        time.sleep(0.3)
        out[name] = {"wall_s": wall, "cpu_s": _cpu_s() - cpu}
    return out


def profiling_timer(timer: int | None) -> dict:
    """µs per MuJoCo step of the wall scene with the wheel's C profiling timer (``timer``,
    read before the hub cleared it) and without."""
    import ctypes

    import mujoco

    from hydromj.bridge.hub import _library

    pointer = ctypes.c_void_p.in_dll(_library(), "mjcb_time")
    out = {}
    with RunSpec(scene="torsional_wall").build() as sim:
        m, d = sim.model, sim.data
        for name, value in (("with_timer", timer), ("cleared", None), ("with_timer", timer)):
            pointer.value = value
            mujoco.mj_step(m, d, 2000)
            start = time.perf_counter()
            mujoco.mj_step(m, d, 20000)
            out.setdefault(name, []).append((time.perf_counter() - start) / 20000 * 1e6)
    pointer.value = None
    return {name: statistics.median(values) for name, values in out.items()}


def main() -> None:
    parser = script_parser(__doc__)
    default = Path(__file__).resolve().parents[1] / "docs" / "timings.json"
    parser.add_argument("--json", default=str(default), help="where to write the numbers")
    parser.add_argument("--small", action="store_true", help="each once, small sweeps")
    args = parser.parse_args()
    repeats = 1 if args.small else REPEATS
    import ctypes

    from hydromj.bridge.hub import _library

    timer = ctypes.c_void_p.in_dll(_library(), "mjcb_time").value  # before the hub clears it
    report = {
        "profiling_timer_us_per_step": profiling_timer(timer),
        "filter_construction": filter_construction(),
        "rule": said("rule", lambda: rule(repeats)),
        "sweeps": said("sweeps", lambda: sweeps(2, 4) if args.small else sweeps()),
        "startup": said("startup", lambda: startup(repeats)),
    }
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
