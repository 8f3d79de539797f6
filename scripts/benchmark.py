"""Benchmark: the bare MuJoCo floor, the plain and the compiled actuator paths, and SciPy's
stiff solvers (BDF, LSODA, Radau) on the same truth model, with and without logging; errors
against a tight reference; scaling with duration and with parallel processes.

    python scripts/benchmark.py [--duration S] [--repeats N] [--json FILE] [--plot PNG] [--small]

``--small`` (the test's) runs every part at a size that proves it runs, not what it costs:
short runs, one repeat, one scene, one step, small batches, no memory runs.

The workload is the paper's contact experiment (impedance control, cycloid into the wall)
with Coulomb friction off on every side, because MuJoCo's dry friction has no exact ODE twin
(the SciPy runs integrate ``hydromj.sim.reference.PlantODE``: the same hydraulic right-hand
side, the scene's mechanics and the wall's closed-form law). Every run restarts its solver
each 1 ms controller tick, the current held between ticks. Timed variants are interleaved and
the table shows medians of the repeats. Start-up (imports, compile, JIT) is timed apart.
MuJoCo runs at the scene's own step (the discrete integrator at 0.25 ms) unless a variant
says ``dt=1e-4``. Then: one run of the shipped contact spec with its ``.rrd`` against a
0.1 s run (the per-run fixed cost apart); every built-in scene's default run at its step and
at 0.5 and 1 ms against 1e-4 s; and ``hydromj.run_batch`` over 64 contact runs of 3 s on 1
and 2 threads. "python loop" and "compiled loop" run the same compiled hydraulic step; the
first ticks in Python, the second in compiled code (the default).
"""

from __future__ import annotations

import dataclasses
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from script_help import machine, script_parser

START = time.perf_counter()

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

import hydromj  # noqa: E402
from hydromj.control.open_loop import OpenLoop  # noqa: E402
from hydromj.logging import RerunSink  # noqa: E402
from hydromj.paper.experiments import SPECS_DIR, experiment  # noqa: E402
from hydromj.sim import Result, RunConfig, Simulation, load_scene, run_loop  # noqa: E402
from hydromj.sim.reference import PlantODE, ReferencePlant, frictionless  # noqa: E402
from hydromj.sim.scene import environment_numbers  # noqa: E402

IMPORT_S = time.perf_counter() - START
PERIOD_S = 1e-3
TIMESTEP_S = load_scene("torsional_wall").model.opt.timestep
FINE_STEP_S = 1e-4
BATCH_RUNS = 64
BATCH_RUN_S = 3.0
SOLVERS = ("BDF", "LSODA", "Radau")
RTOLS = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6)


@dataclasses.dataclass(frozen=True)
class Size:
    """How much each part of the benchmark runs."""

    run_s: float | None  # each scene's run [s] (None: the scene's default, 3 s)
    scenes: tuple[str, ...] | None  # the elbow scenes measured (None: every built-in one)
    steps_s: tuple[float, ...]  # MuJoCo steps [s] against 1e-4 s, besides the scene's own
    open_loop_s: float  # the open-loop sine against BDF [s]
    open_loop_steps_s: tuple[float, ...]  # its MuJoCo steps [s]
    mode_steps_s: tuple[float, ...]  # the contact mode's steps [s]
    batch_sizes: tuple[int, ...]  # runs per batch
    batch_run_s: float  # each batch run [s]
    pole_runs: int  # Python-loop runs of the swaying pole, and their length [s]
    pole_run_s: float
    scaling_s: tuple[float, ...]  # one run's durations [s]
    pool_job_s: float  # simulated seconds of each job in the process-pool measurement
    one_run_s: float | None  # the shipped contact spec's run [s] (None: its own, 3 s)
    startup_repeats: int  # whole-process start-ups timed


FULL = Size(
    run_s=None,
    scenes=None,
    steps_s=(5e-4, 1e-3),
    open_loop_s=1.0,
    open_loop_steps_s=(1e-3, 5e-4, 2.5e-4, 1.25e-4),
    mode_steps_s=(1e-3, 5e-4, 2.5e-4, FINE_STEP_S),
    batch_sizes=(8, 16, BATCH_RUNS),
    batch_run_s=BATCH_RUN_S,
    pole_runs=12,
    pole_run_s=2.0,
    scaling_s=(0.25, 0.5, 1.0, 2.0),
    pool_job_s=2.0,
    one_run_s=None,
    startup_repeats=3,
)
SMALL = Size(
    run_s=0.7,
    scenes=("brittle_roof",),  # its break times too
    steps_s=(1e-3,),
    open_loop_s=0.05,
    open_loop_steps_s=(1e-3,),
    mode_steps_s=(1e-3,),
    batch_sizes=(2,),
    batch_run_s=0.05,
    pole_runs=2,
    pole_run_s=0.05,
    scaling_s=(0.05,),
    pool_job_s=0.05,
    one_run_s=0.3,
    startup_repeats=1,
)


def frictionless_wall():
    """The contact scene with Coulomb friction off (compiled model edited, not the file)."""
    return frictionless(load_scene("torsional_wall"))


def floor_us_per_step(steps: int) -> float:
    """Bare MuJoCo: the same mechanics, wall, integrator and step, a plain motor, no
    callbacks."""
    scene = frictionless_wall()
    spec = mujoco.MjSpec.from_file(str(scene.path))
    valve = spec.actuators[0]
    valve.set_to_motor()
    valve.dyntype = mujoco.mjtDyn.mjDYN_NONE
    valve.actdim = -1
    model = spec.compile()
    model.dof_frictionloss[:] = 0.0
    data = mujoco.MjData(model)
    data.ctrl[0] = 0.3
    per_tick = round(PERIOD_S / TIMESTEP_S)
    start = time.perf_counter()
    for _ in range(steps // per_tick):  # one call per 1 ms tick, as the loop does
        mujoco.mj_step(model, data, per_tick)
    return (time.perf_counter() - start) / steps * 1e6


def native_us_per_step(steps: int) -> float:
    """The compiled path with no controller: MuJoCo steps with the hydraulic callbacks, the
    valve current held, one call per 1 ms tick (the per-step cost against the floor)."""
    exp = experiment("contact_cycloid")
    scene = frictionless_wall()
    with Simulation(scene, exp.controller(scene), RunConfig()) as sim:
        sim.data.ctrl[sim.actuator.actuator_id] = 0.3
        per_tick = round(PERIOD_S / TIMESTEP_S)
        start = time.perf_counter()
        for _ in range(steps // per_tick):
            mujoco.mj_step(sim.model, sim.data, per_tick)
        return (time.perf_counter() - start) / steps * 1e6


LOOPS = ("plain", "python loop", "compiled loop")
"""The MuJoCo variants: the plain hydraulic step (Python) on the Python loop; the compiled
step on the Python loop; the compiled step on the compiled loop (the default)."""


def mujoco_run(
    loop: str, duration_s: float, log: bool, folder: Path, timestep_s: float | None = None
) -> tuple[float, Result]:
    exp = experiment("contact_cycloid")
    scene = frictionless_wall()
    config = RunConfig(
        duration_s=duration_s,
        fast_path=loop != "plain",
        compiled_loop=loop == "compiled loop",
        timestep_s=timestep_s,
    )
    sim = Simulation(scene, exp.controller(scene), config)
    expected = "compiled" if loop == "compiled loop" else "python"
    assert sim.metadata()["loop"].startswith(expected), sim.metadata()["loop"]
    sinks = [RerunSink(folder / f"mujoco_{loop}.rrd", model=scene.model)] if log else []
    start = time.perf_counter()
    result = sim.run(sinks)
    return time.perf_counter() - start, result


def scipy_run(method: str, rtol: float, duration_s: float, log: bool, folder: Path):
    """The same experiment through solve_ivp, on the same loop and sinks: returns (wall s,
    θ at the ticks, Result with the right-hand-side calls per tick in its metadata)."""
    exp = experiment("contact_cycloid")
    scene = frictionless_wall()
    env = environment_numbers(scene)
    ode = PlantODE(scene, wall=(env["stiffness_nm_rad"], env["angle_rad"]))
    atol = ode.atol(rtol * 1e-3)

    def solve(f, span, x, args):
        return solve_ivp(f, span, x, method=method, args=args, rtol=rtol, atol=atol)

    plant = ReferencePlant(ode, solve, PERIOD_S, scene.name)
    sinks = [RerunSink(folder / f"{method}.rrd")] if log else []
    start = time.perf_counter()
    result = run_loop(plant, exp.controller(scene), round(duration_s / PERIOD_S), sinks)
    wall = time.perf_counter() - start
    result.metadata["nfev_per_tick"] = np.array(plant.evaluations)
    return wall, result["theta_rad"], result


_PEAK_RSS = (
    "import resource, sys\n"
    "from hydromj.cli import main\n"
    "code = main(sys.argv[1:])\n"
    "print('peak_rss_kib', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    "sys.exit(code)\n"
)


def peak_rss(duration_s: float, folder: Path) -> dict:
    """Peak resident memory of ``hydromj run --duration S --traces`` (with its .rrd), in a
    process of its own: memory must not grow with the run's length."""
    argv = ["run", "--duration", f"{duration_s:g}", "--out", str(folder / "memory.rrd")]
    argv += ["--traces", str(folder / "memory.npz")]
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", _PEAK_RSS, *argv], capture_output=True, text=True, check=True
    )
    wall = time.perf_counter() - start
    kib = int(proc.stdout.split("peak_rss_kib")[1].split()[0])
    sizes = {p.suffix: p.stat().st_size for p in folder.glob("memory.*")}
    return {
        "duration_s": duration_s,
        "peak_rss_mib": kib / 1024,
        "wall_s": wall,
        "npz_mib": sizes.get(".npz", 0) / 2**20,
        "rrd_mib": sizes.get(".rrd", 0) / 2**20,
    }


def process_startup(repeats: int = 3) -> dict:
    """``hydromj run --duration 0.1`` (with its ``.rrd``) as a whole process, against
    ``python -c "import numpy, mujoco"``: medians [s]."""
    with tempfile.TemporaryDirectory() as tmp:
        run = [sys.executable, "-m", "hydromj.cli", "run", "--duration", "0.1"]
        run += ["--out", str(Path(tmp) / "startup.rrd")]
        bare = [sys.executable, "-c", "import numpy, mujoco"]
        out = {}
        for name, command in (("run_s", run), ("numpy_mujoco_s", bare)):
            samples = []
            for _ in range(repeats):
                start = time.perf_counter()
                subprocess.run(command, capture_output=True, check=True)
                samples.append(time.perf_counter() - start)
            out[name] = statistics.median(samples)
    return out


def _pool_job(duration_s: float) -> float:
    """One compiled-loop contact run of ``duration_s`` in a worker: its wall time [s]."""
    with tempfile.TemporaryDirectory() as tmp:
        return mujoco_run("compiled loop", duration_s, False, Path(tmp))[0]


def _warm_worker() -> None:
    """Every worker loads the compiled code before the clock starts (a map of warm-up jobs
    may hand them all to one worker)."""
    _pool_job(0.01)


def one_run(spec: hydromj.RunSpec | None = None) -> dict:
    """The shipped contact spec (or ``spec``) with its ``.rrd``, against a 0.1 s run of it
    (medians of 3): the per-run fixed cost (scene, recording set-up, reset) apart."""
    spec = spec or hydromj.RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")

    def timed(duration_s: float) -> float:
        samples = []
        for _ in range(3):
            with tempfile.TemporaryDirectory() as tmp:
                start = time.perf_counter()
                run = spec.with_changes({"run.duration_s": duration_s})
                with run.build() as sim:
                    sim.run([RerunSink(Path(tmp) / "run.rrd", model=sim.scene.model)])
                samples.append(time.perf_counter() - start)
        return statistics.median(samples)

    full, fixed = timed(spec.run.duration_s), timed(0.1)
    marginal = (spec.run.duration_s - 0.1) / (full - fixed)
    return {
        "duration_s": spec.run.duration_s,
        "wall_s": full,
        "fixed_wall_s": fixed,
        "real_time_factor": spec.run.duration_s / full,
        "marginal_real_time_factor": marginal,
    }


SETTLED_S = 0.1
"""The closing span [s] whose mean contact torque is a run's settled torque."""


def elbow_scenes(size: Size) -> list[str]:
    """The built-in scenes of one elbow (the circuit scenes' arm and boom are measured by
    ``scripts/circuit_check.py``), or ``size.scenes``."""
    from hydromj.model.catalog import builtin_scenes

    return list(size.scenes or (s.name for s in builtin_scenes("elbow")))


def scene_spec(name: str, size: Size) -> hydromj.RunSpec:
    """Built-in scene ``name``'s default run, ``size.run_s`` long where that is set."""
    spec = hydromj.RunSpec(scene=name)
    return spec if size.run_s is None else spec.with_changes({"run.duration_s": size.run_s})


def accuracy_by_scene(size: Size) -> list[dict]:
    """Every built-in scene's default 3 s run at its own step (and coarser ones) against
    the same spec at 1e-4 s: max |Δθ| and the settled contact torque's relative change,
    with each run's wall time (compiled loop, no sinks); and the reference against a run at
    half its step, with its speed at the end (a run still moving has nothing to settle to)."""
    rows = []
    for name in elbow_scenes(size):
        spec = scene_spec(name, size)
        fine = spec.with_changes({"run.timestep_s": FINE_STEP_S})
        with fine.build() as sim:
            reference = sim.run()
        finer = spec.with_changes({"run.timestep_s": FINE_STEP_S / 2})
        with finer.build() as sim:
            half = sim.run()  # is the reference itself converged?
        half_change = float(np.max(np.abs(half["theta_rad"] - reference["theta_rad"])))
        settled = round(SETTLED_S * 1000)
        torque_ref = float(np.mean(reference["contact_torque_nm"][-settled:]))
        # A run still moving at its end (a limit cycle) has no settled value to converge to.
        final_speed = float(np.max(np.abs(reference["omega_rad_s"][-2 * settled :])))
        for step in (None, *size.steps_s):
            run = spec if step is None else spec.with_changes({"run.timestep_s": step})
            with run.build() as sim:
                start = time.perf_counter()
                try:
                    result = sim.run()
                except hydromj.HydromjError as exc:
                    rows.append(
                        {
                            "scene": name,
                            "timestep_s": run.run.timestep_s,
                            "completed": False,
                            "error": str(exc),
                        }
                    )
                    continue
                wall = time.perf_counter() - start
                loop = sim.metadata()["loop"]
            torque = float(np.mean(result["contact_torque_nm"][-settled:]))
            breaks = {}
            if "environment_broken" in result:  # when a breaking environment broke
                for key, run_result in (("break_s", result), ("reference_break_s", reference)):
                    broken = np.flatnonzero(run_result["environment_broken"] > 0.5)
                    breaks[key] = float(run_result["time_s"][broken[0]]) if broken.size else None
            rows.append(
                {
                    "scene": name,
                    "timestep_s": run.run.timestep_s,
                    "loop": loop,
                    "completed": result.completed,
                    "max_angle_change_rad": float(
                        np.max(np.abs(result["theta_rad"] - reference["theta_rad"]))
                    ),
                    "settled_torque_nm": torque,
                    "settled_torque_reference_nm": torque_ref,
                    "reference_final_speed_rad_s": final_speed,
                    "reference_half_step_change_rad": half_change,
                    "settled_torque_change": abs(torque - torque_ref) / abs(torque_ref)
                    if abs(torque_ref) > 1e-3
                    else None,
                    "wall_s": wall,
                    "real_time_factor": run.run.duration_s / wall,
                    **breaks,
                }
            )
    return rows


def substep_accuracy(size: Size) -> list[dict]:
    """The wall's default 3 s run at 0.5 and 1 ms steps, its hydraulics in sub-steps of
    0.5 ms (the default) and of 0.25 ms, against the same spec at 1e-4 s: the sub-step's own
    share of the error, and its cost."""
    spec = scene_spec("torsional_wall", size)
    with spec.with_changes({"run.timestep_s": FINE_STEP_S}).build() as sim:
        reference = sim.run()
    rows = []
    for step in size.steps_s:
        for substep in (5e-4, 2.5e-4):
            run = spec.with_changes({"run.timestep_s": step, "run.max_substep_s": substep})
            with run.build() as sim:
                start = time.perf_counter()
                result = sim.run()
                wall = time.perf_counter() - start
            rows.append(
                {
                    "timestep_s": step,
                    "max_substep_s": substep,
                    **_compare(result, reference),
                    "real_time_factor": run.run.duration_s / wall,
                }
            )
    return rows


def _compare(run: Result, reference: Result) -> dict:
    """Max |Δθ| [rad] and the settled contact torque's relative change (None off contact)."""
    settled = round(SETTLED_S * 1000)
    torque = float(np.mean(run["contact_torque_nm"][-settled:]))
    torque_ref = float(np.mean(reference["contact_torque_nm"][-settled:]))
    return {
        "max_angle_change_rad": float(np.max(np.abs(run["theta_rad"] - reference["theta_rad"]))),
        "settled_torque_change": abs(torque - torque_ref) / abs(torque_ref)
        if abs(torque_ref) > 1e-3
        else None,
    }


def sine_current() -> OpenLoop:
    """Open loop: ``0.3 sin(2π t)`` A at the controller's ticks."""
    return OpenLoop(lambda t: 0.3 * math.sin(2 * math.pi * t))


def _other_elbow(scene_name: str, folder: Path, model: str) -> Path:
    """Built-in scene ``scene_name``'s environment written around the shipped model
    ``model`` (``elbow_rigid``, ``elbow_tendon``) in ``folder``."""
    from hydromj.cli import model_file
    from hydromj.environments.builder import write_scene

    environment = load_scene(scene_name).environment
    path = folder / f"{scene_name}_{model}.xml"
    return write_scene(environment, path, model=model_file(model))


ELBOWS = (("folded", None), ("tendon", "elbow_tendon"), ("rigid", "elbow_rigid"))
"""The three elbows: the shipped one (rotor and shaft in the actuator's block), the rotor a
MuJoCo body with the shaft a tendon, and the shaft rigid."""


def open_loop_against_bdf(folder: Path, size: Size) -> list[dict]:
    """Free space, friction off, the open-loop 0.3 A sine for 1 s: each elbow (:data:`ELBOWS`)
    at 1, 0.5, 0.25 and 0.125 ms against SciPy BDF (rtol 1e-9) on the same equations: max
    angle [rad] and chamber pressure [Pa] errors (the step's splitting, measured alone)."""
    duration_s = size.open_loop_s
    rows = []
    for model, shipped in ELBOWS:
        name = "free_space" if shipped is None else str(_other_elbow("free_space", folder, shipped))
        scene = frictionless(load_scene(name))
        ode = PlantODE(scene)
        atol = ode.atol(1e-9)

        def solve(f, span, x, args, ode=ode, atol=atol):
            return solve_ivp(f, span, x, method="BDF", args=args, rtol=1e-9, atol=atol)

        plant = ReferencePlant(ode, solve, PERIOD_S, scene.name)
        reference = run_loop(plant, sine_current(), round(duration_s / PERIOD_S))
        for step in size.open_loop_steps_s:
            config = RunConfig(duration_s=duration_s, timestep_s=step, max_substep_s=step)
            with Simulation(scene, sine_current(), config) as sim:
                result = sim.run()
            pressure = max(
                float(np.max(np.abs(result[k] - reference[k]))) for k in ("p1_pa", "p2_pa")
            )
            rows.append(
                {
                    "model": model,
                    "timestep_s": step,
                    "max_angle_error_rad": float(
                        np.max(np.abs(result["theta_rad"] - reference["theta_rad"]))
                    ),
                    "max_pressure_error_pa": pressure,
                }
            )
    return rows


MODE_POINT = {
    "controller.variant": "robust",
    "environment.stiffness_nm_rad": 400.0,
    "environment.angle_rad": 0.15,
    "impedance.torque_gain": 100.0,
}
"""A contact near the stability boundary (tests/test_robust.py: the plant rings there)."""


def contact_mode_by_step(folder: Path, size: Size) -> list[dict]:
    """The contact spec at :data:`MODE_POINT`, its loop linearised as it runs in MuJoCo
    (``full_loop_verdict``, no kick) at 1, 0.5, 0.25 and 0.1 ms, for each elbow: the least
    damped mode's frequency and damping ratio, and stability. What the step does to a fast
    contact mode's damping, beside what it does to a trajectory."""
    from hydromj.design.judge import full_loop_verdict

    contact = hydromj.RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
    described = {k: v for k, v in contact.to_dict().items() if k != "run"}
    rows = []
    for model, shipped in ELBOWS:
        scene = (
            "torsional_wall"
            if shipped is None
            else str(_other_elbow("torsional_wall", folder, shipped))
        )
        spec = hydromj.RunSpec.from_dict({**described, "scene": scene}).with_changes(MODE_POINT)
        for step in size.mode_steps_s:
            verdict = full_loop_verdict(spec.with_changes({"run.timestep_s": step}), kick=False)
            rows.append(
                {
                    "model": model,
                    "timestep_s": step,
                    "stable": verdict.stable,
                    "frequency_hz": verdict.frequency_hz,
                    "damping_ratio": verdict.damping_ratio,
                    "rotor_frequency_hz": verdict.rotor_frequency_hz,
                    "rotor_damping_ratio": verdict.rotor_damping_ratio,
                }
            )
    return rows


def other_elbows(folder: Path, size: Size) -> list[dict]:
    """The tendon and the rigid elbow around every built-in scene's environment, default 3 s
    runs at each one's own step (0.25 and 1 ms): against itself at 1e-4 s (``step``), and
    at 1e-4 s against the shipped folded elbow at 1e-4 s (``model``: the tendon is the same
    physics, the rigid shaft is not), with each run's real-time factor."""

    def result(scene_name: str, step: float | None):
        spec = scene_spec(scene_name, size)
        if step is not None:
            spec = spec.with_changes({"run.timestep_s": step})
        with spec.build() as sim:
            start = time.perf_counter()
            out = sim.run()
            return out, time.perf_counter() - start, sim.metadata()["loop"], spec

    rows = []
    for name in elbow_scenes(size):
        folded = result(name, FINE_STEP_S)[0]
        for model, shipped in ELBOWS[1:]:
            other = str(_other_elbow(name, folder, shipped))
            fast, wall, loop, spec = result(other, None)
            fine = result(other, FINE_STEP_S)[0]
            rows.append(
                {
                    "scene": name,
                    "model": model,
                    "timestep_s": spec.run.timestep_s,
                    "loop": loop,
                    "real_time_factor": spec.run.duration_s / wall,
                    "step": _compare(fast, fine),
                    "model_change": _compare(fine, folded),
                }
            )
    return rows


def batch_throughput(size: Size) -> tuple[list[dict], float, list[dict]]:
    """``hydromj.run_batch`` over 8, 16 and :data:`BATCH_RUNS` contact runs (impedance gains
    varied) of :data:`BATCH_RUN_S`, on 1 and 2 threads; the per-run fixed cost [s] (a
    batch of runs of ten ticks on one thread); and 12 runs of 2 s of the swaying pole, whose
    driver keeps the Python loop, on 1 and 2 threads."""
    base = hydromj.RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
    run_s = size.batch_run_s
    specs = [
        base.with_changes({"run.duration_s": run_s, "impedance.torque_gain": 5.0 + k % 8})
        for k in range(max(size.batch_sizes))
    ]
    rows = []
    short = [s.with_changes({"run.duration_s": 0.01}) for s in specs]
    hydromj.run_batch(short[:2], threads=1)
    start = time.perf_counter()
    hydromj.run_batch(short, threads=1, keep_traces=False)
    fixed = (time.perf_counter() - start) / len(short)
    print(f"batch     per-run fixed cost (runs of 10 ticks, one thread): {fixed * 1e3:.1f} ms")
    pole = hydromj.RunSpec(scene="swaying_pole").with_changes({"run.duration_s": size.pole_run_s})
    poles = [
        pole.with_changes({"impedance.torque_gain": 5.0 + k % 8}) for k in range(size.pole_runs)
    ]
    python_loop = []
    for threads in (1, 2):  # runs on the Python loop (the pole's driver) hold the GIL
        start = time.perf_counter()
        hydromj.run_batch(poles, threads=threads, keep_traces=False)
        wall = time.perf_counter() - start
        python_loop.append(
            {
                "threads": threads,
                "runs": len(poles),
                "run_s": size.pole_run_s,
                "scene": "swaying_pole",
                "wall_s": wall,
                "sim_s_per_wall_s": len(poles) * size.pole_run_s / wall,
            }
        )
    for threads in (1, 2):
        for runs in size.batch_sizes:
            start = time.perf_counter()
            results = hydromj.run_batch(specs[:runs], threads=threads, keep_traces=False)
            wall = time.perf_counter() - start
            rows.append(
                {
                    "threads": threads,
                    "runs": runs,
                    "run_s": run_s,
                    "failed": sum(not r.completed for r in results),
                    "wall_s": wall,
                    "sim_s_per_wall_s": runs * run_s / wall,
                }
            )
    return rows, fixed, python_loop


def plot(report: dict, path: Path) -> None:
    """Wall time against simulated duration (one run) and against batch size (threads)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    scaling = report["scaling_duration"]
    left.plot([s["duration_s"] for s in scaling], [s["wall_s"] for s in scaling], "o-")
    one = report["one_run"]
    left.plot([0.1, one["duration_s"]], [one["fixed_wall_s"], one["wall_s"]], "s--")
    left.legend(["compiled loop, no logging", "shipped spec with .rrd"])
    left.set(xlabel="simulated duration [s]", ylabel="wall time [s]", title="one run")
    for threads in (1, 2):
        rows = [b for b in report["batch"] if b["threads"] == threads]
        right.plot(
            [b["runs"] for b in rows],
            [b["wall_s"] for b in rows],
            "o-",
            label=f"run_batch, {threads} thread(s)",
        )
    right.set(xlabel="runs of 3 s in the batch", ylabel="wall time [s]", title="many runs")
    right.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument(
        "--duration", type=float, default=0.6, help="simulated s (contact at 0.415)"
    )
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", help="write every number here")
    parser.add_argument("--plot", help="write the cost-against-duration/batch figure here")
    parser.add_argument(
        "--memory",
        default="6,600",
        help="durations [s] of the peak-memory runs, comma-separated ('' to skip)",
    )
    parser.add_argument(
        "--only-memory", action="store_true", help="measure only the peak memory, then stop"
    )
    parser.add_argument(
        "--small", action="store_true", help="every part at a size that proves it runs"
    )
    args = parser.parse_args()
    size = SMALL if args.small else FULL
    if args.small:
        args.duration, args.repeats, args.memory = 0.05, 1, ""
    duration = args.duration
    steps = round(duration / TIMESTEP_S)
    report: dict = {
        "machine": machine(),
        "duration_s": duration,
        "repeats": args.repeats,
    }
    memory = []
    with tempfile.TemporaryDirectory() as tmp:
        for text in filter(None, args.memory.split(",")):
            memory.append(peak_rss(float(text), Path(tmp)))
            m = memory[-1]
            print(
                f"memory    {m['duration_s']:g} s run with --traces: peak RSS "
                f"{m['peak_rss_mib']:.0f} MiB (npz {m['npz_mib']:.1f} MiB, rrd "
                f"{m['rrd_mib']:.1f} MiB, {m['wall_s']:.1f} s)",
                flush=True,
            )
    report["memory"] = memory
    if args.only_memory:
        if args.json:
            Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
        return
    start = time.perf_counter()
    frictionless_wall()
    compile_s = time.perf_counter() - start
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:  # numba compiles (or loads) at the first call
        mujoco_run("compiled loop", 0.001, False, Path(tmp))
    jit_s = time.perf_counter() - start
    report["startup_s"] = {"imports": IMPORT_S, "scene_compile": compile_s, "jit_or_cache": jit_s}
    report["startup_process_s"] = process_startup(size.startup_repeats)
    print(f"machine   {', '.join(f'{k} {v}' for k, v in report['machine'].items())}")
    print(
        f"start-up  imports {IMPORT_S:.2f} s, scene {compile_s:.3f} s, "
        f"first compiled run (JIT or its disk cache) {jit_s:.2f} s; `hydromj run --duration "
        f"0.1` {report['startup_process_s']['run_s']:.2f} s as a process, `import numpy, "
        f"mujoco` {report['startup_process_s']['numpy_mujoco_s']:.2f} s"
    )

    # Tight reference: Radau at rtol 1e-10.
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        start = time.perf_counter()
        _, reference, _ = scipy_run("Radau", 1e-10, duration, False, folder)
        print(f"reference Radau rtol 1e-10: {time.perf_counter() - start:.1f} s")

        def error(theta: np.ndarray) -> float:
            return float(np.max(np.abs(theta - reference)))

        # Accuracy of each path, and for each SciPy solver the loosest rtol that matches the
        # fast path's accuracy.
        _, fast_result = mujoco_run("compiled loop", duration, False, folder)
        target = error(fast_result["theta_rad"])
        chosen: dict[str, tuple[float, float]] = {}
        for method in SOLVERS:
            for rtol in RTOLS:
                _, theta, _ = scipy_run(method, rtol, duration, False, folder)
                if error(theta) <= target:
                    chosen[method] = (rtol, error(theta))
                    break
            else:
                chosen[method] = (RTOLS[-1], error(theta))
        effort = {}
        for method, (rtol, _) in chosen.items():
            _, _, res = scipy_run(method, rtol, duration, False, folder)
            nfev = res.metadata["nfev_per_tick"]
            touching = res["contact_torque_nm"] < 0
            first = int(np.argmax(touching)) if touching.any() else None
            effort[method] = {
                "rtol": rtol,
                "nfev_per_tick_free": float(nfev[~touching].mean()),
                "nfev_per_tick_contact": None if first is None else float(nfev[touching].mean()),
                "nfev_at_impact": None
                if first is None
                else int(nfev[max(first - 1, 0) : first + 1].max()),
            }
        report["scipy_effort"] = effort
        print(
            "effort    SciPy right-hand-side calls per 1 ms tick, free / in contact / at impact: "
            + ", ".join(
                f"{m} {e['nfev_per_tick_free']:.0f} / "
                + (
                    "no contact"
                    if e["nfev_at_impact"] is None
                    else f"{e['nfev_per_tick_contact']:.0f} / {e['nfev_at_impact']}"
                )
                for m, e in effort.items()
            )
        )
        print(
            f"accuracy  fast path max |θ − θ_ref| {target:.2e} rad; SciPy rtol chosen: "
            + ", ".join(f"{m} {r:g} ({e:.1e} rad)" for m, (r, e) in chosen.items())
        )

        variants = {"floor": None, "native step": None}
        for log in (False, True):
            suffix = " + rerun" if log else ""
            for loop in LOOPS:
                variants[f"{loop}{suffix}"] = (loop, log)
            variants[f"compiled loop dt=1e-4{suffix}"] = ("fine", log)
            for method in SOLVERS:
                variants[f"{method}{suffix}"] = (method, log)
        times: dict[str, list[float]] = {name: [] for name in variants}
        errors: dict[str, float] = {}
        for _ in range(args.repeats):
            for name, spec in variants.items():
                if spec is None:
                    per_step = floor_us_per_step if name == "floor" else native_us_per_step
                    times[name].append(per_step(steps) * steps * 1e-6)
                    continue
                kind, log = spec
                if kind in (*LOOPS, "fine"):
                    step = FINE_STEP_S if kind == "fine" else None
                    loop = "compiled loop" if kind == "fine" else kind
                    wall, result = mujoco_run(loop, duration, log, folder, step)
                    errors[name] = error(result["theta_rad"])
                else:
                    rtol = chosen[kind][0]
                    wall, theta, _ = scipy_run(kind, rtol, duration, log, folder)
                    errors[name] = error(theta)
                times[name].append(wall)

    floor_wall = statistics.median(times["floor"])
    rows = []
    for name, samples in times.items():
        wall = statistics.median(samples)
        variant_steps = round(duration / FINE_STEP_S) if "dt=1e-4" in name else steps
        rows.append(
            {
                "variant": name,
                "wall_s": wall,
                "us_per_step": wall / variant_steps * 1e6,
                "wall_s_per_sim_s": wall / duration,
                "real_time_factor": duration / wall,
                "ratio_to_floor": wall / floor_wall,
                "max_angle_error_rad": errors.get(name, 0.0),
                "rtol": chosen[name.split(" ")[0]][0] if name.split(" ")[0] in chosen else None,
                "samples_s": samples,
            }
        )
    report["variants"] = rows
    report["accuracy"] = {
        "reference": "Radau rtol 1e-10 on PlantODE",
        "fast_path_max_angle_error_rad": target,
        "scipy_rtol_chosen": {
            m: {"rtol": r, "max_angle_error_rad": e} for m, (r, e) in chosen.items()
        },
    }
    print(
        f"contact experiment, {duration:g} s simulated (dt = {TIMESTEP_S:g} s), median of "
        f"{args.repeats} (×floor: wall time against the floor's at the default step)"
    )
    header = ("variant", "µs/step", "s/sim s", "RTF", "×floor", "err [rad]")
    print(f"{header[0]:16s} " + " ".join(f"{h:>10s}" for h in header[1:]))
    for r in rows:
        print(
            f"{r['variant']:16s} {r['us_per_step']:10.2f} {r['wall_s_per_sim_s']:10.4f} "
            f"{r['real_time_factor']:10.2f} {r['ratio_to_floor']:10.1f} "
            f"{r['max_angle_error_rad']:10.1e}"
        )

    # Scaling: duration (compiled loop), and parallel processes.
    scaling = []
    with tempfile.TemporaryDirectory() as tmp:
        for sim_s in size.scaling_s:
            wall = statistics.median(
                mujoco_run("compiled loop", sim_s, False, Path(tmp))[0] for _ in range(3)
            )
            scaling.append({"duration_s": sim_s, "wall_s": wall, "wall_s_per_sim_s": wall / sim_s})
    report["scaling_duration"] = scaling
    print("duration  " + ", ".join(f"{s['duration_s']:g} s: {s['wall_s']:.3f} s" for s in scaling))
    pool = []
    jobs = 4
    for workers in (1, 2):
        with ProcessPoolExecutor(workers, initializer=_warm_worker) as executor:
            list(executor.map(_pool_job, [0.01] * workers))  # all workers started
            start = time.perf_counter()
            list(executor.map(_pool_job, [size.pool_job_s] * jobs))
            wall = time.perf_counter() - start
        pool.append(
            {
                "workers": workers,
                "jobs": jobs,
                "wall_s": wall,
                "job_sim_s": size.pool_job_s,
                "sim_s_per_wall_s": jobs * size.pool_job_s / wall,
            }
        )
    report["scaling_processes"] = pool
    print(
        "processes "
        + ", ".join(
            f"{p['workers']} worker(s): {p['jobs']} runs in {p['wall_s']:.2f} s "
            f"({p['sim_s_per_wall_s']:.2f} sim s per s)"
            for p in pool
        )
    )
    contact = hydromj.RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
    if size.one_run_s is not None:
        contact = contact.with_changes({"run.duration_s": size.one_run_s})
    report["one_run"] = one_run(contact)
    report["one_run_1ms"] = one_run(contact.with_changes({"run.timestep_s": 1e-3}))
    for key in ("one_run", "one_run_1ms"):
        o = report[key]
        print(
            f"one run   the shipped contact spec ({key}), {o['duration_s']:g} s with its .rrd: "
            f"{o['wall_s']:.3f} s; a 0.1 s run {o['fixed_wall_s']:.3f} s; "
            f"{o['marginal_real_time_factor']:.1f} × real time beyond the fixed cost"
        )
    report["accuracy_by_scene"] = accuracy_by_scene(size)
    for a in report["accuracy_by_scene"]:
        if not a["completed"]:
            print(f"accuracy  {a['scene']} at {a['timestep_s']:g} s: {a['error']}")
            continue
        change = a["settled_torque_change"]
        print(
            f"accuracy  {a['scene']:15s} dt {a['timestep_s']:g} s: max |Δθ| "
            f"{a['max_angle_change_rad']:.2e} rad, settled torque "
            + ("—" if change is None else f"{100 * change:.2f} %")
            + f" off the 1e-4 s run, {a['real_time_factor']:.0f} × real time ({a['loop']})"
        )
    report["substeps"] = substep_accuracy(size)
    for r in report["substeps"]:
        print(
            f"sub-steps the wall at {r['timestep_s']:g} s in sub-steps of {r['max_substep_s']:g} s:"
            f" {r['max_angle_change_rad']:.3e} rad, {r['real_time_factor']:.0f} × real time"
        )
    with tempfile.TemporaryDirectory() as tmp:
        report["other_elbows"] = other_elbows(Path(tmp), size)
        report["open_loop_bdf"] = open_loop_against_bdf(Path(tmp), size)
        report["contact_mode"] = contact_mode_by_step(Path(tmp), size)
    for r in report["contact_mode"]:
        print(
            f"mode      {r['model']:7s} at {r['timestep_s']:g} s: {r['frequency_hz']:.1f} Hz, "
            f"damping ratio {r['damping_ratio']:+.3f} ({'stable' if r['stable'] else 'unstable'})"
        )
    for r in report["open_loop_bdf"]:
        print(
            f"open loop {r['model']:8s} elbow at {r['timestep_s']:g} s against BDF: "
            f"{r['max_angle_error_rad']:.2e} rad, {r['max_pressure_error_pa'] / 1e3:.1f} kPa"
        )
    for r in report["other_elbows"]:
        print(
            f"{r['model']:9s} {r['scene']:15s} at {r['timestep_s']:g} s: "
            f"{r['real_time_factor']:.0f} × real time ({r['loop']}); against itself at 1e-4 s "
            f"{r['step']['max_angle_change_rad']:.1e} rad, at 1e-4 s against the folded elbow "
            f"{r['model_change']['max_angle_change_rad']:.1e} rad"
        )
    report["batch"], report["batch_fixed_cost_s"], report["batch_python_loop"] = batch_throughput(
        size
    )
    print(
        "batch     "
        + ", ".join(
            f"{b['threads']} thread(s): {b['runs']} runs of {b['run_s']:g} s in "
            f"{b['wall_s']:.1f} s ({b['sim_s_per_wall_s']:.1f} sim s per s)"
            for b in report["batch"]
            if b["runs"] == max(size.batch_sizes)
        )
    )
    if args.plot:
        plot(report, Path(args.plot))
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=2) + "\n")


if __name__ == "__main__":
    main()
