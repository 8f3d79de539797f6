"""The paper's impedance controller on the boom's cylinders, checked: the feed-forward alone
holding the boom against gravity at five poses (every feedback gain 0, held 1 s in joint
space on the scene's pump); the bucket edge pressing each ground (loose soil, compacted
soil, a concrete slab: boom_press_loose, boom_press, boom_press_slab) against the task
impedance's static balance (eq. 19 at rest, Cartesian); boom_grade's normal force along
its 0.4 m stroke (0.2 m/s at its middle) against that balance, with the wrist sensor's
wrench and with the pressures' estimate of it, the controller's nominal model the plant's
and 5 % heavier with 1.5 times the friction. Every number into docs/boom_impedance.json.

    python scripts/boom_impedance_check.py [--json docs/boom_impedance.json] [--small]

``--small`` (the test's) holds one pose for 0.2 s, presses compacted soil for 1.4 s and
grades once.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
from script_help import said, script_parser

from hydromj.arm_spec import ArmSpec
from hydromj.control.arm_controller import settled_contact_force
from hydromj.model.mjcf import posed_scene
from hydromj.resources import SCENES_DIR

ROOT = Path(__file__).resolve().parents[1]
SCENE = SCENES_DIR / "boom_press.xml"
JOINTS = ("boom", "stick", "tool")
POSES = [(0.0, 0.0, 0.0), (0.3, -0.4, 0.5), (-0.3, 0.5, -0.6), (0.4, 0.6, 0.2), (-0.2, -0.6, -0.9)]
"""The held poses [rad]: the start, and four across the joints' travels."""
SOIL_FACE_M = 0.60
"""Where the edge's task point meets the soil [m]: its top at 0.58 m, the edge's 0.02 m."""
PRESS = (1.8, 2.4)
"""The settled press [s]: the force asked held from 1.3 s to 2.4 s."""


def boom_at(pose, folder: Path) -> str:
    """boom_press started at ``pose``, its soil lowered out of the edge's reach."""
    path = posed_scene(SCENE, pose, folder / f"boom_{abs(hash(pose))}.xml")
    path.write_text(path.read_text().replace('pos="2.3 0 0.38"', 'pos="2.3 0 -3.0"'))
    return str(path)


def held_still(pose, folder: Path, duration_s: float) -> dict:
    """The feed-forward alone at ``pose``: each joint's largest drift [rad] over the run."""
    changes = {f"joint.{j}": f"0 {q}" for j, q in zip(JOINTS, pose, strict=True)}
    changes |= {
        "controller.space": "joint",
        "controller.joint.torque_gain": "0",
        "controller.feedback.position_gain_1_s": "0",
        "controller.feedback.pressure_gain_rad_s_pa": "0",
        "run.duration_s": str(duration_s),
    }
    with ArmSpec.of_scene(boom_at(pose, folder)).with_changes(changes).build() as run:
        traces = run.run().traces
    drifts = {
        j: float(np.abs(traces[f"joint/{j}/actual_rad"] - q).max())
        for j, q in zip(JOINTS, pose, strict=True)
    }
    return {"pose_rad": list(pose), "drift_rad": drifts}


GROUND_SCENES = {
    "loose_soil": ("boom_press_loose", 0.595),
    "compacted_soil": ("boom_press", 0.595),
    "concrete_slab": ("boom_press_slab", SOIL_FACE_M),
}
"""Each ground's press: its scene and where the edge is asked to [m] (5 mm into the soils,
at the slab's face)."""


def pressed(ground: str, duration_s: float | None) -> dict:
    """A ground's settled press against the static balance, and the force loop's gain
    ``K_f K_e / K_d`` that sets whether it settles."""
    scene, desired = GROUND_SCENES[ground]
    spec = ArmSpec.of_scene(scene)
    if duration_s is not None:
        spec = spec.with_changes({"run.duration_s": str(duration_s)})
    with spec.build() as run:
        traces = run.run().traces
        axis = run.controller.task_impedance.axes()[1]
        surface = run.surface
    k_e = surface.stiffness_n_m
    expected = settled_contact_force(axis, k_e, SOIL_FACE_M, desired, -3000.0, normal=-1.0)
    t = traces["time_s"]
    window = (t >= PRESS[0]) & (t < PRESS[1])
    force = traces["task/force/wrench_z_n"]
    tracking = traces["task/pose/actual_z_m"] - traces["task/pose/impedance_z_m"]
    settled = force[window] if window.any() else force[-1:]
    return {
        "scene": scene,
        "stiffness_n_m": k_e,
        "damping_n_s_m": surface.damping_n_s_m,
        "force_loop_gain": axis.torque_gain * k_e / axis.stiffness_nm_rad,
        "static_balance_n": expected,
        "settled_mean_n": float(settled.mean()),
        "settled_std_n": float(settled.std()),
        "relative_error": float(settled.mean() / expected - 1.0),
        "tracking_max_m": float(np.abs(tracking[window] if window.any() else tracking).max()),
        "peak_force_n": float(np.abs(force).max()),
    }


GRADE = (1.6, 5.15)
"""boom_grade's stroke along the soil [s]: the force asked held, the edge moving."""
NOMINALS = {
    "the plant's": {},
    "5 % heavier, 1.5 x friction": {"nominal.mass_scale": "1.05", "nominal.friction_scale": "1.5"},
}
"""What the controller believes of the boom's masses and friction."""


def graded(source: str, nominal: str) -> dict:
    """boom_grade's normal force over its stroke against the static balance [% of it], and
    how far the wrench the filters reacted to was from the sensor's [N]."""
    changes = {"controller.force_source": source, **NOMINALS[nominal]}
    with ArmSpec.of_scene(str(SCENES_DIR / "boom_grade.xml")).with_changes(changes).build() as run:
        traces = run.run().traces
        axis = run.controller.task_impedance.axes()[1]
        stiffness = run.surface.stiffness_n_m
    expected = settled_contact_force(axis, stiffness, SOIL_FACE_M, 0.595, -3000.0, normal=-1.0)
    t = traces["time_s"]
    window = (t >= GRADE[0]) & (t < GRADE[1])
    force = traces["task/force/wrench_z_n"][window]
    reacted = traces["task/force/reacted_z_n"][window]
    speed = np.abs(np.gradient(traces["task/pose/actual_x_m"], t)).max()
    return {
        "force_source": source,
        "nominal": nominal,
        "static_balance_n": expected,
        "rms_error_share": float(np.sqrt(np.mean((force - expected) ** 2)) / expected),
        "peak_error_share": float(np.abs(force - expected).max() / expected),
        "reacted_rms_error_n": float(np.sqrt(np.mean((reacted - force) ** 2))),
        "peak_speed_m_s": float(speed),
    }


def figure(path: Path) -> None:
    """docs/boom_grade.png: the bucket edge along the soil and the soil's push on it
    against the task impedance's static balance and the force asked, with the wrist
    sensor's wrench and with the pressures' estimate of it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, middle, bottom) = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    balance = None
    for source, style in (("sensor", "-"), ("pressures", "--")):
        spec = ArmSpec.of_scene(str(SCENES_DIR / "boom_grade.xml"))
        with spec.with_changes({"controller.force_source": source}).build() as run:
            traces = run.run().traces
            axis = run.controller.task_impedance.axes()[1]
            stiffness = run.surface.stiffness_n_m
        t = traces["time_s"]
        balance = settled_contact_force(axis, stiffness, SOIL_FACE_M, 0.595, -3000.0, -1.0)
        label = "wrist sensor" if source == "sensor" else "estimated from the pressures"
        if source == "sensor":
            top.plot(t, traces["task/pose/actual_x_m"], label="edge x")
            top.set(ylabel="edge x [m]", title="boom_grade: 0.4 m along compacted soil")
            height = top.twinx()
            height.plot(t, traces["task/pose/actual_z_m"] * 1e3, color="C1", label="edge z")
            height.axhline(SOIL_FACE_M * 1e3, color="C1", ls=":", lw=0.8, label="soil's face")
            height.set(ylabel="edge z [mm]")
            top.legend(fontsize=8, loc="lower left")
            height.legend(fontsize=8, loc="upper right")
            middle.plot(t, -traces["task/force/asked_z_n"], "k:", label="force asked, −F_z")
            middle.axhline(balance, color="grey", lw=0.8, label="eq. 19's static balance")
        middle.plot(t, traces["task/force/wrench_z_n"], style, label=f"soil's push ({label})")
        window = (t >= GRADE[0]) & (t < GRADE[1])
        share = (traces["task/force/wrench_z_n"] - balance) / balance * 100
        bottom.plot(t[window], share[window], style, label=label)
    middle.set(ylabel="force [N]")
    middle.legend(fontsize=8, loc="lower center")
    bottom.set(xlabel="time [s]", ylabel="push − balance [% of it]")
    bottom.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("--json", type=Path, default=ROOT / "docs" / "boom_impedance.json")
    parser.add_argument("--small", action="store_true")
    parser.add_argument("--figure", type=Path, default=None, help="docs/boom_grade.png, say")
    args = parser.parse_args()
    if args.figure is not None:
        said("figure", lambda: figure(args.figure))
    poses = POSES[:1] if args.small else POSES
    with tempfile.TemporaryDirectory() as folder:
        duration = 0.2 if args.small else 1.0
        held = [
            said(
                f"holding the boom at {pose}", lambda p=pose: held_still(p, Path(folder), duration)
            )
            for pose in poses
        ]
    grounds = ["compacted_soil"] if args.small else list(GROUND_SCENES)
    presses = {
        g: said(f"pressing {g}", lambda g=g: pressed(g, 1.4 if args.small else None))
        for g in grounds
    }
    press = presses["compacted_soil"]
    cases = (
        [("pressures", "the plant's")]
        if args.small
        else [(source, nominal) for nominal in NOMINALS for source in ("sensor", "pressures")]
    )
    grading = said("grading", lambda: [graded(*case) for case in cases])
    worst = max(max(h["drift_rad"].values()) for h in held)
    result = {
        "held": held,
        "largest_drift_rad": worst,
        "press": press,
        "presses": presses,
        "grading": grading,
    }
    args.json.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    print(f"largest drift {worst * 1e3:.3f} mrad over {len(held)} poses")
    for ground, row in presses.items():
        print(
            f"press on {ground} (K_f K_e/K_d {row['force_loop_gain']:g}): "
            f"{row['settled_mean_n']:.1f} N settled, static balance "
            f"{row['static_balance_n']:.1f} N ({row['relative_error']:+.1e}), spread "
            f"{row['settled_std_n']:.2f} N"
        )
    for row in grading:
        print(
            f"grading, {row['force_source']}, nominal {row['nominal']}: "
            f"{row['rms_error_share']:.2%} RMS, {row['peak_error_share']:.2%} peak"
        )


if __name__ == "__main__":
    main()
