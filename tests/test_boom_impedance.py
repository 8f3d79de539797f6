"""The paper's impedance controller on cylinders: the excavator-like boom as an arm whose
three hinges its cylinders turn through their tendons' lever arms. The controller's lever
arms against MuJoCo's, the feed-forward alone holding the boom against gravity at five
poses, the bucket's edge pressing soil against the task impedance's static balance, the
compiled loop's bits against the plain one's, the scene's own controller settings and the
refusals."""

from __future__ import annotations

import copy
import dataclasses

import mujoco
import numpy as np
import pytest

from hydromj.arm_spec import ArmSpec
from hydromj.cli import main
from hydromj.control import cylinder_model as cm
from hydromj.control.arm_controller import settled_contact_force
from hydromj.control.cylinder_model import CylinderReducedModel
from hydromj.environments.ground import GROUNDS
from hydromj.errors import ParameterError, SceneError
from hydromj.model.mjcf import posed_scene
from hydromj.resources import MODELS_DIR, SCENES_DIR
from hydromj.sim.arm_run import wrench_trace
from hydromj.sim.arm_scene import load_arm_scene
from hydromj.study.sweep import ARM_ROW, study_kind

JOINTS = ("boom", "stick", "tool")
SOIL_FACE_M = 0.60
"""Where the bucket's edge (its task point) meets the boom_press soil [m]: the soil's top at
0.58 m plus the edge sphere's 0.02 m radius."""


def _run(scene: str, **changes) -> tuple:
    spec = ArmSpec.of_scene(scene).with_changes(
        {k.replace("__", "."): str(v) for k, v in changes.items()}
    )
    run = spec.build()
    return run, run.run().traces


def _window(traces, name, start_s, end_s) -> np.ndarray:
    t = traces["time_s"]
    return traces[name][(t >= start_s) & (t < end_s)]


def _boom_at(tmp_path, pose) -> str:
    """boom_press started at ``pose`` (its home keyframe), its soil lowered out of reach."""
    path = posed_scene(SCENES_DIR / "boom_press.xml", pose, tmp_path / "boom.xml")
    path.write_text(path.read_text().replace('pos="2.3 0 0.38"', 'pos="2.3 0 -3.0"'))
    return str(path)


def test_the_controllers_lever_arms_are_mujocos():
    """Each cylinder's moment arm the nominal model reads is MuJoCo's ``dL/dq`` of its
    tendon, by central difference over ±1e-6 rad (to 1e-8 m/rad: the difference's error),
    at the start and at another pose."""
    arm = load_arm_scene("boom_press")
    from hydromj.sim.arm_model import NominalArm

    nominal = NominalArm(arm)
    for pose in (np.zeros(3), np.array([0.3, -0.4, 0.5])):
        levers, _ = nominal.levers(pose)
        for k in range(3):
            ahead, behind = pose.copy(), pose.copy()
            ahead[k] += 1e-6
            behind[k] -= 1e-6
            slope = (nominal.levers(ahead)[1][k] - nominal.levers(behind)[1][k]) / 2e-6
            assert levers[k] == pytest.approx(slope, abs=1e-8)
    assert levers[0] > 0 > levers[1] and levers[2] < 0  # the stick's and tool's pull back


POSES = [(0.0, 0.0, 0.0), (0.3, -0.4, 0.5), (-0.3, 0.5, -0.6), (0.4, 0.6, 0.2), (-0.2, -0.6, -0.9)]


@pytest.mark.parametrize("pose", POSES)
def test_the_feed_forward_alone_holds_the_boom_still(tmp_path, pose):
    """Held in joint space at ``pose`` with every feedback gain 0 and ``K_f = 0``: the load
    pressure the feed-forward asks at the first tick pushes each rod with MuJoCo's
    ``qfrc_bias / ρ`` (``A1 p_L ρ = g(q)``, to 1e-9 of the torque: rounding), and in 1 s the
    boom drifts less than 0.25 mrad a joint on the scene's pump (measured up to 0.09 mrad,
    the tool's: what the model leaves out, the spool's lag and the lands' laminar root):
    the position feedback's answer to that drift would be under 0.5 % of a valve's rated
    current. (Where the feed-forward took the chambers at the metered flows' steady split
    instead of their measured one, the boom drifted up to 9 mrad here; at the supply's
    nominal 210 bar instead of the pump's measured pressure, up to 4 mrad.)"""
    scene = _boom_at(tmp_path, pose)
    held = {f"joint__{j}": f"0 {q}" for j, q in zip(JOINTS, pose, strict=True)}
    run, traces = _run(
        scene,
        **held,
        controller__space="joint",
        controller__joint__torque_gain=0,
        controller__feedback__position_gain_1_s=0,
        controller__feedback__pressure_gain_rad_s_pa=0,
        run__duration_s=1.0,
    )
    model = copy.copy(run.plant.model)  # MuJoCo's gravity torques, its hydraulics off
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION
    data = mujoco.MjData(model)
    data.qpos[:] = pose
    mujoco.mj_forward(model, data)
    levers, _ = run.nominal.levers(np.array(pose))
    for k, joint in enumerate(JOINTS):
        asked = traces[f"load_pressure/{joint}/reference_pa"][0]
        cylinder = run.joint_models[k]
        torque = cylinder.cap_area_m2 * asked * levers[k]
        assert torque == pytest.approx(data.qfrc_bias[k], rel=1e-9, abs=1e-9)
        drift = np.abs(traces[f"joint/{joint}/actual_rad"] - pose[k]).max()
        assert drift < 2.5e-4, joint
        default = dataclasses.replace(run.loop_gains, position_gain_1_s=30.0)  # the scene's
        gain = default.for_joint(cylinder, 0.01, levers[k]).kp_a_per_rad
        assert gain * drift < 0.005 * 0.01, joint


@pytest.mark.parametrize(
    ("scene", "ground"), [("boom_press", "compacted_soil"), ("boom_press_loose", "loose_soil")]
)
def test_the_settled_press_meets_the_task_impedances_static_balance(scene, ground):
    """The bucket's edge asked 5 mm into compacted soil (2e6 N/m) or loose soil (2.5e5 N/m),
    each from its physical parameters, with 3 kN asked down, settled (1.8-2.4 s): the soil's
    push the wrist sensor reads against eq. 19's static balance in Cartesian form,
    ``K_d (z - z_d) = K_f (F_e + F_d)`` with ``F_e = K_e (z_face - z)``: within 1 % (the
    balance holds where the edge tracks its impedance pose: held here to 0.02 mm, 40 N of
    the stiffer soil, 0.75 %; measured 1.4 µm and 7e-6), its spread under 0.1 % (measured
    0.02 %)."""
    run, traces = _run(scene)
    k_e = GROUNDS[ground].stiffness_n_m()
    assert run.surface.stiffness_n_m == k_e
    axis = run.controller.task_impedance.axes()[1]
    expected = settled_contact_force(axis, k_e, SOIL_FACE_M, 0.595, -3000.0, normal=-1.0)
    k_d, k_f = axis.stiffness_nm_rad, axis.torque_gain
    z = (k_d * 0.595 + k_f * k_e * SOIL_FACE_M - k_f * 3000.0) / (k_d + k_f * k_e)
    assert expected == pytest.approx(k_e * (SOIL_FACE_M - z), rel=1e-12)  # by hand
    settled = _window(traces, wrench_trace("z"), 1.8, 2.4)
    assert settled.mean() == pytest.approx(expected, rel=0.01)
    assert settled.std() < 1e-3 * expected
    tracking = _window(traces, "task/pose/actual_z_m", 1.8, 2.4)
    tracking = tracking - _window(traces, "task/pose/impedance_z_m", 1.8, 2.4)
    assert np.abs(tracking).max() < 2e-5
    edge = _window(traces, "task/pose/actual_z_m", 1.8, 2.4)
    assert np.all(edge < SOIL_FACE_M)  # in the soil throughout


def test_on_the_slab_the_soils_gains_bounce_and_the_rule_does_not_call_them_smooth():
    """boom_press_slab: the soil's gains on a concrete slab (1e8 N/m from its physical
    parameters, on a 0.25 ms step that resolves its dashpot). The force loop's gain
    ``K_f K_e / K_d`` is 100 there against 2 on compacted soil: the edge bounces on the slab
    while the force is asked, the push over the plateau's last third (a sweep's row) swinging
    by more than the static balance's 2970 N itself (measured 10.8 kN peaks, the push lost
    between), and the design rule finds no settled contact to call smooth."""
    spec = ArmSpec.of_scene("boom_press_slab").with_changes({"run.duration_s": "2.4"})
    with spec.build() as run:
        axis = run.controller.task_impedance.axes()[1]
    k_e = GROUNDS["concrete_slab"].stiffness_n_m()
    assert axis.torque_gain * k_e / axis.stiffness_nm_rad == pytest.approx(100.0)
    balance = settled_contact_force(axis, k_e, SOIL_FACE_M, SOIL_FACE_M, -3000.0, normal=-1.0)
    assert balance == pytest.approx(2970.3, abs=0.1)
    row = study_kind(ARM_ROW).row(spec)
    assert row["oscillating"] and not row["diverged"]
    assert row["pressing_ripple_n"] > balance
    assert row["rule"] != "smooth"


GRADE = (1.6, 5.15)
"""boom_grade's stroke along the soil [s]: the force asked held, the edge moving."""


@pytest.mark.parametrize("source", ["sensor", "pressures"])
def test_grading_holds_the_normal_force_along_the_stroke(source):
    """boom_grade drags the edge 0.4 m along the soil (one minimum-jerk stroke, 0.2 m/s at
    its middle) holding 3 kN asked: the soil's push stays at the task impedance's static
    balance to 2 % RMS and 2 % at its peak over the stroke (the issue's bound at 0.2 m/s;
    measured 0.08 % and 0.5 %, the wrist sensor's wrench or the pressures' estimate of it
    alike). Without a sensor the estimate follows the sensor's reading to 1 N RMS (the
    controller's nominal model is the plant's here; measured 0.12 N)."""
    run, traces = _run("boom_grade", controller__force_source=source)
    axis = run.controller.task_impedance.axes()[1]
    expected = settled_contact_force(axis, 2e6, SOIL_FACE_M, 0.595, -3000.0, normal=-1.0)
    force = _window(traces, wrench_trace("z"), *GRADE)
    error = force - expected
    assert np.sqrt(np.mean(error**2)) < 0.02 * expected
    assert np.abs(error).max() < 0.02 * expected
    along = _window(traces, "task/pose/actual_x_m", *GRADE)
    assert along[0] - along[-1] > 0.39  # it graded the stroke
    speed = np.abs(np.gradient(traces["task/pose/actual_x_m"], traces["time_s"])).max()
    assert speed == pytest.approx(0.2, rel=0.01)
    reacted = _window(traces, "task/force/reacted_z_n", *GRADE)
    if source == "sensor":
        assert np.array_equal(reacted, force)
    else:
        assert np.sqrt(np.mean((reacted - force) ** 2)) < 1.0


def test_the_taps_make_and_break_contact_four_times():
    """boom_taps: four taps 8 mm into the soil, no force asked: the contact made and lost
    four times (a push above 1 N, then none), each tap's peak between the static balance of
    a held tap (eq. 19 with ``F_d = 0``: 5333 N) and 2.5 times it (the edge arrives at
    speed: measured 2.0 times), the four alike to 1 % (measured 0.1 %), nothing after."""
    run, traces = _run("boom_taps")
    axis = run.controller.task_impedance.axes()[1]
    held = settled_contact_force(axis, 2e6, SOIL_FACE_M, 0.592, 0.0, normal=-1.0)
    push = traces[wrench_trace("z")]
    pressing = push > 1.0
    onsets = np.flatnonzero(pressing[1:] & ~pressing[:-1])
    releases = np.flatnonzero(~pressing[1:] & pressing[:-1])
    assert len(onsets) == 4 and len(releases) == 4
    peaks = [push[a : b + 1].max() for a, b in zip(onsets, releases, strict=True)]
    assert all(held < peak < 2.5 * held for peak in peaks)
    assert max(peaks) < 1.01 * min(peaks)
    assert np.abs(_window(traces, wrench_trace("z"), 3.3, 4.0)).max() < 1e-6


def test_the_compiled_loop_gives_the_plain_loops_bits():
    """boom_press through the press (1.4 s), its wrench from the pressures: every trace the
    compiled loop records is the plain Python loop's, bit for bit."""
    sensorless = {"run__duration_s": 1.4, "controller__force_source": "pressures"}
    fast = _run("boom_press", **sensorless)[1]
    plain = _run("boom_press", **sensorless, run__fast_path="false")[1]
    assert set(fast) == set(plain)
    for name in fast:
        assert np.array_equal(fast[name], plain[name], equal_nan=True), name


def test_the_scene_sets_its_controllers_scale_and_a_run_changes_it(capsys):
    """The scene's ``hydromj:controller:task:mass_kg`` is the run's (300 kg, not the arm's
    1 kg), written out by ``hydromj spec`` and changed by ``--set`` over it."""
    spec = ArmSpec.of_scene("boom_press")
    assert spec.task_impedance.mass_kg == 300.0
    assert spec.loop_gains.pressure_gain_rad_s_pa == 2e-8
    assert ArmSpec.of_scene("boom_grade").duration_s == 6.0  # the scene's run length
    assert spec.with_changes({"controller.task.mass_kg": "200"}).task_impedance.mass_kg == 200.0
    assert main(["spec", "boom_press"]) == 0
    assert "mass_kg = 300.0" in capsys.readouterr().out


def test_a_misspelled_controller_setting_in_a_scene_is_refused_by_name(tmp_path):
    text = (SCENES_DIR / "boom_press.xml").read_text()
    text = text.replace('file="../models/', f'file="{MODELS_DIR}/')
    for old, new, words in (
        ("controller:task:mass_kg", "controller:task:mass_kgg", "mass_kgg"),
        ("controller:task:mass_kg", "controller:tusk:mass_kg", "controller:tusk:mass_kg"),
        ('controller:task:mass_kg" data="300"', 'controller:task:mass_kg" data="-3"', "mass_kg"),
    ):
        path = tmp_path / "bad.xml"
        path.write_text(text.replace(old, new))
        with pytest.raises((SceneError, ParameterError), match=words):
            ArmSpec.of_scene(str(path)).build()


def test_the_rule_carries_the_pressure_estimates_memory(capsys):
    """``hydromj design boom_press`` with the wrench from the pressures: the rule's loop
    holds the three joint rates the estimate differences (49 states against the sensor's
    46) and calls the press smooth, as with the sensor."""
    for source, states in (("sensor", 46), ("pressures", 49)):
        args = ["design", "boom_press", "--set", f"controller.force_source={source}"]
        assert main(args) == 0
        out = capsys.readouterr().out
        assert "full loop  smooth" in out and f"({states} states)" in out, out


def test_a_start_with_a_rod_outside_its_stroke_is_refused_by_name(tmp_path):
    """The boom started at 0.48 rad, inside its hinge's range but past its cylinder's
    stroke (which ends at 0.459 rad): the circuit's loader refuses it before any step,
    naming the cylinder and its travel."""
    scene = _boom_at(tmp_path, (0.48, 0.0, 0.0))
    with pytest.raises(SceneError, match=r"cylinder 'boom' starts at extension .* outside"):
        ArmSpec.of_scene(scene).build()


def test_an_unknown_force_source_is_refused_by_name():
    with pytest.raises(ParameterError, match=r"controller\.force_source 'strain' unknown"):
        ArmSpec.of_scene("boom_press").with_changes({"controller.force_source": "strain"})


def test_a_cylinder_on_a_slide_is_refused_as_an_arms_joint(tmp_path):
    """The arm's controller turns hinges of the pitch plane: the slide example's cylinder,
    declared an arm, is refused naming it and its joint's kind."""
    text = (MODELS_DIR / "cylinder_examples" / "slide.xml").read_text()
    geom = '<geom type="box" size="0.1 0.1 0.05" mass="200" rgba="0.8 0.3 0.2 1"/>'
    assert geom in text
    text = text.replace(
        geom, geom + '<body name="hand"><site name="wrist"/><site name="tip"/></body>'
    )
    text = text.replace(
        "  <custom>",
        '  <sensor><force name="f" site="wrist"/><torque name="t" site="wrist"/></sensor>\n'
        '  <custom>\n    <text name="hydromj:arm" data="tip f t"/>',
    )
    path = tmp_path / "slide_arm.xml"
    path.write_text(text)
    with pytest.raises(SceneError, match=r"'ram'.*slide"):
        load_arm_scene(str(path))


def test_the_cylinders_reduced_model_is_the_circuits():
    """What the boom's run believes of each cylinder: its circuit's numbers
    (:meth:`CylinderReducedModel.from_circuit`), its mounting's retracted length included."""
    arm = load_arm_scene("boom_press")
    with ArmSpec.of_scene("boom_press").build() as run:
        for k, branch in enumerate(arm.circuit.circuit.branches):
            model = run.joint_models[k]
            assert isinstance(model, CylinderReducedModel)
            assert model.retracted_length_m == branch.actuator.retracted_length_m
            assert model.cap_area_m2 == branch.actuator.cap_area_m2
            assert model.vector[cm.C_RETRACTED] == branch.actuator.retracted_length_m


def _sensorless(tmp_path) -> str:
    """boom_press declaring its task site alone: a machine without a wrist sensor."""
    text = (SCENES_DIR / "boom_press.xml").read_text(encoding="utf-8")
    declared = (
        '<text name="hydromj:arm" data="tool_tip wrist_force wrist_torque '
        'bucket_acceleration bucket_angular_acceleration"/>'
    )
    assert declared in text
    text = text.replace(declared, '<text name="hydromj:arm" data="tool_tip"/>')
    path = tmp_path / "boom_press.xml"
    path.write_text(text.replace("../models", str(MODELS_DIR)), encoding="utf-8")
    return str(path)


def test_a_machine_without_a_wrist_sensor_presses_on_the_pressures_estimate(tmp_path, capsys):
    """boom_press declaring no sensor takes its wrench from the pressures without being told,
    and runs bit for bit as the sensor's scene told to (its controller reads no sensor
    then), save the sensor's own wrench, which it records as NaN; its summary and a sweep's
    row read the estimate. Told to use a sensor it has not, it is refused by name."""
    path = _sensorless(tmp_path)
    spec = ArmSpec.of_scene(path).with_changes({"run.duration_s": "1.4"})
    assert spec.value("controller.force_source") == "pressures"
    told = {"run__duration_s": 1.4, "controller__force_source": "pressures"}
    run, sensorless = _run(path, run__duration_s=1.4)
    assert run.wrench_from_outside() is None
    sensed = _run("boom_press", **told)[1]
    assert set(sensorless) == set(sensed)
    for name in sensed:
        if name.startswith("task/force/wrench_"):
            assert np.all(np.isnan(sensorless[name])), name
        else:
            assert np.array_equal(sensorless[name], sensed[name], equal_nan=True), name
    assert np.abs(sensorless["task/force/reacted_z_n"]).max() > 1000.0  # it pressed
    assert main(["run", path, "--set", "run.duration_s=1.4", "--out", str(tmp_path / "r.rrd")]) == 0
    assert "estimated from the pressures" in capsys.readouterr().out
    refusal = r"controller\.force_source=sensor: .* no wrist sensor"
    with pytest.raises(ParameterError, match=refusal):
        spec.with_changes({"controller.force_source": "sensor"}).build()
