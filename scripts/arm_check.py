"""The arm's numbers the README quotes: each arm scene under its impedance controller (the
task point's path error, the force it met, its speed), the pressed wall's settled force
against the task impedance's static balance, the wipe's normal force, a payload the
controller does not know of, the feed-forward holding the arm alone, and the arm's design
rule against the plant on points it was not tuned on. Everything into docs/arm.json.

    python scripts/arm_check.py [--json docs/arm.json] [--small]

It takes under a minute on two cores (40 s measured), saying on stderr which part it runs.
``--small`` (the test's) runs every part on its first point only, each timed run once.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import statistics
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
from script_help import machine, said, script_parser, table

from hydromj.arm_spec import ArmSpec
from hydromj.control.arm_controller import settled_contact_force
from hydromj.sim.arm_run import pose_trace, wrench_trace
from hydromj.study.arm_metrics import arm_metrics
from hydromj.study.rule_columns import rule_metrics

SCENES = ("arm_reach", "arm_wall_press", "arm_table_wipe", "arm_wall_taps")
JOINTS = ("shoulder", "elbow", "wrist")
DISPLACEMENTS = np.array([1e-5, 5e-6, 1.7e-6])
HOME = (-0.5678, 0.8828, -0.3149)  # the arm scenes' home keyframe [rad]
GAINS = (0.5, 1.0, 2.0, 4.0, 8.0, 16.0)
STIFFNESSES = (3e3, 1e4, 3e4, 1e5)


def _window(traces, name, start, end):
    t = traces["time_s"]
    return traces[name][(t >= start) & (t < end)]


def settled_force(run, k_f, k_e, x_d, x_wall, f_d, normal=1.0) -> float:
    """Eq. 19's rest against a surface met at ``x_wall``: the force it applies [N]
    (:func:`~hydromj.control.arm_controller.settled_contact_force`)."""
    axis = dataclasses.replace(run.controller.task_impedance.axes()[0], torque_gain=k_f)
    return settled_contact_force(axis, k_e, x_wall, x_d, f_d, normal)


def scenes(names=SCENES, repeats: int = 3) -> list[dict]:
    """Each arm scene's default 3 s run: path error, forces, wall time (median of 3)."""
    rows = []
    for scene in names:
        walls = []
        for _ in range(repeats):
            run = ArmSpec(scene).build()
            start = time.perf_counter()
            result = run.run()
            walls.append(time.perf_counter() - start)
        metrics = arm_metrics(run, result)
        traces = result.traces
        errors = {
            axis: float(
                np.abs(traces[pose_trace(axis)] - traces[pose_trace(axis, "impedance")]).max()
            )
            for axis in ("x", "z", "pitch")
        }
        wall = statistics.median(walls)
        rows.append(
            {
                "scene": scene,
                "path_error_x_m": errors["x"],
                "path_error_z_m": errors["z"],
                "pitch_error_rad": errors["pitch"],
                "peak_force_n": metrics["peak_force_n"],
                "pressing_force_n": metrics["pressing_force_n"],
                "pressing_ripple_n": metrics["pressing_ripple_n"],
                "contact_onsets": metrics["contact_onsets"],
                "wall_s": wall,
                "real_time": 3.0 / wall,
            }
        )
    return rows


BALANCE_POINTS = ((1.0, 1e4), (2.0, 1e4), (1.0, 3e4), (4.0, 3e3))
"""The pressed wall's (K_f, K_e [N/m]) whose settled force is checked."""


def static_balance(points=BALANCE_POINTS) -> list[dict]:
    """The pressed wall's settled force (1.9-2.25 s) against eq. 19's static balance."""
    rows = []
    for gain, stiffness in points:
        spec = ArmSpec("arm_wall_press").with_changes(
            {
                "controller.task.force_gain": str(gain),
                "surface.stiffness_n_m": str(stiffness),
                "run.duration_s": "2.3",
            }
        )
        run = spec.build()
        traces = run.run().traces
        expected = settled_force(run, gain, stiffness, 0.595, 0.59, 20.0)
        measured = float(_window(traces, wrench_trace("x"), 1.9, 2.25).mean())
        rows.append(
            {
                "force_gain": gain,
                "stiffness_n_m": stiffness,
                "expected_n": expected,
                "measured_n": measured,
                "relative_error": abs(measured - expected) / abs(expected),
            }
        )
    return rows


def wipe() -> dict:
    """The table's push while wiping (1.0-2.45 s) against eq. 19's balance."""
    run = ArmSpec("arm_table_wipe").build()
    traces = run.run().traces
    expected = settled_force(run, 1.0, 1e4, 0.705, 0.71, -15.0, normal=-1.0)
    normal = _window(traces, wrench_trace("z"), 1.0, 2.45)
    along = _window(traces, pose_trace("x"), 1.0, 2.45)
    return {
        "expected_n": expected,
        "min_n": float(normal.min()),
        "max_n": float(normal.max()),
        "max_relative_deviation": float(np.abs(normal - expected).max() / expected),
        "wiped_m": float(np.ptp(along)),
    }


def payload() -> dict:
    """A 2 kg payload in the plant only, on the square: its sag, the sensor, the tracking."""
    weight = 2.0 * 9.81
    clean = ArmSpec("arm_reach").build().run().traces
    calm = ArmSpec("arm_reach").with_changes(
        {"payload.mass_kg": "2", "controller.task.force_gain": "0"}
    )
    calm_traces = calm.build().run().traces
    run = ArmSpec("arm_reach").with_changes({"payload.mass_kg": "2"}).build()
    loaded = run.run().traces
    sag = _window(loaded, pose_trace("z"), 2.0, 3.0) - _window(
        loaded, pose_trace("z", "desired"), 2.0, 3.0
    )

    def path_error(traces):
        return float(
            max(
                np.abs(traces[pose_trace(a)] - traces[pose_trace(a, "impedance")]).max()
                for a in "xz"
            )
        )

    return {
        "mass_kg": 2.0,
        "weight_n": weight,
        "sensor_reads_n": float(-calm_traces[wrench_trace("z")][-1]),
        "expected_sag_m": weight / run.controller.task_impedance.stiffness_n_m,
        "sag_m": float(-sag.mean()),
        "ripple_n": float(_window(loaded, wrench_trace("z"), 2.0, 3.0).std()),
        "path_error_without_m": path_error(clean),
        "path_error_with_m": path_error(loaded),
        "path_error_with_no_force_gain_m": path_error(calm_traces),
    }


def hold() -> dict:
    """The feed-forward alone (feedback off, K_f = 0) holding the arm at home for 1 s."""
    spec = ArmSpec("arm_reach").with_changes(
        {
            "controller.space": "joint",
            **{f"joint.{j}": f"0 {q}" for j, q in zip(JOINTS, HOME, strict=True)},
            "controller.joint.torque_gain": "0",
            "controller.feedback.position_gain_1_s": "0",
            "controller.feedback.pressure_gain_rad_s_pa": "0",
            "run.duration_s": "1",
        }
    )
    run = spec.build()
    model = run.plant.model
    data = mujoco.MjData(model)
    data.qpos[:] = run.plant.data.qpos
    mujoco.mj_forward(model, data)
    traces = run.run().traces
    asked = np.array([traces[f"load_pressure/{j}/reference_pa"][0] for j in JOINTS])
    drift = [
        float(np.abs(traces[f"joint/{j}/actual_rad"] - traces[f"joint/{j}/actual_rad"][0]).max())
        for j in JOINTS
    ]
    return {
        "torque_error_nm": float(np.abs(asked * DISPLACEMENTS - data.qfrc_bias).max()),
        "drift_rad": drift,
    }


def design_check(variant: str = "paper", points=None) -> dict:
    """The arm's design rule against the plant on a K_f x K_e grid of the pressed wall (or
    on ``points``, (K_f, K_e [N/m]) pairs)."""
    rows = []
    for gain, stiffness in points or itertools.product(GAINS, STIFFNESSES):
        spec = ArmSpec("arm_wall_press").with_changes(
            {
                "controller.variant": variant,
                "controller.task.force_gain": str(gain),
                "surface.stiffness_n_m": str(stiffness),
                "run.duration_s": "2.3",
            }
        )
        run = spec.build()
        try:
            result = run.run()
        except Exception as exc:  # a run that fails is an unsettled point
            result = exc.result  # type: ignore[attr-defined]
        row = arm_metrics(run, result)
        start = time.perf_counter()
        row |= rule_metrics(spec.build)
        rule_s = time.perf_counter() - start
        settles = row["oscillating"] is False and not row["diverged"]
        frequency = float("nan")
        if not settles and result.traces:
            force = _window(result.traces, wrench_trace("x"), 1.8, 2.3)
            spectrum = np.abs(np.fft.rfft(force - force.mean()))
            frequency = float(np.fft.rfftfreq(len(force), run.period_s)[spectrum.argmax()])
        rows.append(
            {
                "force_gain": gain,
                "stiffness_n_m": stiffness,
                "plant_settles": bool(settles),
                "pressing_force_n": row["pressing_force_n"],
                "pressing_ripple_n": row["pressing_ripple_n"],
                "rule": row["rule"],
                "rule_frequency_hz": row["rule_frequency_hz"],
                "rule_damping_ratio": row["rule_damping_ratio"],
                "plant_frequency_hz": frequency,
                "agrees": bool((row["rule"] == "smooth") == settles),
                "rule_s": rule_s,
            }
        )
        print(f"design {rows[-1]}", file=sys.stderr, flush=True)
    ringing = [r for r in rows if not r["plant_settles"]]
    linear = [r["rule_frequency_hz"] for r in ringing if r["rule"] in ("oscillatory", "unstable")]
    plant = [r["plant_frequency_hz"] for r in ringing]
    return {
        "rule_frequency_range_hz": [min(linear), max(linear)] if linear else [],
        "plant_frequency_range_hz": [min(plant), max(plant)] if plant else [],
        "points": len(rows),
        "agreed": sum(r["agrees"] for r in rows),
        "stability_agreed": sum(
            (r["rule"] in ("smooth", "oscillatory")) == r["plant_settles"] for r in rows
        ),
        "oscillatory_settled": sum(r["rule"] == "oscillatory" and r["plant_settles"] for r in rows),
        "plant_settled": sum(r["plant_settles"] for r in rows),
        "rule_smooth": sum(r["rule"] == "smooth" for r in rows),
        "no_fixed_point": sum(r["rule"] == "none" for r in rows),
        "rule_s_median": statistics.median(r["rule_s"] for r in rows),
        "rows": rows,
    }


NOMINAL_POINTS = tuple(itertools.product((1.0, 0.8, 1.2), (0.0, 2.0)))
"""The nominal arm's mass scales and the pressure feedback's washouts [Hz]."""


def nominal(points=NOMINAL_POINTS) -> list[dict]:
    """The square with the controller's nominal arm 20 % lighter or heavier than the plant,
    with the paper's static pressure feedback and with its washout at 2 Hz."""
    rows = []
    for scale, washout in points:
        spec = ArmSpec("arm_reach").with_changes(
            {
                "nominal.mass_scale": str(scale),
                "controller.feedback.pressure_washout_hz": str(washout),
                "run.duration_s": "4",
            }
        )
        traces = spec.build().run().traces
        path = max(
            np.abs(traces[pose_trace(a)] - traces[pose_trace(a, "impedance")]).max() for a in "xz"
        )
        offset = traces[pose_trace("z")][-1] - traces[pose_trace("z", "impedance")][-1]
        rows.append(
            {
                "mass_scale": scale,
                "washout_hz": washout,
                "path_error_m": float(path),
                "final_offset_z_m": float(offset),
            }
        )
    return rows


def joint_space(gains=(50.0, 10.0, 1.0)) -> list[dict]:
    """The pressed wall in joint space (the task's path by inverse kinematics, the paper's
    joint impedance) at K_f = 50 (the paper's), 10 and 1: the rule and the plant."""
    rows = []
    for gain in gains:
        spec = ArmSpec("arm_wall_press").with_changes(
            {
                "controller.space": "joint",
                "controller.joint.torque_gain": str(gain),
                "run.duration_s": "2.3",
            }
        )
        run = spec.build()
        row = arm_metrics(run, run.run())
        row |= rule_metrics(spec.build)
        rows.append(
            {
                "torque_gain": gain,
                "plant_settles": row["oscillating"] is False,
                "pressing_force_n": row["pressing_force_n"],
                "pressing_ripple_n": row["pressing_ripple_n"],
                "rule": row["rule"],
                "rule_damping_ratio": row["rule_damping_ratio"],
            }
        )
    return rows


def figure(path: Path) -> None:
    """docs/arm.png: the pressed wall and the wipe, the task point against its references
    and the force from outside against the force asked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex="col")
    cases = (
        ("arm_wall_press", "x", "x", (0.595, 0.59, 20.0, 1.5, 2.3)),
        ("arm_table_wipe", "x", "z", (0.705, 0.71, -15.0, 0.95, 2.45)),
    )
    for column, (scene, axis, normal, (x_d, x_wall, f_d, start, end)) in enumerate(cases):
        run = ArmSpec(scene).build()
        traces = run.run().traces
        t = traces["time_s"]
        top, bottom = axes[0, column], axes[1, column]
        for which, style in (("desired", "--"), ("impedance", "-"), ("actual", ":")):
            top.plot(t, traces[pose_trace(axis, which)] * 1e3, style, label=f"{axis} {which}")
        if normal != axis:
            top.plot(t, traces[pose_trace(normal)] * 1e3, label=f"{normal} actual")
        top.set(ylabel="task point [mm]", title=scene)
        top.legend(fontsize=8)
        pushed = traces[wrench_trace(normal)]
        asked = traces[f"task/force/asked_{normal}_n"]
        bottom.plot(t, pushed, label=f"F_{normal} from outside (wrist sensor)")
        bottom.plot(t, -asked, "--", label=f"-F_{normal} asked")
        balance = settled_force(run, 1.0, 1e4, x_d, x_wall, f_d, 1.0 if f_d > 0 else -1.0)
        bottom.plot([start, end], [balance, balance], "k:", label="eq. 19's static balance")
        bottom.set(xlabel="time [s]", ylabel="force [N]")
        bottom.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> int:
    parser = script_parser(__doc__)
    parser.add_argument("--json", default="docs/arm.json", help="where to write")
    parser.add_argument("--small", action="store_true", help="every part on its first point")
    args = parser.parse_args()
    first = (GAINS[0], STIFFNESSES[0])
    parts = {
        "scenes": lambda: scenes(SCENES[:1], 1) if args.small else scenes(),
        "static_balance": lambda: (
            static_balance(BALANCE_POINTS[:1]) if args.small else static_balance()
        ),
        "wipe": wipe,
        "payload": payload,
        "hold": hold,
        "joint_space": lambda: joint_space((1.0,)) if args.small else joint_space(),
        "nominal": lambda: nominal(NOMINAL_POINTS[:1]) if args.small else nominal(),
        "design": lambda: design_check("paper", [first] if args.small else None),
        "robust_design": lambda: design_check("robust", [first] if args.small else None),
    }
    report = {"machine": machine()}
    for name, part in parts.items():
        report[name] = said(name, part)
    for name in ("scenes", "static_balance", "wipe", "payload", "hold", "joint_space", "nominal"):
        print(table(name.replace("_", " "), report[name]) + "\n")
    for name in ("design", "robust_design"):
        print(f"{name:14s} {report[name]['agreed']} of {report[name]['points']} agree")
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    said("figure", lambda: figure(Path(args.json).with_suffix(".png")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
