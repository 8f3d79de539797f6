"""Command line: ``hydromj run | scenes | params | design | reproduce``. Parses, calls the
API, reports errors as one line with a non-zero exit code."""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import mujoco

from hydromj.control import (
    TRAJECTORIES,
    FeedbackGains,
    ImpedanceController,
    ImpedanceParams,
    PDGains,
    PDServo,
    ReducedModel,
)
from hydromj.errors import HydromjError, ParameterError
from hydromj.params import HydraulicParams, describe, field_names, replace_checked
from hydromj.units import LB_IN_NM

EXIT_ERROR = 2
EXIT_INTERRUPTED = 130


class Terminated(BaseException):
    """SIGTERM, raised like KeyboardInterrupt so the run flushes what it has."""


def _split_sets(items: Sequence[str], groups: dict[str, type]) -> dict[str, dict[str, float]]:
    """``GROUP.NAME=VALUE`` (or a bare ``NAME`` unique among the groups) sorted by group."""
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
            owners = [g for g, cls in groups.items() if field in field_names(cls)]
            if len(owners) != 1:
                every = [f"{g}.{f}" for g, cls in groups.items() for f in field_names(cls)]
                what = "ambiguous" if owners else "unknown"
                raise ParameterError(f"--set {name}: {what} parameter; known: {', '.join(every)}")
            group = owners[0]
        changes[group][field] = value
    return changes


def _run(args: argparse.Namespace) -> int:
    from hydromj.logging import NpzSink, RerunSink
    from hydromj.sim import RunConfig, Simulation, load_scene
    from hydromj.sim.mechanics import nominal_reduced_model

    scene = load_scene(args.scene)
    trajectory_cls = TRAJECTORIES[args.trajectory]
    changes = _split_sets(
        args.set,
        {
            "hydraulics": HydraulicParams,
            "impedance": ImpedanceParams,
            "feedback": FeedbackGains,
            "model": ReducedModel,
            "pd": PDGains,
            "trajectory": trajectory_cls,
            "run": RunConfig,
        },
    )
    hydraulics = replace_checked(scene.actuator.params, changes["hydraulics"])
    run_config = RunConfig() if args.duration is None else RunConfig(duration_s=args.duration)
    run_config = replace_checked(run_config, changes["run"])
    if args.plain:
        run_config = dataclasses.replace(run_config, fast_path=False)
    trajectory = replace_checked(trajectory_cls(), changes["trajectory"])
    if args.controller == "impedance":
        # The controller's model is the nominal plant (after --set hydraulics.*), then model.*.
        model = replace_checked(nominal_reduced_model(scene, hydraulics), changes["model"])
        gains = replace_checked(FeedbackGains(), changes["feedback"])
        controller: Any = ImpedanceController(
            trajectory, model, replace_checked(ImpedanceParams(), changes["impedance"]), gains
        )
        limit, reference, label = gains.current_limit_a, "theta_imp_rad", "impedance control"
    else:
        pd = replace_checked(PDGains(), changes["pd"])
        controller = PDServo(trajectory, pd)
        limit, reference, label = pd.current_limit_a, "theta_des_rad", "PD servo"
    out = Path(args.out) if args.out else Path("runs") / f"{scene.name}.rrd"
    sinks: list[Any] = [RerunSink(out, model=scene.model, spawn=args.spawn, connect=args.connect)]
    if args.traces:
        sinks.append(NpzSink(args.traces))
    sim = Simulation(scene, controller, run_config, hydraulics)
    written = ", ".join(str(s.path) for s in sinks)
    start = time.perf_counter()
    try:
        result = sim.run(sinks)
    except (HydromjError, KeyboardInterrupt, Terminated) as exc:
        exc.outputs = written  # type: ignore[attr-defined]  # for main's one-line report
        raise
    wall = time.perf_counter() - start
    r = result
    err = abs(r["theta_rad"] - r[reference])
    saturated = (abs(r["current_unsaturated_a"]) > limit).mean()
    symbol = "theta_I" if reference == "theta_imp_rad" else "theta_d"
    path = "plain-Python" if args.plain else "compiled"
    print(
        f"scene      {scene.name} ({scene.path.name}), {args.trajectory} trajectory, {label}, "
        f"{path} hydraulics"
    )
    print(f"simulated  {r['time_s'][-1] + 1 / run_config.control_rate_hz:.3f} s in {wall:.2f} s")
    print(
        f"angle      final {r['theta_rad'][-1]:.4f} rad, max |theta - {symbol}| {err.max():.4f} rad"
    )
    print(
        f"current    max |i| {abs(r['current_a']).max():.3f} A, saturated {100 * saturated:.1f} %"
    )
    print(f"contact    peak |tau_e| {abs(r['contact_torque_nm']).max():.3f} N·m")
    print(f"written    {written}")
    return 0


def _float_list(text: str) -> list[float]:
    return [float(x) for x in text.split(",")]


def _design(args: argparse.Namespace) -> int:
    from hydromj.control.design import contact_damping_ratio, design_contact

    scale = LB_IN_NM if args.lb_in else 1.0
    # ImpedanceParams and design_contact check every value (finite, in range) themselves.
    params = ImpedanceParams(
        inertia_kg_m2=args.inertia * scale,
        damping_nm_s_rad=args.damping * scale,
        stiffness_nm_rad=args.stiffness * scale,
        torque_rate_gain_s=args.torque_rate_gain,
        torque_gain=args.torque_gain,
    )
    k_lo = args.env_stiffness * scale
    k_hi = scale * (
        args.env_stiffness if args.env_stiffness_max is None else args.env_stiffness_max
    )
    design = design_contact(params, k_lo, k_hi)
    unit = " (lb-in units converted)" if args.lb_in else ""
    print(
        f"impedance  M_d {params.inertia_kg_m2:.6g} kg·m^2, B_d {params.damping_nm_s_rad:.6g} "
        f"N·m·s/rad, K_d {params.stiffness_nm_rad:.6g} N·m/rad, B_f {params.torque_rate_gain_s:g} "
        f"s, K_f {params.torque_gain:g}{unit}"
    )
    print(
        f"contact    K_e in [{k_lo:.6g}, {k_hi:.6g}] N·m/rad: "
        f"damping ratio {contact_damping_ratio(params, k_lo):.3f} .. "
        f"{contact_damping_ratio(params, k_hi):.3f}"
    )
    verdict = "non-oscillatory (eq. 18 holds)" if design.non_oscillatory else "OSCILLATORY"
    print(
        f"verdict    {verdict} over the whole range; worst at K_e = "
        f"{design.worst_stiffness_nm_rad:.6g} N·m/rad (damping ratio "
        f"{design.worst_damping_ratio:.3f})"
    )
    print(
        f"minimum    B_d >= {design.min_damping_nm_s_rad:.6g} N·m·s/rad"
        + (f" = {design.min_damping_nm_s_rad / LB_IN_NM:.6g} lb-in·s/rad" if args.lb_in else "")
    )
    return 0 if design.non_oscillatory else 1


def _reproduce(args: argparse.Namespace) -> int:
    from hydromj.paper import reproduce

    out = Path(args.out)
    report = reproduce(out, progress=print)
    print(
        f"written    {out}/: .rrd and .npz per experiment, {len(report['figures'])} figures, "
        "results.md, results.json"
    )
    if report.get("figures_skipped"):
        print(f"note       figures skipped: {report['figures_skipped']}")
    return 0


def _scenes(args: argparse.Namespace) -> int:
    from hydromj.sim import builtin_scenes

    for info in builtin_scenes():
        print(f"{info.name:16s} {info.description}")
    return 0


def _params(args: argparse.Namespace) -> int:
    from hydromj.hydraulics.steady_state import no_load_flow_m3_s
    from hydromj.sim import load_scene
    from hydromj.sim.mechanics import link_mechanics, nominal_reduced_model

    scene = load_scene(args.scene)
    hp = scene.actuator.params
    mech = link_mechanics(scene)
    print(f"# {scene.name}: hydraulic actuator {scene.actuator.name!r}")
    for name, value, unit, source in describe(hp):
        print(f"{name:32s} {value:<12.6g} {unit:12s} {source}")
    print("# mechanics (from the compiled MJCF)")
    for name, value, unit, source in describe(mech):
        print(f"{name:32s} {value:<12.6g} {unit:12s} {source}")
    print("# the impedance controller's nominal reduced model (eqs. 9-10; --set model.*)")
    for name, value, unit, source in describe(nominal_reduced_model(scene)):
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
    from hydromj.logging.rerun_sink import DEFAULT_VIEWER_URL
    from hydromj.sim.scene import DEFAULT_SCENE

    parser = argparse.ArgumentParser(prog="hydromj", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="simulate a scene, write an .rrd (and .npz)")
    run.add_argument("scene", nargs="?", default=DEFAULT_SCENE, help="built-in name or MJCF path")
    run.add_argument("--duration", type=float, help="simulated time [s] (default 3)")
    run.add_argument("--out", help="Rerun recording (default runs/SCENE.rrd)")
    run.add_argument("--traces", help="also write the traces to this .npz")
    run.add_argument("--spawn", action="store_true", help="also stream to a new Rerun viewer, live")
    run.add_argument(
        "--plain",
        action="store_true",
        help="the plain-Python hydraulic step instead of the compiled one (same equations; "
        "for debugging, about 20x slower)",
    )
    run.add_argument(
        "--connect",
        metavar="URL",
        nargs="?",
        const=DEFAULT_VIEWER_URL,
        help="also stream to a running Rerun viewer (default URL: the local one)",
    )
    run.add_argument("--trajectory", choices=sorted(TRAJECTORIES), default="cycloid")
    run.add_argument(
        "--controller",
        choices=("impedance", "pd"),
        default="impedance",
        help="the paper's impedance controller (default) or the plain PD servo",
    )
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter: hydraulics.*, impedance.*, feedback.*, model.* (the "
        "controller's reduced model), pd.*, trajectory.*, run.*",
    )
    run.set_defaults(func=_run)
    design = sub.add_parser(
        "design",
        help="check an impedance for non-oscillatory contact (eqs. 16-18), give the minimum B_d",
    )
    design.add_argument("--inertia", type=float, required=True, help="M_d [kg·m^2]")
    design.add_argument("--damping", type=float, required=True, help="B_d [N·m·s/rad]")
    design.add_argument("--stiffness", type=float, required=True, help="K_d [N·m/rad]")
    design.add_argument("--torque-gain", type=float, default=1.0, help="K_f [1] (default 1)")
    design.add_argument("--torque-rate-gain", type=float, default=0.0, help="B_f [s] (default 0)")
    design.add_argument("--env-stiffness", type=float, required=True, help="K_e (or min) [N·m/rad]")
    design.add_argument("--env-stiffness-max", type=float, help="upper end of a K_e range")
    design.add_argument(
        "--lb-in", action="store_true", help="M_d, B_d, K_d, K_e given in lb-in units (the paper's)"
    )
    design.set_defaults(func=_design)
    repro = sub.add_parser(
        "reproduce", help="run the paper's §5 experiments, write .rrd/.npz/figures/results"
    )
    repro.add_argument("--out", default="runs/paper", help="output folder (default runs/paper)")
    repro.set_defaults(func=_reproduce)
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
    except BrokenPipeError:
        # The reader went away (e.g. `| head`): stop quietly, as Unix tools do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_ERROR
    finally:
        signal.signal(signal.SIGTERM, previous)
        mujoco.set_mju_user_warning(previous_warning)


if __name__ == "__main__":
    sys.exit(main())
