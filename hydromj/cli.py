"""Command line: ``hydromj run | scenes | params``. Parses, calls the API, reports errors
as one line with a non-zero exit code."""

from __future__ import annotations

import argparse
import math
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import mujoco

from hydromj.control import TRAJECTORIES, PDGains, PDServo
from hydromj.errors import HydromjError, ParameterError
from hydromj.params import describe, field_names, replace_checked

EXIT_ERROR = 2
EXIT_INTERRUPTED = 130


class Terminated(BaseException):
    """SIGTERM, raised like KeyboardInterrupt so the run flushes what it has."""


def _parse_sets(items: Sequence[str], groups: dict[str, Any]) -> dict[str, Any]:
    """Apply ``GROUP.NAME=VALUE`` (or a bare ``NAME`` unique among groups) to parameter sets."""
    changes: dict[str, dict[str, float]] = {g: {} for g in groups}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep:
            raise ParameterError(f"--set {item!r}: expected NAME=VALUE")
        try:
            value = float(text)
        except ValueError:
            raise ParameterError(f"--set {name}: {text!r} is not a number") from None
        group, dot, field = name.rpartition(".")
        if dot:
            if group not in groups:
                raise ParameterError(
                    f"--set {name}: unknown group {group!r}; known: {', '.join(groups)}"
                )
        else:
            owners = [g for g, obj in groups.items() if field in field_names(type(obj))]
            if len(owners) != 1:
                every = [f"{g}.{f}" for g, obj in groups.items() for f in field_names(type(obj))]
                what = "ambiguous" if owners else "unknown"
                raise ParameterError(f"--set {name}: {what} parameter; known: {', '.join(every)}")
            group = owners[0]
        changes[group][field] = value
    return {g: replace_checked(obj, changes[g]) for g, obj in groups.items()}


def _run(args: argparse.Namespace) -> int:
    from hydromj.logging import NpzSink, RerunSink
    from hydromj.sim import RunConfig, Simulation, load_scene

    scene = load_scene(args.scene)
    trajectory_cls = TRAJECTORIES[args.trajectory]
    groups = _parse_sets(
        args.set,
        {
            "hydraulics": scene.actuator.params,
            "controller": PDGains(),
            "trajectory": trajectory_cls(),
            "run": RunConfig() if args.duration is None else RunConfig(duration_s=args.duration),
        },
    )
    out = Path(args.out) if args.out else Path("runs") / f"{scene.name}.rrd"
    sinks: list[Any] = [RerunSink(out)]
    if args.traces:
        sinks.append(NpzSink(args.traces))
    controller = PDServo(groups["trajectory"], groups["controller"])
    sim = Simulation(scene, controller, groups["run"], groups["hydraulics"])
    written = ", ".join(str(s.path) for s in sinks)
    start = time.perf_counter()
    try:
        result = sim.run(sinks)
    except (HydromjError, KeyboardInterrupt, Terminated) as exc:
        exc.outputs = written  # type: ignore[attr-defined]  # for main's one-line report
        raise
    wall = time.perf_counter() - start
    r = result
    err = abs(r["theta_rad"] - r["theta_des_rad"])
    saturated = (abs(r["current_unsaturated_a"]) > groups["controller"].current_limit_a).mean()
    print(f"scene      {scene.name} ({scene.path.name}), {args.trajectory} trajectory, PD servo")
    print(f"simulated  {r['time_s'][-1] + 1 / groups['run'].control_rate_hz:.3f} s in {wall:.2f} s")
    print(
        f"angle      final {r['theta_rad'][-1]:.4f} rad, max |theta - theta_d| {err.max():.4f} rad"
    )
    print(
        f"current    max |i| {abs(r['current_a']).max():.3f} A, saturated {100 * saturated:.1f} %"
    )
    print(f"contact    peak |tau_e| {abs(r['contact_torque_nm']).max():.3f} N·m")
    print(f"written    {written}")
    return 0


def _scenes(args: argparse.Namespace) -> int:
    from hydromj.sim import builtin_scenes

    for info in builtin_scenes():
        print(f"{info.name:16s} {info.description}")
    return 0


def _params(args: argparse.Namespace) -> int:
    from hydromj.hydraulics.steady_state import no_load_flow_m3_s
    from hydromj.sim import load_scene
    from hydromj.sim.mechanics import link_mechanics

    scene = load_scene(args.scene)
    hp = scene.actuator.params
    mech = link_mechanics(scene)
    print(f"# {scene.name}: hydraulic actuator {scene.actuator.name!r}")
    for name, value, unit, source in describe(hp):
        print(f"{name:32s} {value:<12.6g} {unit:12s} {source}")
    print("# mechanics (from the compiled MJCF)")
    for name, value, unit, source in describe(mech):
        print(f"{name:32s} {value:<12.6g} {unit:12s} {source}")
    q = no_load_flow_m3_s(hp, hp.rated_current_a)
    print("# derived")
    derived = [
        ("stall_torque_nm", hp.stall_torque_nm, "N·m", "D_v (P_S - P_R)"),
        ("no_load_flow_at_rated_m3_s", q, "m^3/s", f"{q * 6e4:.2f} L/min"),
        ("no_load_speed_at_rated_rad_s", q / hp.displacement_m3_per_rad, "rad/s", "Q / D_v"),
        (
            "hydraulic_frequency_rad_s",
            hp.hydraulic_natural_frequency_rad_s(mech.link_inertia_kg_m2),
            "rad/s",
            "sqrt(4 beta D_v^2 / (V_t J)), rigid shaft",
        ),
        (
            "valve_bandwidth_hz",
            hp.valve_natural_frequency_rad_s / (2 * math.pi),
            "Hz",
            "tip natural frequency",
        ),
    ]
    for name, value, unit, source in derived:
        print(f"{name:32s} {value:<12.6g} {unit:12s} {source}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for tests and docs)."""
    from hydromj.sim.scene import DEFAULT_SCENE

    parser = argparse.ArgumentParser(prog="hydromj", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="simulate a scene, write an .rrd (and .npz)")
    run.add_argument("scene", nargs="?", default=DEFAULT_SCENE, help="built-in name or MJCF path")
    run.add_argument("--duration", type=float, help="simulated time [s] (default 3)")
    run.add_argument("--out", help="Rerun recording (default runs/SCENE.rrd)")
    run.add_argument("--traces", help="also write the traces to this .npz")
    run.add_argument("--trajectory", choices=sorted(TRAJECTORIES), default="cycloid")
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter: hydraulics.*, controller.*, trajectory.*, run.*",
    )
    run.set_defaults(func=_run)
    scenes = sub.add_parser("scenes", help="list the built-in scenes")
    scenes.set_defaults(func=_scenes)
    params = sub.add_parser("params", help="the parameter table of a scene, SI units")
    params.add_argument("scene", nargs="?", default=DEFAULT_SCENE)
    params.set_defaults(func=_params)
    return parser


def _kept(exc: BaseException) -> str:
    """``; N ticks kept in FILES`` for a run that stopped after writing, else nothing."""
    result = getattr(exc, "result", None)
    outputs = getattr(exc, "outputs", None)
    if result is None or outputs is None:
        return ""
    return f"; {len(result)} ticks kept in {outputs}"


def _terminate(signum: int, frame: Any) -> None:
    raise Terminated()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hydromj`` console script."""
    args = build_parser().parse_args(argv)
    previous = signal.signal(signal.SIGTERM, _terminate)
    # MuJoCo prints its warnings to stderr itself; the loop turns each into an error of its
    # own, so the command keeps to its one line.
    previous_warning = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda message: None)
    try:
        return args.func(args)
    except HydromjError as exc:
        print(f"hydromj: error: {exc}{_kept(exc)}", file=sys.stderr)
        return EXIT_ERROR
    except (KeyboardInterrupt, Terminated) as exc:
        print(f"hydromj: interrupted{_kept(exc)}", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)
        mujoco.set_mju_user_warning(previous_warning)


if __name__ == "__main__":
    sys.exit(main())
