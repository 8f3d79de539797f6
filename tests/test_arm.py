"""The arm under the paper's impedance controller for N joints: the nominal rigid-body model
and the wrist sensor against MuJoCo, the feed-forward holding the arm, the task-space
contact against the impedance's static balance, Cartesian tracking against the impedance's
own response, a payload the controller does not know of, the scenes, the run description,
the CLI, and every refusal."""

from __future__ import annotations

import dataclasses
import json
import math

import mujoco
import numpy as np
import pytest

from hydromj.arm_spec import ArmSpec
from hydromj.cli import main
from hydromj.control.arm_controller import ArmLoopGains, loop_gains_for, settled_contact_force
from hydromj.control.feedback import FeedbackGains
from hydromj.control.reduced_model import valve_load_flow
from hydromj.control.task_space import KinematicsParams, damped_inverse
from hydromj.errors import ParameterError, SceneError
from hydromj.hydraulics.spool_valve import valve_flows
from hydromj.logging.readback import read_rrd
from hydromj.resources import MODELS_DIR, SCENES_DIR
from hydromj.sim.arm_model import NominalArm
from hydromj.sim.arm_run import ArmRun, pose_trace, wrench_trace
from hydromj.sim.arm_scene import load_arm_scene
from hydromj.sim.joint_model import joint_reduced_model
from hydromj.sim.mechanics import nominal_reduced_model
from hydromj.sim.scene import load_scene

JOINTS = ("shoulder", "elbow", "wrist")
DISPLACEMENTS = np.array([1e-5, 5e-6, 1.7e-6])  # the arm's vanes [m^3/rad], its model card
HOME = (-0.5678, 0.8828, -0.3149)  # the arm scenes' start: the tip at (0.50, 0.80), level


def _run(scene: str, **changes) -> tuple[ArmRun, dict]:
    spec = ArmSpec(scene).with_changes({k.replace("__", "."): str(v) for k, v in changes.items()})
    run = spec.build()
    return run, run.run().traces


def _window(traces, name, start_s, end_s) -> np.ndarray:
    t = traces["time_s"]
    return traces[name][(t >= start_s) & (t < end_s)]


# --- the controller's models against MuJoCo's and the circuit's ------------------------------


def test_the_loop_gains_are_the_papers_elbow_gains_in_loop_terms():
    """The paper's K_p = 7 A/rad, K_v = 0.2 A·s/rad, K_pl = 0.0003 A/psi on the SARCOS
    elbow's jet-pipe valve and vane are the loop gains ArmLoopGains quotes (55 1/s, 1.572,
    3.42e-7 rad/(s·Pa), to 1e-3), and those loop gains give the paper's currents back."""
    elbow = nominal_reduced_model(load_scene("torsional_wall"))
    paper = FeedbackGains()
    per_amp = elbow.flow_gain_m3_s_a_sqrt_pa * math.sqrt(elbow.pressure_drop_pa)
    scale = per_amp / elbow.displacement_m3_per_rad
    assert paper.kp_a_per_rad * scale == pytest.approx(55.0, rel=1e-3)
    assert paper.kv_a_s_per_rad * scale == pytest.approx(1.572, rel=1e-3)
    assert paper.kpl_a_per_pa * scale == pytest.approx(3.42e-7, rel=1e-3)
    back = loop_gains_for(elbow, 55.0, 1.572, 3.42e-7, 1.0)
    assert back.kp_a_per_rad == pytest.approx(7.0, rel=1e-3)
    assert back.kv_a_s_per_rad == pytest.approx(0.2, rel=1e-3)
    assert back.kpl_a_per_pa == pytest.approx(paper.kpl_a_per_pa, rel=1e-3)
    assert ArmLoopGains().pressure_gain_rad_s_pa == pytest.approx(3.42e-7)


@pytest.mark.parametrize("load_bar", [-120.0, -40.0, 0.0, 60.0, 150.0])
@pytest.mark.parametrize("share", [-0.8, 0.3, 1.0])
def test_a_joints_reduced_valve_is_the_circuits_spool_valve(load_bar, share):
    """The reduced model's ideal valve, ``K i/i_r sqrt((ΔP - P_L)/2)``, against the circuit's
    4-way spool valve at the same current with the chambers at ``P_S + P_R`` together (a
    vane's steady flow): the load flow to 2e-3 (the truth adds the lands' laminar leakage
    and the orifice law's laminar root below 0.1 bar)."""
    arm = load_arm_scene("arm_wall_press")
    branch = arm.circuit.circuit.branches[0]
    supply = arm.circuit.circuit.supply
    model = joint_reduced_model(branch, supply, 1.0)
    valve = branch.valve
    load = load_bar * 1e5
    ps, pr = supply.supply_pressure_pa, supply.return_pressure_pa
    pa, pb = 0.5 * (ps + pr + load), 0.5 * (ps + pr - load)
    p_to_a, a_to_t, p_to_b, b_to_t = valve_flows(
        share,
        ps,
        pr,
        pa,
        pb,
        valve.flow_gain,
        valve.lap_fraction,
        valve.land_leakage_m3_s_pa,
        supply.laminar_transition_pa,
    )
    truth = 0.5 * ((p_to_a - a_to_t) + (b_to_t - p_to_b))
    current = share * valve.rated_current_a
    reduced = valve_load_flow(model, current, load) - model.leakage_m3_per_s_pa * load
    reduced += branch.actuator.leakage_m3_per_s_pa * load  # R_v's valve share: the lands'
    assert reduced == pytest.approx(truth, rel=2e-3, abs=1e-9)


def test_the_nominal_models_inverse_dynamics_and_jacobian_are_mujocos():
    """At five poses: ``mj_inverse`` on the nominal copy at rest is the plant's
    ``qfrc_bias`` (1e-12 N·m); moving, M(q) a + c + g + damping against ``mj_fullM``,
    ``qfrc_bias`` and the joints' damping (1e-9); the task Jacobian against central
    differences of the task pose (1e-7)."""
    arm = load_arm_scene("arm_wall_press")
    nominal = NominalArm(arm)
    model = arm.model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, 3)
        v = rng.uniform(-2.0, 2.0, 3)
        a = rng.uniform(-5.0, 5.0, 3)
        data.qpos[:], data.qvel[:] = q, v
        mujoco.mj_forward(model, data)
        full = np.zeros((3, 3))
        mujoco.mj_fullM(model, data, full)
        expected = full @ a + data.qfrc_bias + model.dof_damping * v
        assert np.allclose(nominal.inverse_dynamics(q, v, a), expected, atol=1e-9)
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        held = nominal.inverse_dynamics(q, np.zeros(3), np.zeros(3))
        assert np.allclose(held, data.qfrc_bias, atol=1e-12)
        numeric = np.zeros((3, 3))
        for k in range(3):
            step = np.zeros(3)
            step[k] = 1e-6
            numeric[:, k] = (nominal.task_pose(q + step) - nominal.task_pose(q - step)) / 2e-6
        assert np.allclose(nominal.task_jacobian(q), numeric, atol=1e-7)


def test_the_inverse_kinematics_meets_the_pose_and_stays_finite_when_singular():
    """From one tick's answer to the next (1 mm away) the damped Newton steps meet the task
    pose to 1e-10 m; at the outstretched, singular arm the damped inverse stays bounded (its
    largest gain under 1/λ_max) where the plain inverse does not exist."""
    arm = load_arm_scene("arm_reach")
    nominal = NominalArm(arm)
    params = KinematicsParams()
    q = np.array(HOME)
    target = nominal.task_pose(q) + np.array([1e-3, -1e-3, 2e-3])
    solved = nominal.solve_pose(target, q, params)
    assert np.abs(nominal.task_pose(solved) - target).max() < 1e-10
    stretched = np.array([0.7854, -0.7854, 0.0])  # the upper arm, forearm and hand in a line
    jacobian = nominal.task_jacobian(stretched)
    scaled = jacobian * np.array([1.0, 1.0, params.orientation_length_m])[:, None]
    assert np.linalg.svd(scaled, compute_uv=False)[-1] < 1e-9  # singular
    inverse = damped_inverse(jacobian, params)
    assert np.all(np.isfinite(inverse))
    scaled_inverse = inverse / np.array([1.0, 1.0, params.orientation_length_m])[None, :]
    assert np.linalg.norm(scaled_inverse, 2) <= 1.0 / params.damping_m + 1e-9


def test_the_wrench_read_from_the_wrist_sensor_is_the_contact_force():
    """Pressed on the wall (20 N asked, settled): the wrench the controller reads from the
    wrist's force/torque sensor and the tool's accelerometer against MuJoCo's own contact
    force on the tip, to 0.1 % (the sensor's one-step lag at rest, and the tool's spin)."""
    run = ArmSpec("arm_wall_press").with_changes({"run.duration_s": "2.0"}).build()
    run.run()
    model, data = run.plant.model, run.plant.data
    assert data.ncon == 1
    frame_force = np.zeros(6)
    mujoco.mj_contactForce(model, data, 0, frame_force)
    frame = data.contact[0].frame.reshape(3, 3)
    world = frame.T @ frame_force[:3]
    tool = run.arm.tool_body
    on_tool = world if model.geom_bodyid[data.contact[0].geom2] == tool else -world
    wrench = run.measurement().wrench
    assert wrench[0] == pytest.approx(on_tool[0], rel=1e-3)
    assert abs(wrench[1] - on_tool[2]) < 1e-3 * abs(on_tool[0])


def test_the_tools_spin_is_taken_out_of_the_wrench_it_reads(tmp_path):
    """The square in joint space, free space: with the tool's ``frameangacc`` the wrench the
    controller reads is rounding (under 1e-9 N and N·m); declared without it, the spin of the
    tool (1e-3 kg·m², its wrist ringing on its flexible shaft) reads as a moment from outside
    (over 0.03 N·m; measured 0.074), which the joint filters turn into path error (measured:
    the tip 1.03 mm off in z against 0.44 mm with the sensor)."""
    text = (SCENES_DIR / "arm_reach.xml").read_text()
    full = "tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"
    assert full in text
    without = tmp_path / "arm_reach.xml"
    without.write_text(
        text.replace(full, full.rsplit(" ", 1)[0]).replace(
            'file="../models/', f'file="{SCENES_DIR.parent / "models"}/'
        )
    )
    errors = {}
    for name, path in (("with", "arm_reach"), ("without", str(without))):
        run, traces = _run(path, controller__space="joint", run__duration_s=0.4)
        moment = np.abs(traces[wrench_trace("pitch")]).max()
        force = max(np.abs(traces[wrench_trace(axis)]).max() for axis in ("x", "z"))
        error = traces[pose_trace("z")] - traces[pose_trace("z", "desired")]
        errors[name] = np.abs(error).max()
        if name == "with":
            assert run.arm.angular_acceleration_adr >= 0
            assert moment < 1e-9 and force < 1e-9
        else:
            assert run.arm.angular_acceleration_adr == -1
            assert moment > 0.03
    assert errors["without"] > 1.5 * errors["with"]


# --- the feed-forward holds; the task-space contact; tracking -------------------------------


def _arm_at(tmp_path, pose) -> str:
    """arm_reach started at ``pose`` (its home keyframe moved)."""
    text = (SCENES_DIR / "arm_reach.xml").read_text()
    text = text.replace('qpos="-0.5678 0.8828 -0.3149"', f'qpos="{" ".join(map(str, pose))}"')
    text = text.replace('file="../models/', f'file="{SCENES_DIR.parent / "models"}/')
    path = tmp_path / f"arm_{abs(hash(pose))}.xml"
    path.write_text(text)
    return str(path)


POSES = [HOME, (0.0, 0.0, 0.0), (-1.0, 1.1, 0.9), (0.6, -0.9, 0.4), (-0.3, 0.2, -1.0)]


@pytest.mark.parametrize("pose", POSES)
def test_the_feed_forward_alone_holds_the_arm_still(tmp_path, pose):
    """Held still in joint space (each joint's path its pose) with the feedback off and
    K_f = 0: the load pressure the
    feed-forward asks at the first tick times D_v is MuJoCo's ``qfrc_bias`` at the pose
    (to 1e-9 N·m; measured 1e-12, rounding: before the tool's ``frameangacc``, the sensor's
    reading of the tool's spin put 0.05 N·m in the first step), and in 1 s the arm drifts
    less than 1 mrad (measured 0.12-0.13 on its flexible shafts): what the position feedback
    would answer to that is under 0.1 % of the valves' rated current."""
    scene = _arm_at(tmp_path, pose)
    run, traces = _run(
        scene,
        joint__shoulder=f"0 {pose[0]}",  # held (else the joints would follow the square)
        joint__elbow=f"0 {pose[1]}",
        joint__wrist=f"0 {pose[2]}",
        controller__space="joint",
        controller__joint__torque_gain=0,
        controller__feedback__position_gain_1_s=0,
        controller__feedback__pressure_gain_rad_s_pa=0,
        run__duration_s=1.0,
    )
    model = run.plant.model
    data = mujoco.MjData(model)
    data.qpos[:] = pose
    mujoco.mj_forward(model, data)
    asked = np.array([traces[f"load_pressure/{j}/reference_pa"][0] for j in JOINTS])
    assert np.allclose(asked * DISPLACEMENTS, data.qfrc_bias, rtol=0.0, atol=1e-9)
    kp = ArmLoopGains().for_joint
    for k, j in enumerate(JOINTS):
        q = traces[f"joint/{j}/actual_rad"]
        drift = np.abs(q - pose[k]).max()
        assert drift < 1e-3, j
        gain = kp(run.joint_models[k], 0.01).kp_a_per_rad
        assert gain * drift < 1e-3 * 0.01, j


def _settled_force(run, k_f, k_e, x_d, x_wall, f_d, normal=1.0) -> float:
    """Eq. 19's rest against a surface of stiffness ``K_e`` met at ``x_wall`` (the force it
    applies to the tool along the axis): ``K_d (x - x_d) = K_f (F_e + F_d)``, ``F_e = K_e
    (x_wall - x)``, by the library's :func:`settled_contact_force`."""
    axis = dataclasses.replace(run.controller.task_impedance.axes()[0], torque_gain=k_f)
    return settled_contact_force(axis, k_e, x_wall, x_d, f_d, normal)


@pytest.mark.parametrize("force_gain, stiffness", [(1.0, 1e4), (2.0, 1e4), (1.0, 3e4)])
def test_the_settled_wall_force_meets_the_task_impedances_static_balance(force_gain, stiffness):
    """Pressing the wall with 20 N asked, 5 mm past it, settled (1.9-2.25 s): the force the
    wrist sensor reads against eq. 19's static balance in Cartesian form with the wall's
    stated stiffness, within 2 % (the issue's bound; measured 0.01 % at K_f = 1)."""
    run, traces = _run(
        "arm_wall_press",
        controller__task__force_gain=force_gain,
        surface__stiffness_n_m=stiffness,
        run__duration_s=2.3,
    )
    expected = _settled_force(run, force_gain, stiffness, 0.595, 0.59, 20.0)
    x = (4900.0 * 0.595 + force_gain * stiffness * 0.59 + force_gain * 20.0) / (
        4900.0 + force_gain * stiffness
    )
    assert expected == pytest.approx(stiffness * (0.59 - x), rel=1e-12)  # the balance by hand
    settled = _window(traces, wrench_trace("x"), 1.9, 2.25)
    assert settled.mean() == pytest.approx(expected, rel=0.02)
    assert settled.std() < 0.01 * abs(expected)


def test_the_table_wipe_holds_its_normal_force_while_it_wipes():
    """Wiping 18 cm along the table with 15 N asked down: the table's push on the tool stays
    within 10 % of the static balance (26.5 N; measured within 5 %) from the first settled
    moment to the end of the wipe, the tool on the table throughout, and the path along the
    table followed to 1 mm of the impedance's."""
    run, traces = _run("arm_table_wipe")
    expected = _settled_force(run, 1.0, 1e4, 0.705, 0.71, -15.0, normal=-1.0)
    assert expected == pytest.approx(26.5, abs=0.1)
    normal = _window(traces, wrench_trace("z"), 1.0, 2.45)  # the table pushes up: F_z > 0
    assert np.abs(normal - expected).max() < 0.1 * expected
    along = _window(traces, pose_trace("x"), 1.0, 2.45)
    reference = _window(traces, pose_trace("x", "impedance"), 1.0, 2.45)
    assert np.ptp(along) > 0.17
    assert np.abs(along - reference).max() < 1e-3


def test_the_wall_taps_make_and_break_contact_four_times():
    """Four taps: the contact made and lost four times (a force above 1 N, then none), each
    press peaking between 20 and 80 N, nothing between the taps."""
    _, traces = _run("arm_wall_taps")
    pressing = -traces[wrench_trace("x")] > 1.0
    onsets = np.flatnonzero(pressing[1:] & ~pressing[:-1])
    releases = np.flatnonzero(~pressing[1:] & pressing[:-1])
    assert len(onsets) == 4 and len(releases) == 4
    for start, end in zip(onsets, releases, strict=True):
        peak = -traces[wrench_trace("x")][start : end + 1].min()
        assert 20.0 < peak < 80.0
    assert np.abs(_window(traces, wrench_trace("x"), 2.4, 3.0)).max() < 1e-9


def test_free_space_tracking_of_a_cartesian_square():
    """The tip round a 10 cm square (0.5 s a side, 0.375 m/s at most): in free space eq. 19
    driven by the desired path's own derivatives is the desired path, ``(M s² + B s + K) /
    (M s² + B s + K) = 1``, so the impedance trajectory is the path but for the controller's
    hold of its input over each 1 ms tick (at most half a tick's travel, 0.19 mm; bound
    0.25 mm), and the tip follows that trajectory to 1 mm (measured 0.45 mm in x, 0.61 mm
    in z), level to 2 mrad."""
    run, traces = _run("arm_reach")
    speeds = []
    for axis in ("x", "z"):
        desired = traces[pose_trace(axis, "desired")]
        impedance = traces[pose_trace(axis, "impedance")]
        speeds.append(np.abs(np.gradient(desired, traces["time_s"])).max())
        assert np.abs(impedance - desired).max() < 0.25e-3, axis
        error = traces[pose_trace(axis)] - impedance
        assert np.abs(error).max() < 1e-3, axis
    assert max(speeds) * 0.5 * run.period_s < 0.25e-3  # the bound is above half a tick's travel
    pitch = traces[pose_trace("pitch")] - traces[pose_trace("pitch", "impedance")]
    assert np.abs(pitch).max() < 2e-3


def test_a_payload_the_controller_does_not_know_of():
    """A 2 kg payload at the tool's centre of mass, in the plant only. Without force
    feedback (K_f = 0) the arm still holds its path and settles, and the wrist sensor reads
    the payload's weight as a force from outside (19.6 N down, 1 %). With K_f = 1 the task
    impedance yields to that weight as to any force: the tip sags ``m g / K_d`` = 4.0 mm
    (10 %, averaged over the last second: the force loop, which sees the payload's inertia
    too, limit-cycles there, ±13 N on the sensor measured; bounded under 30 N)."""
    weight = 2.0 * 9.81
    _, calm = _run("arm_reach", payload__mass_kg=2.0, controller__task__force_gain=0)
    assert calm[wrench_trace("z")][-1] == pytest.approx(-weight, rel=0.01)
    assert np.abs(_window(calm, wrench_trace("z"), 2.5, 3.0) + weight).max() < 0.01 * weight
    run, yielding = _run("arm_reach", payload__mass_kg=2.0)
    sag = _window(yielding, pose_trace("z"), 2.0, 3.0) - _window(
        yielding, pose_trace("z", "desired"), 2.0, 3.0
    )
    assert sag.mean() == pytest.approx(
        -weight / run.controller.task_impedance.stiffness_n_m, rel=0.1
    )
    assert np.abs(_window(yielding, wrench_trace("z"), 2.0, 3.0) + weight).max() < 30.0


# --- the scenes, the run description, the CLI, the refusals --------------------------------


def test_every_arm_scene_runs_from_the_cli_and_its_recording_holds_the_arm(tmp_path, capsys):
    out = tmp_path / "press.rrd"
    assert main(["run", "arm_wall_press", "--duration", "0.5", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "impedance control in task space" in printed and "task point" in printed
    recording = read_rrd(out)
    for entity in (
        "/task/pose/actual_x_m",
        "/task/pose/impedance_z_m",
        "/task/force/wrench_x_n",
        "/joint/elbow/impedance_rad",
        "/load_pressure/shoulder/reference_pa",
        "/current/wrist/applied_a",
        "/sensor/wrist_force/0",
        "/world/markers/task_actual",  # the task point and its references in the 3D view
        "/world/markers/task_impedance",
        "/world/markers/task_desired",
    ):
        assert len(recording[entity]["time_s"]) == 500, entity
    marker = recording["/world/markers/task_actual"]["Points3D:positions"]
    plotted = np.ravel(recording["/task/pose/actual_x_m"]["Scalars:scalars"])
    assert np.allclose(marker[:, 0], plotted, atol=1e-6)  # Rerun's points are float32
    assert main(["scenes"]) == 0
    listed = capsys.readouterr().out
    for scene in ("arm_wall_press", "arm_table_wipe", "arm_wall_taps", "arm_reach"):
        assert scene in listed


def test_the_arms_run_description_round_trips_and_its_table_names_the_controller(capsys):
    import json

    changes = {
        "controller.space": "joint",
        "controller.task.force_gain": "2",
        "controller.feedback.position_gain_1_s": "20",
        "force.x": "0 0 1 10",
        "joint.elbow": "0 0.8 1 0.9",
        "payload.mass_kg": "0.5",
        "surface.stiffness_n_m": "2e4",
        "nominal.mass_scale": "1.1",
        "hydraulics.wrist.vane.coulomb_friction_nm": "0.5",
    }
    spec = ArmSpec("arm_wall_press").with_changes(changes)
    again = ArmSpec.from_json(spec.to_json())
    assert again == spec and again.key() == spec.key()
    assert spec.value("surface.stiffness_n_m") == 2e4 and spec.value("controller.space") == "joint"
    assert main(["spec", "arm_wall_press", "--set", "payload.mass_kg=0.5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["kind"] == "arm" and data["payload"]["mass_kg"] == 0.5
    assert main(["params", "arm_wall_press"]) == 0
    table = capsys.readouterr().out
    assert "--set controller.task.*" in table and "rotational_stiffness_nm_rad" in table


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"controller.space": "cartesian"}, "controller.space 'cartesian' unknown"),
        ({"controller.task.force_gain": "-1"}, "force_gain = -1.0 is outside"),
        ({"controller.joint.stiffness_nm_rad": "nan"}, "stiffness_nm_rad = nan is outside"),
        ({"force.y": "0 1"}, "unknown axis 'y'"),
        ({"task.x": "0 0.5 0 0.6"}, "times must start at 0 or later and rise"),
        ({"servo.angle_gain_a_per_rad": "1"}, "not position servos"),
        ({"surface.stiffness_n_m": "0"}, "stiffness_n_m = 0.0 is outside"),
        ({"payload.mass_kg": "-1"}, "mass_kg = -1.0 is outside"),
        (
            {"controller.bogus.x": "1"},
            "controller.space, controller.variant, controller.force_source, controller.joint",
        ),
        ({"controller.variant": "fast"}, "controller.variant .fast. unknown"),
    ],
)
def test_an_arms_bad_settings_are_refused_by_name(changes, match):
    with pytest.raises(ParameterError, match=match):
        ArmSpec("arm_wall_press").with_changes(changes)


def test_waypoints_for_an_unknown_joint_are_refused():
    with pytest.raises(ParameterError, match="joint waypoints for knee: unknown"):
        ArmSpec("arm_wall_press").with_changes({"joint.knee": "0 0.1"}).build()


@pytest.mark.parametrize(
    "old, new, match",
    [
        (
            'data="tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"',
            'data="tool_tip wrist_force"',
            "must give",
        ),
        (
            'data="tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"',
            'data="nowhere wrist_force wrist_torque"',
            "no site named 'nowhere'",
        ),
        (
            'data="tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"',
            'data="tool_tip wrist_torque wrist_force"',
            "no force sensor named 'wrist_torque'",
        ),
        (
            'data="tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"',
            'data="tool_tip wrist_force wrist_torque wrist_force"',
            "no accelerometer sensor named 'wrist_force'",
        ),
        (
            'data="tool_tip wrist_force wrist_torque tool_acceleration tool_angular_acceleration"',
            'data="tool_tip wrist_force wrist_torque tool_acceleration tool_acceleration"',
            "no frameangacc sensor named 'tool_acceleration'",
        ),
        (
            '<text name="hydromj:arm:space" data="task"/>',
            '<text name="hydromj:arm:space" data="cart"/>',
            "'cart' unknown",
        ),
        (  # an axis the arm has not: dropped in silence
            '<text name="hydromj:arm:space" data="task"/>',
            '<text name="hydromj:arm:space" data="task"/><numeric name="hydromj:force:X" '
            'data="0 1"/>',
            'name="hydromj:force:X"> names nothing hydromj reads here',
        ),
        (
            '<text name="hydromj:surface" data="wall"/>',
            '<text name="hydromj:surface" data="door"/>',
            "no geom named 'door'",
        ),
        (
            '<numeric name="hydromj:surface:stiffness_n_m" data="1e4"/>',
            '<numeric name="hydromj:surface:stiffness_n_m" data="-5"/>',
            "stiffness_n_m = -5.0 is outside",
        ),
        (
            'size="0.1 0.3 0.3" condim="1"',
            'size="0.1 0.3 0.3" condim="3"',
            "condim 3; its stated stiffness holds only frictionless",
        ),
        (
            '<numeric name="hydromj:task:x" data="0 0.50 0.3',
            '<numeric name="hydromj:task:x" data="0.5 0.50 0.3',
            "times must start at 0 or later and rise",
        ),
    ],
)
def test_a_scene_that_lacks_what_the_arms_controller_needs_is_refused(tmp_path, old, new, match):
    text = (SCENES_DIR / "arm_wall_press.xml").read_text()
    assert old in text
    text = text.replace(old, new).replace(
        'file="../models/', f'file="{SCENES_DIR.parent / "models"}/'
    )
    path = tmp_path / "arm_wall_press.xml"
    path.write_text(text)
    with pytest.raises(SceneError, match=match):
        load_arm_scene(path)


def test_an_arm_with_a_hinge_off_the_pitch_plane_is_refused(tmp_path):
    model = (SCENES_DIR.parent / "models" / "sarcos_arm" / "arm.xml").read_text()
    old = '<joint name="wrist" type="hinge" axis="0 -1 0"'
    assert old in model
    (tmp_path / "arm.xml").write_text(
        model.replace(old, '<joint name="wrist" type="hinge" axis="1 0 0"')
    )
    scene = (
        (SCENES_DIR / "arm_wall_press.xml")
        .read_text()
        .replace('file="../models/sarcos_arm/', 'file="')
    )
    path = tmp_path / "scene.xml"
    path.write_text(scene)
    with pytest.raises(SceneError, match="the task space is the pitch plane; the hinge of 'wrist'"):
        load_arm_scene(path)


def test_with_the_other_joints_locked_the_arms_controller_is_the_elbows(tmp_path):
    """The shoulder and the wrist locked by equality constraints, the elbow moved along a
    path in joint space (K_f = 0 and no pressure feedback, where the two controllers' only
    designed difference, the pressure reference's acceleration, has no say): the elbow's own
    :class:`~hydromj.control.ImpedanceController`, its reduced model the locked arm's (the
    elbow's inertia from ``mj_fullM``, gravity ``W sin(q + c)`` fitted to MuJoCo's, the
    bearing's and the seals' damping), fed every tick's measurement of the arm's run, asks
    the very currents the arm's controller applied: 1e-12 A (measured 1e-15)."""
    from hydromj.control import ImpedanceController, Measurement
    from hydromj.control.trajectories import Setpoint
    from hydromj.control.waypoints import minimum_jerk_derivatives

    text = (SCENES_DIR / "arm_reach.xml").read_text()
    text = text.replace('file="../models/', f'file="{SCENES_DIR.parent / "models"}/')
    locks = (
        '  <equality>\n    <joint joint1="shoulder" polycoef="-0.5678 0 0 0 0"/>\n'
        '    <joint joint1="wrist" polycoef="-0.3149 0 0 0 0"/>\n  </equality>\n'
    )
    path = tmp_path / "locked.xml"
    path.write_text(text.replace("  <keyframe>", locks + "  <keyframe>"))
    spec = ArmSpec(str(path)).with_changes(
        {
            "controller.space": "joint",
            "joint.elbow": "0 0.8828 0.2 0.8828 0.7 0.4 1.2 0.8828",
            "controller.joint.torque_gain": "0",
            "controller.feedback.pressure_gain_rad_s_pa": "0",
            "run.duration_s": "1.5",
        }
    )
    run = spec.build()
    traces = run.run().traces
    assert np.ptp(traces["joint/elbow/actual_rad"]) > 0.45
    assert np.ptp(traces["joint/shoulder/actual_rad"]) < 1e-3
    nominal = run.nominal
    locked = np.array(HOME)

    def gravity(angle: float) -> float:
        return nominal.inverse_dynamics([locked[0], angle, locked[2]], np.zeros(3), np.zeros(3))[1]

    weight = math.hypot(gravity(0.0), gravity(math.pi / 2))
    offset = math.atan2(gravity(0.0), gravity(math.pi / 2))
    data = mujoco.MjData(nominal.model)
    data.qpos[:] = locked
    mujoco.mj_forward(nominal.model, data)
    full = np.zeros((3, 3))
    mujoco.mj_fullM(nominal.model, data, full)
    vane = run.joint_models[1]
    model = dataclasses.replace(
        vane,
        inertia_kg_m2=full[1, 1],
        damping_nm_s_rad=vane.damping_nm_s_rad + nominal.model.dof_damping[1],
        gravity_torque_nm=weight,
    )
    points = run.joint_waypoints["elbow"]

    def path_of(t: float) -> Setpoint:
        angle, rate, acceleration, jerk = minimum_jerk_derivatives(points, t)
        return Setpoint(angle + offset, rate, acceleration, jerk)

    elbow = ImpedanceController(
        path_of, model, run.controller.joint_impedance, run.controller.gains[1]
    )
    elbow.reset(run.period_s)
    names = [f"joint/{j}/actual_rad" for j in JOINTS]
    wrenches = [wrench_trace(a) for a in ("x", "z", "pitch")]
    differences = []
    for k in range(len(traces["time_s"])):  # each row the tick's start: what it measured
        q = np.array([traces[name][k] for name in names])
        rate = traces["velocity/elbow/actual_rad_s"][k]
        p1, p2 = traces["pressure/elbow/cap_pa"][k], traces["pressure/elbow/rod_pa"][k]
        wrench = np.array([traces[name][k] for name in wrenches])
        torque = (nominal.task_jacobian(q).T @ wrench)[1]
        out = elbow.update(Measurement(traces["time_s"][k], q[1] + offset, rate, p1, p2, torque))
        differences.append(out.current_a - traces["current/elbow/applied_a"][k])
    assert np.abs(differences).max() < 1e-12


# --- the arm's design rule -------------------------------------------------------------------


def _press(gain: float, stiffness: float) -> ArmSpec:
    return ArmSpec("arm_wall_press").with_changes(
        {
            "controller.task.force_gain": str(gain),
            "surface.stiffness_n_m": str(stiffness),
            "run.duration_s": "2.3",
        }
    )


def test_the_arms_design_rule_agrees_with_the_plant_either_side_of_its_edge():
    """The whole loop linearised at the pressed wall's settled contact: at K_f = 1 on 1e4 N/m
    smooth (its fixed point the plant's settled contact: the wrench to 1e-6), and the plant
    settles (its ripple under 1e-3 N); at K_f = 8 on 3e4 N/m unstable (a pole outside the
    unit circle, a growing mode near 50 Hz), and the plant limit-cycles, bouncing off the
    wall (its ripple over 10 N, the force back to zero each cycle)."""
    from hydromj.design.machine_loop import machine_loop_verdict

    smooth = machine_loop_verdict(_press(1.0, 1e4).build(), 2.25)
    assert smooth.state == "smooth" and smooth.spectral_radius < 1.0
    _, settled = _run("arm_wall_press", run__duration_s=2.3)
    force = _window(settled, wrench_trace("x"), 2.0, 2.25)
    assert smooth.wrench[0] == pytest.approx(force.mean(), rel=1e-6)
    assert force.std() < 1e-3
    rough = machine_loop_verdict(_press(8.0, 3e4).build(), 2.25)
    assert rough.state == "unstable" and rough.spectral_radius > 1.0
    assert rough.damping_ratio < 0 and 40.0 < rough.frequency_hz < 60.0
    traces = _press(8.0, 3e4).build().run().traces
    force = _window(traces, wrench_trace("x"), 2.0, 2.25)
    assert force.std() > 10.0 and force.max() > -1e-9


def test_an_arm_sweep_stores_its_metrics_and_the_rules_verdict(tmp_path, capsys):
    """``hydromj sweep`` over the pressed wall's K_f: a row per point with the plant's
    pressing force and ripple, its contacts and the rule's verdict, the two agreeing."""
    import pyarrow.parquet as pq

    args = ["sweep", "arm_wall_press", "--duration", "2.3", "--out", str(tmp_path)]
    assert main([*args, "--grid", "controller.task.force_gain=1,16"]) == 0
    assert "the design rule agrees on 2 of 2" in capsys.readouterr().out
    rows = pq.read_table(tmp_path / "results.parquet").to_pylist()
    assert [r["controller.task.force_gain"] for r in rows] == [1.0, 16.0]
    calm, rough = rows
    assert calm["rule"] == "smooth" and calm["oscillating"] is False and calm["contact_onsets"] == 1
    assert calm["pressing_force_n"] == pytest.approx(29.87, abs=0.01)
    assert rough["rule"] == "unstable" and rough["oscillating"] is True
    assert rough["contact_onsets"] > 10


def test_hydromj_design_judges_an_arms_pressing_or_where_it_holds_still(capsys):
    """At a pressing plateau's end where the arm presses; else, as a circuit's servos, where
    the run holds still, every path behind it (it refused the reach: "no pressing
    plateau"); a path that still moves at the run's end is refused by name."""
    assert main(["design", "arm_wall_press"]) == 0
    out = capsys.readouterr().out
    assert "full loop  smooth" in out and "F_x -29.87 N" in out
    assert main(["design", "arm_reach"]) == 0
    out = capsys.readouterr().out
    assert "held       at 3 s" in out and "full loop  smooth" in out
    assert main(["design", "arm_reach", "--set", "run.duration_s=2"]) == 2
    assert "waypoints move until" in capsys.readouterr().err
    # the wipe slides along the table under its held force: no fixed point, a verdict (exit 1)
    assert main(["design", "arm_table_wipe", "--json"]) == 1
    report = json.loads(capsys.readouterr().out)["full_loop"]
    assert report["state"] == "infeasible" and "finds no settled contact" in report["reason"]


@pytest.mark.parametrize(
    "flags",
    [
        ["--torque-gain", "16", "--env-stiffness", "1e5"],
        ["--inertia", "1"],
        ["--damping", "3"],
        ["--lb-in"],
    ],
)
def test_an_arms_design_refuses_the_elbows_flags(flags, capsys):
    """Asked for K_f 16 on 1e5 N/m, it judged the scene's own point and said "full loop
    smooth" with exit 0, where the same point through --set has no settled contact."""
    assert main(["design", "arm_wall_press", *flags]) == 2
    err = capsys.readouterr().err
    assert flags[0] in err and "--set" in err and err.count("\n") == 1


def test_an_arms_design_gives_json_and_exits_by_its_verdict(capsys):
    assert main(["design", "arm_wall_press", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["full_loop"]["state"] == "smooth" and report["scene"] == "arm_wall_press"
    assert len(report["full_loop"]["wrench"]) == 3
    ringing = ["--set", "controller.space=joint", "--set", "controller.joint.torque_gain=50"]
    assert main(["design", "arm_wall_press", *ringing]) == 1  # unstable (the test above)
    assert "full loop  unstable" in capsys.readouterr().out


def test_joint_space_follows_a_task_path_and_the_rule_judges_it():
    """``controller.space=joint`` on a scene whose path is in task space: the joints follow
    that path by inverse kinematics, as closely as the task-space run (the square to 1 mm);
    pressing the wall with the paper's joint K_f = 50 the rule calls the contact unstable and
    the plant rings, with K_f = 1 smooth and settled."""
    from hydromj.design.machine_loop import machine_loop_verdict

    run, traces = _run("arm_reach", controller__space="joint")
    assert run.joints_follow_task
    for axis in ("x", "z"):
        error = traces[pose_trace(axis)] - traces[pose_trace(axis, "desired")]
        assert np.abs(error).max() < 1e-3, axis
    for gain, state in ((50.0, "unstable"), (1.0, "smooth")):
        spec = ArmSpec("arm_wall_press").with_changes(
            {
                "controller.space": "joint",
                "controller.joint.torque_gain": str(gain),
                "run.duration_s": "2.3",
            }
        )
        assert machine_loop_verdict(spec.build(), 2.25).state == state
        force = _window(spec.build().run().traces, wrench_trace("x"), 2.0, 2.25)
        assert (force.std() > 1.0) == (state == "unstable")


def test_a_reference_beyond_the_arms_reach_is_refused_or_stops_the_run(tmp_path, capsys):
    """Before any step: a task path out of the arm's reach (to x = 0.9 m, 18 cm beyond; the
    path checked along its minimum-jerk segments, every 10 ticks) and a joint waypoint
    beyond a vane's travel are refused by name. During a run: asking 5000 N of
    the wall drives the task impedance's trajectory out of the workspace, and the run stops
    there, naming it, its recording kept (before, the joints' references wound round 44 turns
    and the run ended with exit 0)."""
    with pytest.raises(ParameterError, match=r"the task path at t = .* is out of the arm's reach"):
        ArmSpec("arm_wall_press").with_changes({"task.x": "0 0.5 1 0.9"}).build()
    with pytest.raises(ParameterError, match=r"joint waypoints of 'elbow': 1.5 rad is outside"):
        ArmSpec("arm_reach").with_changes(
            {"controller.space": "joint", "joint.elbow": "0 0.88 1 1.5"}
        ).build()
    out = tmp_path / "far.rrd"
    args = ["run", "arm_wall_press", "--set", "force.x=0 0 0.5 5000", "--out", str(out)]
    assert main([*args, "--duration", "1"]) == 2
    err = capsys.readouterr().err
    assert "the task impedance's trajectory left the arm's reach" in err and "ticks kept" in err
    kept = read_rrd(out)["/task/pose/actual_x_m"]["time_s"]
    assert 100 < len(kept) < 1000


def test_the_contact_robust_variant_widens_where_the_arms_contact_is_smooth():
    """The elbow's contact-robust variant on every filter of the arm (the feed-forward's
    motion driven by a slow low-pass of the force): K_f = 8 on 2e4 N/m, where the paper's
    variant limit-cycles (ripple 24 N) and the rule calls it unstable, settles (ripple under
    0.01 N; measured 1.7e-3) and the rule calls it smooth; its settled force is the same
    static balance, to 0.1 % (the issue's bound is 2 %; measured 0.016 %, its contact mode
    settling slower than the paper's variant's). On 3e4 N/m, with the flexible shafts, both
    variants ring (the robust one by 2.5 N)."""
    from hydromj.design.machine_loop import machine_loop_verdict

    paper = machine_loop_verdict(_press(8.0, 2e4).build(), 2.25)
    assert paper.state == "unstable"
    spec = _press(8.0, 2e4).with_changes({"controller.variant": "robust"})
    assert spec.value("controller.variant") == "robust"
    assert machine_loop_verdict(spec.build(), 2.25).state == "smooth"
    run = spec.build()
    force = _window(run.run().traces, wrench_trace("x"), 2.0, 2.25)
    assert force.std() < 0.01
    expected = _settled_force(run, 8.0, 2e4, 0.595, 0.59, 20.0)
    assert force.mean() == pytest.approx(expected, rel=1e-3)


def test_a_nominal_model_heavier_than_the_plant():
    """The controller believes the arm 20 % heavier than it is (``nominal.mass_scale=1.2``),
    held on the square's start after it: the pressure its feed-forward asks exceeds what the
    vanes hold by the belief's error, ``(g_nom(q_I) - Jᵀ W - g(q)) / D_v`` (1e-3, the
    rates left at the end; measured 1e-4;
    the wrist sensor, compensated for a tool 20 % heavier, reads 0.2 kg of weight as a push
    up, 1.962 N, which takes the tool's share back out), and the static pressure feedback
    holds the joints off their references against it; the washout (2 Hz) lets the position
    feedback take them back, to under a third of that offset in 4 s."""
    from hydromj.sim.arm_model import NominalArm

    offsets = {}
    for washout in (0.0, 2.0):
        run, traces = _run(
            "arm_reach",
            nominal__mass_scale=1.2,
            controller__feedback__pressure_washout_hz=washout,
            run__duration_s=4.0,
        )
        q = np.array([traces[f"joint/{j}/actual_rad"][-1] for j in JOINTS])
        q_ref = np.array([traces[f"joint/{j}/impedance_rad"][-1] for j in JOINTS])
        wrench = np.array([traces[wrench_trace(a)][-1] for a in ("x", "z", "pitch")])
        offsets[washout] = abs(
            traces[pose_trace("z")][-1] - traces[pose_trace("z", "impedance")][-1]
        )
        if washout:
            continue
        assert wrench[1] == pytest.approx(0.2 * 1.0 * 9.81, rel=1e-3)
        exact = NominalArm(run.arm)
        zero = np.zeros(3)
        believed = run.nominal.inverse_dynamics(q_ref, zero, zero)
        error = (
            believed
            - run.nominal.task_jacobian(q).T @ wrench
            - exact.inverse_dynamics(q, zero, zero)
        )
        asked = np.array([traces[f"load_pressure/{j}/reference_pa"][-1] for j in JOINTS])
        held = np.array([traces[f"load_pressure/{j}/actual_pa"][-1] for j in JOINTS])
        assert np.allclose(asked - held, error / DISPLACEMENTS, rtol=1e-3)
    assert offsets[0.0] > 2e-3
    assert offsets[2.0] < offsets[0.0] / 3


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (  # read -10.03 N where the tip was 4.77 mm into a 1e4 N/m wall (47.7 N)
            '<force name="wrist_force" site="flange"/>',
            '<force name="wrist_force" site="flange" cutoff="10"/>',
            "'wrist_force' has cutoff=10: MuJoCo clips its reading",
        ),
        (  # moved z by 7.6 mm
            '<accelerometer name="tool_acceleration" site="tool_com"/>',
            '<accelerometer name="tool_acceleration" site="tool_com" cutoff="5"/>',
            "'tool_acceleration' has cutoff=5",
        ),
        (  # read 22.05 N where the wall pushed 45.8 N: the wrist vane's torque with it
            '<site name="flange" pos="0 0 0" size="0.01"/>',
            "",
            "sits on body 'hand', which its own joint 'wrist' turns",
        ),
    ],
)
def test_a_wrist_sensor_that_would_misread_the_wrench_is_refused(tmp_path, old, new, match):
    model = (MODELS_DIR / "sarcos_arm" / "arm.xml").read_text()
    assert old in model
    model = model.replace(old, new)
    if not new:  # the flange moved onto the hand, which the wrist turns
        hand = '<body name="hand" pos="0.3 0 0">'
        model = model.replace(hand, f'{hand}<site name="flange" pos="0.05 0 0" size="0.01"/>')
    (tmp_path / "arm.xml").write_text(model)
    scene = (SCENES_DIR / "arm_wall_press.xml").read_text()
    scene = scene.replace('file="../models/sarcos_arm/arm.xml"', 'file="arm.xml"')
    path = tmp_path / "arm_wall_press.xml"
    path.write_text(scene)
    with pytest.raises(SceneError, match=match):
        load_arm_scene(path)


def test_a_sweeps_rule_judges_an_arm_where_hydromj_design_does():
    """The sweep's rule columns judged an arm at a pressing plateau only (the reach: empty,
    where ``hydromj design arm_reach`` gives smooth); both now take the plateau's end, else
    where the run holds still, and leave a run whose path still moves at its end unjudged."""
    from hydromj.study.rule_columns import rule_metrics

    assert rule_metrics(ArmSpec("arm_reach").build)["rule"] == "smooth"
    moving = ArmSpec("arm_reach").with_changes({"run.duration_s": "2"})
    assert rule_metrics(moving.build)["rule"] == ""


def test_servos_on_an_arms_scene_from_its_description(tmp_path, capsys):
    """``controller=servos`` on an arm's scene: the circuit's description of the same scene,
    run, supply and hydraulics, position servos on every joint (``servo.*`` and
    ``waypoints.*`` then taken). The elbow, asked 0.1 rad in 1 s at 0.05 A/rad, follows its
    minimum-jerk reference to 3.4 mrad as measured (bound 1.5x) in the compiled loop and
    ends within 5 mrad of it (a proportional servo on a leaky vane under gravity droops:
    1.4 mrad measured); ``hydromj spec`` writes it as a circuit's file and the arm's scene
    takes that file back; ``servo.*`` before it, and any other controller, are refused by
    name."""
    from hydromj.descriptions import describe

    changes = {
        "run.duration_s": "1.5",
        "supply.relief_cracking_pressure_pa": "2.2e7",
        "hydraulics.elbow.valve.rated_current_a": "0.012",
        "controller": "servos",
        "servo.angle_gain_a_per_rad": "0.05",
    }
    spec = describe("arm_wall_press", changes)
    assert type(spec).__name__ == "MachineSpec" and spec.scene == "arm_wall_press"
    assert spec.value("controller") == "servos" and spec.duration_s == 1.5
    assert spec.value("supply.relief_cracking_pressure_pa") == 2.2e7
    assert spec.value("hydraulics.elbow.valve.rated_current_a") == 0.012
    with spec.build() as run:
        start = float(dict(zip(run.cylinders, run.plant.extensions_m(), strict=True))["elbow"])
    spec = spec.with_changes({"waypoints.elbow": f"0 {start!r} 1.0 {start + 0.1!r}"})
    with spec.build() as run:
        assert run.compiled_loop and run.control_words() == "position servos"
        result = run.run()
    error = result["position/elbow/actual_rad"] - result["position/elbow/reference_rad"]
    assert np.abs(error).max() < 1.5 * 3.4e-3
    assert abs(result["position/elbow/actual_rad"][-1] - (start + 0.1)) < 5e-3
    path = tmp_path / "servos.toml"
    assert main(["spec", "arm_wall_press", "--set", "controller=servos"]) == 0
    path.write_text(capsys.readouterr().out, encoding="utf-8")
    assert 'kind = "circuit"' in path.read_text(encoding="utf-8")
    out = tmp_path / "servos.rrd"
    args = ["run", "arm_wall_press", "--spec", str(path), "--duration", "0.1", "--out", str(out)]
    assert main(args) == 0
    assert "hydraulic circuit, position servos, compiled loop" in capsys.readouterr().out
    assert "/position/elbow/actual_rad" in read_rrd(out)
    with pytest.raises(ParameterError, match="controller=servos first puts position servos"):
        describe("arm_wall_press", {"servo.angle_gain_a_per_rad": "0.05"})
    with pytest.raises(ParameterError, match=r"an arm takes impedance .* or servos"):
        describe("arm_wall_press", {"controller": "pd"})
    assert describe("arm_wall_press", {"controller": "impedance"}) == ArmSpec("arm_wall_press")


def test_an_arms_run_refuses_an_environment_moved_by_a_driver(tmp_path):
    """A circuit's plant runs a moving environment's driver; an arm's run does not (its rows
    follow the circuit's, where a machine's run puts the environment's signals): an arm
    scene handed a swaying pole by hand (its model given the pole's mocap body, which a
    loader never builds for an arm) is refused by name, not run with its columns shifted."""
    import dataclasses

    from hydromj.environments.swaying_pole import SwayingPole
    from hydromj.errors import SceneError
    from hydromj.resources import SCENES_DIR
    from hydromj.sim.arm_run import ArmRun
    from hydromj.sim.arm_scene import load_arm_scene

    text = (SCENES_DIR / "arm_reach.xml").read_text()
    model = str((SCENES_DIR.parent / "models" / "sarcos_arm" / "arm.xml").resolve())
    text = text.replace("../models/sarcos_arm/arm.xml", model)
    text = text.replace("<worldbody>", '<worldbody>\n<body name="pole" mocap="true"/>', 1)
    path = tmp_path / "arm_with_a_pole.xml"
    path.write_text(text)
    arm = load_arm_scene(path)
    circuit = dataclasses.replace(arm.circuit, environment=SwayingPole())
    with pytest.raises(SceneError, match="an arm's run runs no environment that moves by a driver"):
        ArmRun(dataclasses.replace(arm, circuit=circuit), duration_s=0.01)
