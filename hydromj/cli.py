"""Command line: ``hydromj run | view | spec | params | design | sweep | reproduce | scenes |
scene``.
Parses the
arguments into a :class:`~hydromj.RunSpec`, calls the API, reports errors as one line with a
non-zero exit code."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hydromj.display import shown
from hydromj.errors import HydromjError, InfeasibleError, ParameterError
from hydromj.versions import versions_line

EXIT_ERROR = 2
EXIT_INTERRUPTED = 130


class Terminated(BaseException):
    """SIGTERM, raised like KeyboardInterrupt so the run flushes what it has."""


# The run description from the command line -------------------------------------------------
def _set_items(items: Sequence[str]) -> dict[str, str]:
    """``NAME=VALUE`` strings in order (a later one wins)."""
    changes: dict[str, str] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name:
            raise ParameterError(f"--set {item!r}: expected NAME=VALUE")
        changes[name.strip()] = text.strip()
    return changes


def _description(args: argparse.Namespace):
    """The run the arguments describe, any machine's: ``--spec FILE`` (TOML or JSON, any
    machine's) or the scene's defaults (SCENE given with a file replaces its scene, for a
    scene of the same machine), then the flags, then ``--set`` in order. The elbow's flags
    given for a circuit or an arm are refused, naming what that scene takes."""
    from hydromj.descriptions import describe, description_class, description_from_file
    from hydromj.spec import RunSpec

    if args.spec:
        spec = description_from_file(args.spec)
        if args.scene is not None:
            wanted = description_class(args.scene)
            if not issubclass(wanted, type(spec)):  # servos on an arm: a circuit's, it may
                raise ParameterError(
                    f"--spec {Path(args.spec).name} describes {spec.RUN_WORDS}; "
                    f"scene {Path(args.scene).stem} takes {wanted.RUN_WORDS}"
                )
            spec = dataclasses.replace(spec, scene=args.scene)
    else:
        spec = describe(args.scene) if args.scene is not None else RunSpec()
    flags: dict[str, Any] = {}
    for dest, flag in (
        ("controller", "--controller"),
        ("trajectory", "--trajectory"),
        ("pin_model", "--pin-model"),
    ):
        given = getattr(args, dest, None)
        if not given:
            continue
        if dest not in spec.FLAG_KEYS:
            raise ParameterError(f"{flag}: {_takes(spec)}")
        if spec.FLAG_KEYS[dest] is not None:
            flags[spec.FLAG_KEYS[dest]] = given
    if getattr(args, "duration", None) is not None:
        flags["run.duration_s"] = str(args.duration)
    if getattr(args, "plain", False):
        flags["run.fast_path"] = "false"
    return spec.with_changes(flags).with_changes(_set_items(args.set))


def _scene_path(spec) -> Path:
    """The scene file of a run description."""
    from hydromj.model.catalog import resolve_scene

    return resolve_scene(spec.scene)


# Commands -----------------------------------------------------------------------------------
def _run(args: argparse.Namespace) -> int:
    """``hydromj run``: any machine's run, the same way: its recording (the run's own views
    and markers), the traces and video asked, and the report the run makes of itself."""
    from hydromj.logging import NpzSink, RerunSink

    spec = _description(args)
    with spec.build() as run:
        out = Path(args.out) if args.out else Path("runs") / f"{run.scene.name}.rrd"
        video, mp4 = _video(args, run.model)
        sinks: list[Any] = [
            RerunSink(
                out,
                model=run.model,
                spawn=args.spawn,
                connect=args.connect,
                plots=run.recording_views,
                markers=run.markers(),
                video=video,
            )
        ]
        if args.traces:
            sinks.append(NpzSink(args.traces))
        sinks += mp4
        written = ", ".join(str(s.path) for s in sinks)
        report = run.report()
        start = time.perf_counter()
        try:
            run.run([*sinks, report], keep_traces=False)  # the sinks hold the traces
        except BaseException as exc:
            exc.outputs = written  # type: ignore[attr-defined]  # for main's one-line report
            raise
        wall = time.perf_counter() - start
    print("\n".join(report.lines(wall)))
    print(f"written    {written}")
    return 0


def _video(args: argparse.Namespace, model) -> tuple[Any, list[Any]]:
    """``--video``: the recording's video settings (None: no video in it) and the sinks of
    an ``.mp4``, checked before the run starts (a camera the scene lacks, no GL backend)."""
    fps, video_size, camera = args.fps, args.video_size, args.camera
    if getattr(args, "video", None) is None:
        given = [
            flag
            for flag, value in (("--fps", fps), ("--video-size", video_size), ("--camera", camera))
            if value is not None
        ]
        if given:  # they were accepted and ignored
            raise ParameterError(f"{', '.join(given)}: set the video, which needs --video")
        return None, []
    from hydromj.logging.video import FrameRenderer, Mp4Sink, VideoSettings

    video_size = "640x480" if video_size is None else video_size
    width, _, height = str(video_size).lower().partition("x")
    try:
        size = (int(width), int(height))
    except ValueError:
        raise ParameterError(
            f"--video-size {video_size!r}: give WIDTHxHEIGHT in pixels, e.g. 640x480"
        ) from None
    settings = VideoSettings(
        fps=30.0 if fps is None else fps,
        width_px=size[0],
        height_px=size[1],
        camera="" if camera is None else camera,
    )
    FrameRenderer(model, settings).close()  # fail here, before the run, if it cannot render
    if args.video:
        if not str(args.video).endswith(".mp4"):
            raise ParameterError(f"--video {args.video!r}: the file must end in .mp4")
        return None, [Mp4Sink(args.video, model, settings)]
    return settings, []


def _view(args: argparse.Namespace) -> int:
    """``hydromj view``: the scene live in MuJoCo's viewer, the mouse pushing its bodies."""
    from hydromj.logging import RerunSink, check_writable
    from hydromj.view import LiveSession, ViewSettings, live_run
    from hydromj.view.window import ViewerWindow, check_display

    settings = ViewSettings(rate=args.rate, duration_s=args.duration)
    bare = argparse.Namespace(**{**vars(args), "duration": None})  # the session's, not the run's
    spec = _description(bare)
    check_display()  # before the scene is built: one line, no window
    out = check_writable(Path(args.out)) if args.out else None
    run = spec.build()
    close = run.close
    try:
        live = live_run(run)
        sink_options = {"plots": run.recording_views, "markers": run.markers()}
        sinks = [RerunSink(out, model=live.model, **sink_options)] if out is not None else []
        session: LiveSession | None = None

        def on_key(key: int) -> None:
            if session is not None:
                session.press(key)

        window = ViewerWindow(live.model, live.data, on_key)
        session = LiveSession(live, window, settings, sinks)
        try:
            report = session.run()
        except BaseException as exc:
            if out is not None:
                exc.outputs = str(out)  # type: ignore[attr-defined]
            raise
    finally:
        close()
    ended = "its duration" if report.timed_out else "the window closed"
    print(f"scene      {live.where}, live")
    print(
        f"viewed     {report.simulated_s:.3f} s simulated in {report.wall_s:.2f} s "
        f"(asked {settings.rate:g} × real time), {report.ticks} ticks, {report.resets} resets; "
        f"ended by {ended}"
    )
    peaks = " and ".join(f"{value:.2f} {unit}" for unit, value in report.peak_push.items())
    print(f"push       peak {peaks}")
    if out is not None:
        stopped = report.recording_stopped_at_s
        upto = "" if stopped is None else f" (up to the first reset, at {stopped:.3f} s)"
        print(f"written    {out}{upto}")
    return 0


def _takes(spec) -> str:
    """What a scene that refuses the elbow's flags takes on the command line instead, for a
    refusal: its description's own words and ``--set`` groups."""
    stem = _scene_path(spec).stem
    return (
        f"scene {stem} is {spec.SCENE_WORDS}; it takes --duration, --plain, --spec (the file "
        f"hydromj spec prints) and --set ({spec.SET_GROUPS}: hydromj params {stem})"
    )


def _print_spec(args: argparse.Namespace) -> int:
    from hydromj.descriptions import description_text

    print(description_text(_description(args), as_json=args.json), end="")
    return 0


def _design_machine(args: argparse.Namespace, spec) -> int:
    """``hydromj design`` of a scene with a hydraulic circuit (a circuit's, an arm's): its
    loop linearised where it holds still, at its end or at the end of an arm's pressing
    plateau, its currents checked and, where the paper's controller drives a vane, its
    settled contact kicked (:func:`~hydromj.design.machine_kick.contact_verdict`)."""
    from hydromj.design.machine_kick import contact_verdict
    from hydromj.design.machine_loop import judged_time_s

    path = _scene_path(spec)
    # asked for K_f 16 on 1e5 N/m, an arm's design judged the scene's own and said smooth
    _refuse_elbow_flags(args, _takes(spec))
    with spec.build() as run:
        settle_s, pressing = judged_time_s(run)
        title = f"scene      {path.stem}, {run.control_words()}"
        units = {b.member.name: b.actuator.kind for b in run.plant.spec.branches}
    try:
        verdict = contact_verdict(spec.build, settle_s)
    except InfeasibleError as exc:  # a verdict too: no held state (a sliding contact)
        return _infeasible(args, path, settle_s, title, exc)
    forces = ", ".join(
        f"{name} {shown('force', force, '.0f')}"
        if units[name] == "cylinder"
        else f"{name} {shown('torque', force, '.1f')}"
        for name, force in verdict.forces.items()
    )
    lines = [title, f"{'contact' if pressing else 'held':10s} at {settle_s:g} s: {forces}"]
    if verdict.wrench is not None:
        fx, fz, moment = verdict.wrench
        lines.append(f"wrench     F_x {fx:.2f} N, F_z {fz:.2f} N, M {moment:.3f} N·m from outside")
    return _loop_verdict(args, path, settle_s, verdict, lines)


def _refuse_elbow_flags(args: argparse.Namespace, instead: str) -> None:
    """A circuit's or an arm's design refuses the flags that set the elbow's impedance and
    wall (they were accepted and ignored), saying what it takes ``instead``."""
    given = [flag for flag, dest in ELBOW_DESIGN_FLAGS if getattr(args, dest) not in (None, False)]
    if given:
        raise ParameterError(f"{', '.join(given)}: the elbow's design flags; {instead}")


def _loop_verdict(
    args: argparse.Namespace,
    path: Path,
    settled_s: float,
    verdict: Any,
    lines: list[str],
) -> int:
    """A circuit's or an arm's design verdict (``lines`` before it), in text or JSON; exit 0
    only when the loop comes to rest (smooth, or quiet where kicked), as the elbow's."""
    if args.json:
        report = {"scene": path.stem, "settled_s": settled_s}
        report["full_loop"] = {**dataclasses.asdict(verdict), "state": verdict.state}
        print(json.dumps(report, indent=2))
    else:
        print("\n".join(lines))
        print(
            f"full loop  {verdict.state}: spectral radius {verdict.spectral_radius:.5f} at the "
            f"tick, least damped mode {verdict.frequency_hz:.1f} Hz, damping ratio "
            f"{verdict.damping_ratio:.3f} ({verdict.states} states)"
        )
        if not math.isnan(verdict.rotor_frequency_hz):
            print(
                f"rotors     the least damped rotor's own mode {verdict.rotor_frequency_hz:.0f} "
                f"Hz as the tick sees it, damping ratio {verdict.rotor_damping_ratio:.3f} "
                "(its own: left out of the floor)"
            )
        if verdict.kicked:
            print(f"kicked     {_kick_words(verdict)}")
    from hydromj.design.full_loop import SETTLING

    return 0 if verdict.state in SETTLING else 1  # quiet only where kicked


def _kick_words(verdict: Any) -> str:
    """What a machine's kicked settled contact did (:mod:`hydromj.design.machine_kick`)."""
    where = (
        f"the settled contact kicked up to {verdict.kicked_rad_s:.3g} rad/s at its hinges "
        "(play, friction, current limit in place)"
    )
    if verdict.kick_error:
        return f"{where}: {verdict.kick_error}"
    if math.isnan(verdict.rings_from_rad_s):
        return f"{where}: holds still (±{verdict.ripple_nm:.2g} N·m)"
    return (
        f"{where}: rings after a kick of {verdict.rings_from_rad_s:.3g} rad/s, "
        f"±{verdict.ripple_nm:.3g} N·m"
    )


def _infeasible(
    args: argparse.Namespace, path: Path, settled_s: float, title: str, exc: Exception
) -> int:
    """A circuit's or an arm's design verdict where the loop has no settled state: its
    reason, in text or JSON; exit 1."""
    if args.json:
        report = {"state": "infeasible", "reason": str(exc)}
        print(json.dumps({"scene": path.stem, "settled_s": settled_s, "full_loop": report}))
    else:
        print(title)
        print(f"full loop  infeasible: {exc}")
    return 1


ELBOW_DESIGN_FLAGS = (
    ("--inertia", "inertia"),
    ("--damping", "damping"),
    ("--stiffness", "stiffness"),
    ("--torque-gain", "torque_gain"),
    ("--torque-rate-gain", "torque_rate_gain"),
    ("--env-stiffness", "env_stiffness"),
    ("--env-stiffness-max", "env_stiffness_max"),
    ("--env-damping", "env_damping"),
    ("--env-angle", "env_angle"),
    ("--lb-in", "lb_in"),
)
"""``hydromj design``'s flags that set the elbow's impedance and wall (flag, its dest)."""


def _design(args: argparse.Namespace) -> int:
    """``hydromj design``: the rule the description names (:attr:`DESIGN_RULE`): the
    elbow's (eq. 18 over a K_e range and its whole loop) or any machine's loop."""
    spec = _description(args)
    rules = {"contact": _design_contact, "loop": _design_machine}
    return rules[spec.DESIGN_RULE](args, spec)


def _design_contact(args: argparse.Namespace, spec) -> int:
    """``hydromj design`` of the elbow: eq. 18's contact over the K_e range asked, and the
    whole loop, actuator included, at the scene's contact (:mod:`hydromj.design.report`)."""
    from hydromj.design.full_loop import Contact
    from hydromj.design.report import design_report
    from hydromj.sim.scene import environment_numbers
    from hydromj.units import LB_IN_NM

    if spec.controller != "impedance":
        raise ParameterError(
            f"design judges the impedance controller; this spec runs {spec.controller!r} "
            "(--controller impedance)"
        )
    scale = LB_IN_NM if args.lb_in else 1.0
    overrides = {
        "impedance.inertia_kg_m2": args.inertia,
        "impedance.damping_nm_s_rad": args.damping,
        "impedance.stiffness_nm_rad": args.stiffness,
    }
    changes: dict[str, float] = {k: v * scale for k, v in overrides.items() if v is not None}
    if args.torque_gain is not None:
        changes["impedance.torque_gain"] = args.torque_gain
    if args.torque_rate_gain is not None:
        changes["impedance.torque_rate_gain_s"] = args.torque_rate_gain
    spec = spec.with_changes(changes)  # the spec checks every value (finite, in range)
    env = spec.environment
    if args.env_stiffness is not None:
        k_lo = args.env_stiffness * scale
        where = "given"
    elif env is not None and env.face_body is not None:
        # What the link feels: a paddle's face in series with its spring, say.
        k_lo = env.stiffness_felt_nm_rad()
        where = f"scene {spec.scene}, its {env.kind}"
    else:
        k_lo = environment_numbers(spec.load_scene()).get("stiffness_nm_rad", math.nan)
        if not math.isfinite(k_lo):
            raise ParameterError(
                f"scene {spec.scene!r} declares no environment stiffness "
                '(<numeric name="hydromj:environment:stiffness_nm_rad">): give --env-stiffness'
            )
        where = f"scene {spec.scene}"
    k_hi = k_lo if args.env_stiffness_max is None else args.env_stiffness_max * scale
    if not (math.isfinite(k_lo) and math.isfinite(k_hi) and 0 <= k_lo <= k_hi):
        raise ParameterError(
            f"K_e range [{k_lo:g}, {k_hi:g}] N·m/rad: need 0 <= min <= max, both finite"
        )
    angle = args.env_angle
    if angle is None:
        angle = env.contact_angle_rad if env is not None else math.nan
    if not math.isfinite(angle):
        raise ParameterError(
            f"scene {spec.scene!r} has no contact angle for the full-loop rule: give --env-angle"
        )
    # The contact's damping is the scene's own unless given: a K_e given by flag keeps it
    # (it used to drop to 0, and a damped wall that limit-cycles passed as smooth).
    if args.env_damping is not None:
        damping = args.env_damping
        if not (math.isfinite(damping) and 0 <= damping <= 1e6):
            raise ParameterError(f"--env-damping {damping:g}: must be in [0, 1e+06] N·m·s/rad")
    else:
        damping = env.face_damping_nm_s_rad() if env is not None else 0.0
    started = time.perf_counter()

    def progress(stage: str) -> None:
        if sys.stderr.isatty() or time.perf_counter() - started > 1.0:
            print(f"hydromj: design: judging {stage} ...", file=sys.stderr, flush=True)

    contact = Contact(k_lo, angle, damping)
    report = design_report(spec, k_lo, k_hi, contact, where, progress, lb_in=args.lb_in)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print("\n".join(report.lines()))
    # Exit 0 only when both hold: the desired impedance meets contact without overshoot
    # (eq. 18) and the whole loop, actuator included, keeps it smooth.
    return 0 if report.passes else 1


def _sweep(args: argparse.Namespace) -> int:
    from hydromj.study import Sweep, parse_grid, parse_vary, run_sweep

    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"--workers {args.workers}: must be >= 1")
    if args.workers and args.scheduler:
        raise ParameterError("give --workers (a local cluster) or --scheduler, not both")
    if args.scheduler is not None:
        from hydromj.study.sweep import check_scheduler_address

        check_scheduler_address(args.scheduler)
    base = _description(args)
    if args.pin_model:  # the elbow's alone: _description refused it for the others
        nominal = dataclasses.asdict(base.nominal_model())
        base = base.with_changes({f"model.{name}": value for name, value in nominal.items()})
    sweep = Sweep(
        base,
        tuple(parse_grid(g) for g in args.grid),
        tuple(parse_vary(v) for v in args.vary),
        args.samples,
        args.seed,
    )
    out = Path(args.out)
    report = run_sweep(sweep, out, args.workers, args.scheduler, args.recordings)
    rows = report["rows"]
    failed = sum(1 for r in rows if r["error"])
    if rows and "rule" in rows[0]:  # an arm's or a circuit's: the plant and the rule
        oscillating = sum(1 for r in rows if r["oscillating"] is True)
        judged = [r for r in rows if r["rule"] and r["oscillating"] is not None]
        agreed = sum(1 for r in judged if (r["rule"] == "smooth") == (r["oscillating"] is False))
        flagged = f"{oscillating} oscillating; the design rule agrees on {agreed} of {len(judged)}"
        if "cavitating" in rows[0]:
            flagged += f"; {sum(1 for r in rows if r['cavitating'])} cavitating"
    else:
        flagged = f"{sum(1 for r in rows if r['oscillating'])} oscillating"
    print(
        f"sweep      {report['points']} points, {report['computed']} computed now "
        f"({report['points'] - report['computed']} stored before), {failed} failed, "
        f"{flagged}"
    )
    print(f"written    {report['table']}, {report['csv'].name}")
    if report["maps"]:
        print("maps       " + ", ".join(p.name for p in report["maps"]))
    elif len(sweep.grids) == 2 and not sweep.samples:
        print("maps       none: they need matplotlib (pip install 'hydromj[figures]')")
    if report["recordings"]:
        print("recorded   " + ", ".join(p.name for p in report["recordings"]))
    return 0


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


def _scene_new(args: argparse.Namespace) -> int:
    from hydromj.environments import ENVIRONMENTS
    from hydromj.environments.builder import BUILTIN, write_scene
    from hydromj.logging import check_writable
    from hydromj.spec import parse_value

    # a kind (wall) starts from its defaults, a built-in scene's name (damped_wall) from that
    # scene's environment
    start = BUILTIN.get(args.kind)
    cls = type(start) if start is not None else ENVIRONMENTS[args.kind]
    changes: dict[str, float] = dict(start.fields()) if start is not None else {}
    for key, text in _set_items(args.set).items():
        group, _, name = key.rpartition(".")
        if group not in ("", "environment"):
            raise ParameterError(f"--set {key}: a new scene takes environment.* only")
        changes[name] = parse_value(cls, name, key, text)  # named, parsed, range-checked
    try:
        env = cls(**changes)
    except ParameterError as exc:  # a check across fields
        raise ParameterError(f"environment: {exc}") from None
    path = write_scene(env, check_writable(Path(args.out)), model=model_file(args.model))
    print(f"written    {path}: {env.describe()}")
    return 0


def model_file(model: str | None) -> Path:
    """The model a new scene is written around: a path to an MJCF file, or the name of a
    shipped model (``elbow``, ``elbow_rigid``, ``elbow_tendon``); None: the built-in elbow."""
    from hydromj.environments.builder import DEFAULT_MODEL

    if model is None:
        return DEFAULT_MODEL
    # the elbow models' folder: other models (cylinders, booms) take no elbow environment
    shipped = {path.stem: path for path in sorted(DEFAULT_MODEL.parent.glob("*.xml"))}
    if model in shipped:
        return shipped[model]
    path = Path(model)
    if not path.is_file():
        raise ParameterError(
            f"--model {model}: no such file, nor a shipped model ({', '.join(shipped)})"
        )
    return path


def _scenes(args: argparse.Namespace) -> int:
    from hydromj.sim import builtin_scenes

    for info in builtin_scenes():
        print(f"{info.name:16s} {info.description}")
    return 0


def _params(args: argparse.Namespace) -> int:
    for line in _description(args).parameter_lines():
        print(line)
    return 0


# The parser ---------------------------------------------------------------------------------
def _add_spec_arguments(
    parser: argparse.ArgumentParser, duration: str = "simulated time [s] (run.duration_s)"
) -> None:
    parser.add_argument(
        "scene",
        nargs="?",
        help="built-in name or MJCF path (default: the spec's, else torsional_wall)",
    )
    parser.add_argument("--spec", metavar="FILE", help="a run description (.toml or .json)")
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="change a parameter (SI units): the elbow's hydraulics.*, impedance.*, "
        "feedback.*, model.* (the controller's reduced model), pd.*, trajectory.* (and "
        "trajectory.kind), desired_torque.*, environment.*, run.*, controller; a machine's "
        "hydraulics.MEMBER.*, servo.*, impedance.VANE.*, controller.* (an arm's space, "
        "variant, force_source and groups), surface.*, nominal.*, payload.*, waypoints.*, "
        "task.*, force.*, joint.*; a bare NAME where it is unique (`hydromj params SCENE` "
        "lists a scene's every name)",
    )
    from hydromj.control import TRAJECTORIES
    from hydromj.spec import CONTROLLERS

    parser.add_argument("--duration", type=float, help=duration)
    parser.add_argument("--trajectory", choices=sorted(TRAJECTORIES), help="trajectory.kind")
    parser.add_argument(
        "--controller",
        choices=CONTROLLERS,
        help="the paper's impedance controller (default) or the plain PD servo",
    )


class _VersionAction(argparse.Action):
    """``--version``: the versions in one unwrapped line (argparse's own wraps it)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *args: Any) -> None:
        print(versions_line())
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for tests and docs)."""
    from hydromj.environments import ENVIRONMENTS
    from hydromj.logging.rerun_sink import DEFAULT_VIEWER_URL

    parser = argparse.ArgumentParser(
        prog="hydromj",
        description="Hydraulic actuators and model-based impedance control in MuJoCo.",
    )
    parser.add_argument(
        "--version",
        action=_VersionAction,
        help="hydromj's version and those of the dependencies that move its numbers",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run = sub.add_parser("run", help="simulate a scene, write an .rrd (and .npz)")
    _add_spec_arguments(run)
    run.add_argument("--out", help="Rerun recording (default runs/SCENE.rrd)")
    run.add_argument("--traces", help="also write the traces to this .npz")
    run.add_argument("--spawn", action="store_true", help="also stream to a new Rerun viewer, live")
    run.add_argument(
        "--video",
        nargs="?",
        const="",
        metavar="FILE.mp4",
        help="render the run offscreen into the recording (or, given a file, into an .mp4)",
    )
    run.add_argument(
        "--fps", type=float, help="video frames per simulated second (with --video; 30)"
    )
    run.add_argument("--video-size", metavar="WxH", help="video size [px] (with --video; 640x480)")
    run.add_argument("--camera", help="the scene's camera for the video (with --video; 'scene')")
    run.add_argument(
        "--plain",
        action="store_true",
        help="the plain-Python loop instead of the compiled one (the same equations, bit for "
        "bit; for debugging, and slower by what the benchmark measures per machine; "
        "run.fast_path=false)",
    )
    run.add_argument(
        "--connect",
        metavar="URL",
        nargs="?",
        const=DEFAULT_VIEWER_URL,
        help="also stream to a running Rerun viewer (default URL: the local one)",
    )
    run.set_defaults(func=_run)
    view = sub.add_parser(
        "view",
        help="watch a scene live in MuJoCo's viewer and push it with the mouse (double-click "
        "a body, ctrl+right-drag); space pauses, → steps, backspace resets",
    )
    _add_spec_arguments(view, duration="end the session after this simulated time [s]")
    view.add_argument("--rate", type=float, default=1.0, help="simulated s per wall-clock s")
    view.add_argument("--out", metavar="FILE.rrd", help="also record the session (as run's --out)")
    view.set_defaults(func=_view)
    spec = sub.add_parser(
        "spec",
        help="print the whole run description (TOML, commented; or --json), any scene's; "
        "--spec FILE runs it again",
    )
    _add_spec_arguments(spec)
    spec.add_argument("--json", action="store_true", help="JSON instead of TOML")
    spec.set_defaults(func=_print_spec)
    design = sub.add_parser(
        "design",
        help="judge the run's impedance against the scene's environment: eq. 18 and the full "
        "loop linearised as it runs; exit 1 unless both hold (--json for every number)",
    )
    _add_spec_arguments(design)
    design.add_argument("--inertia", type=float, help="M_d [kg·m^2] (impedance.inertia_kg_m2)")
    design.add_argument("--damping", type=float, help="B_d [N·m·s/rad]")
    design.add_argument("--stiffness", type=float, help="K_d [N·m/rad]")
    design.add_argument("--torque-gain", type=float, help="K_f [1] (impedance.torque_gain)")
    design.add_argument("--torque-rate-gain", type=float, help="B_f [s]")
    design.add_argument(
        "--env-stiffness", type=float, help="K_e (or the low end) [N·m/rad] (default: the scene's)"
    )
    design.add_argument("--env-stiffness-max", type=float, help="upper end of a K_e range")
    design.add_argument(
        "--env-damping",
        type=float,
        help="B_e [N·m·s/rad] for the full-loop rule (default: the scene's, 0 for none)",
    )
    design.add_argument(
        "--env-angle", type=float, help="θ_e [rad] for the full-loop rule (default: the scene's)"
    )
    design.add_argument(
        "--lb-in", action="store_true", help="M_d, B_d, K_d, K_e given in lb-in units (the paper's)"
    )
    design.add_argument("--json", action="store_true", help="every verdict and number as JSON")
    design.set_defaults(func=_design)
    sweep = sub.add_parser(
        "sweep", help="run a grid or Monte Carlo study; write a table and maps into --out DIR"
    )
    _add_spec_arguments(sweep)
    sweep.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="GROUP.NAME=V1,V2|START:STOP:N",
        help="a swept field (several make a product; N ending in 'log': geometric)",
    )
    sweep.add_argument("--samples", type=int, default=0, help="Monte Carlo draws per grid point")
    sweep.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="GROUP.NAME=±P%",
        help="a field drawn uniformly within ±P %% of its value (with --samples)",
    )
    sweep.add_argument("--seed", type=int, default=0, help="seed of the Monte Carlo draws")
    sweep.add_argument(
        "--pin-model",
        action="store_true",
        help="keep the controller's model at the base spec's nominal one while the plant's "
        "hydraulics vary (otherwise it is derived from each point's hydraulics)",
    )
    sweep.add_argument("--out", required=True, help="folder of the table, maps and runs")
    sweep.add_argument("--workers", type=int, help="an embedded Dask LocalCluster of N processes")
    sweep.add_argument("--scheduler", help="a Dask scheduler's address (tcp://HOST:8786)")
    sweep.add_argument(
        "--recordings", type=int, default=0, metavar="N", help="write the .rrd of N of the runs"
    )
    sweep.set_defaults(func=_sweep)
    repro = sub.add_parser(
        "reproduce", help="run the paper's §5 experiments, write .rrd/.npz/figures/results"
    )
    repro.add_argument("--out", default="runs/paper", help="output folder (default runs/paper)")
    repro.set_defaults(func=_reproduce)
    scenes = sub.add_parser("scenes", help="list the built-in scenes")
    scenes.set_defaults(func=_scenes)
    scene = sub.add_parser("scene", help="write a new scene: `hydromj scene new KIND --out FILE`")
    scene_sub = scene.add_subparsers(dest="action", required=True)
    from hydromj.environments.builder import BUILTIN

    new = scene_sub.add_parser("new", help="write an MJCF scene of one environment kind")
    new.add_argument(
        "kind",
        choices=sorted({*ENVIRONMENTS, *BUILTIN}),
        help="the environment: a kind (its defaults) or a built-in elbow scene's name (that "
        "scene's environment, torsional_wall the paper's wall)",
    )
    new.add_argument("--out", required=True, help="the scene file to write (.xml)")
    new.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="an environment parameter: environment.NAME=VALUE (see `hydromj params`)",
    )
    new.add_argument(
        "--model",
        help="the model to write it around: an MJCF file, or a shipped model's name "
        "(elbow: the default, its rotor and shaft in the actuator; elbow_rigid: the shaft "
        "rigid; elbow_tendon: the rotor a body, the shaft a tendon, 0.25 ms steps)",
    )
    new.set_defaults(func=_scene_new)
    params = sub.add_parser(
        "params", help="every parameter of a run with unit, range and source, SI units"
    )
    _add_spec_arguments(params)
    params.set_defaults(func=_params)
    return parser


# Entry point --------------------------------------------------------------------------------
def _kept(exc: BaseException) -> str:
    """``; N ticks kept in FILES`` for a run that stopped after writing, else nothing."""
    result = getattr(exc, "result", None)
    outputs = getattr(exc, "outputs", None)
    if result is None or outputs is None:
        return ""
    return f"; {len(result)} ticks kept in {outputs}"


def _fail(message: str, exc: BaseException) -> int:
    """The one error line (whitespace of multi-line messages folded), exit code 2."""
    print(f"hydromj: error: {' '.join(message.split())}{_kept(exc)}", file=sys.stderr)
    return EXIT_ERROR


def _terminate(signum: int, frame: Any) -> None:
    raise Terminated()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hydromj`` console script."""
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        args = build_parser().parse_args(argv)
        import mujoco

        # MuJoCo prints its warnings to stderr itself; the loop turns each into an error of
        # its own, so the command keeps to its one line.
        previous_warning = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(lambda message: None)
        try:
            return args.func(args)
        finally:
            mujoco.set_mju_user_warning(previous_warning)
    except HydromjError as exc:
        return _fail(str(exc), exc)
    except (KeyboardInterrupt, Terminated) as exc:
        print(f"hydromj: interrupted{_kept(exc)}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader went away (e.g. `| head`): stop quietly, as Unix tools do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_ERROR
    except MemoryError as exc:
        return _fail("out of memory", exc)
    except OSError as exc:
        where = f" ({exc.filename})" if exc.filename else ""
        return _fail(f"{exc.strerror or exc}{where}", exc)
    except RecursionError as exc:
        return _fail("input nested too deeply", exc)
    except Exception as exc:  # a bug of ours: still one line, naming it, never a traceback
        return _fail(f"internal error, please report it: {type(exc).__name__}: {exc}", exc)
    finally:
        signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
