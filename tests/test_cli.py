"""The command line: outputs, and one clear error line with a non-zero exit for bad input."""

import os
import signal
import subprocess
import sys
import time
import warnings

import mujoco
import numpy as np
import pytest
from rerun.chunk import RrdReader

from hydromj import read_traces
from hydromj.cli import EXIT_ERROR, main
from hydromj.logging.readback import read_rrd
from tests.utils import default_signals, explicit_scene

NO_ELBOW = """<mujoco><compiler angle="radian"/><worldbody><body>
<joint name="knee" type="hinge"/><geom type="sphere" size="0.1"/></body></worldbody></mujoco>"""
NO_ACTUATOR = """<mujoco><compiler angle="radian"/><worldbody><body>
<joint name="elbow" type="hinge"/><geom type="sphere" size="0.1"/></body></worldbody></mujoco>"""
DEGREES = """<mujoco><worldbody/></mujoco>"""


def rrd_entities(path):
    return {str(c.entity_path) for c in RrdReader(str(path)).stream().to_chunks()}


def run_argv(tmp_path, scene, *extra):
    """``run`` arguments writing ``scene.rrd`` and ``scene.npz`` under tmp_path; and the paths."""
    rrd, npz = tmp_path / f"{scene}.rrd", tmp_path / f"{scene}.npz"
    return ["run", scene, "--out", str(rrd), "--traces", str(npz), *extra], rrd, npz


def single_line(err):
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_run_writes_rrd_and_npz(tmp_path, capsys):
    argv, rrd, npz = run_argv(
        tmp_path, "torsional_wall", "--duration", "0.3", "--set", "trajectory.rise_time_s=0.3"
    )
    code = main(argv)
    assert code == 0
    out = capsys.readouterr().out
    assert "peak |τ_e|" in out and "impedance control" in out
    traces = np.load(npz)
    result = read_traces(npz)  # the file read back: by the flat names as well
    assert result.completed and result.ticks == 300
    for name in (
        "time_s",
        "theta_rad",
        "omega_rad_s",
        "theta_des_rad",
        "theta_imp_rad",
        "current_ff_a",
        "current_fb_a",
        "load_pressure_ref_pa",
        "current_a",
        "p1_pa",
        "p2_pa",
        "load_pressure_pa",
        "contact_torque_nm",
    ):
        assert result[name].shape == (300,), name
        assert np.array_equal(result[name], traces[result.aliases.get(name, name)]), name
    assert bool(traces["completed"])
    cap, rod = traces["pressure/valve/cap_pa"], traces["pressure/valve/rod_pa"]
    np.testing.assert_allclose(traces["load_pressure/elbow/actual_pa"], cap - rod)
    assert "/joint/elbow/actual_rad" in rrd_entities(rrd)


def test_run_with_the_pd_servo_and_overrides(tmp_path, capsys):
    argv, _, npz = run_argv(
        tmp_path,
        "free_space",
        "--controller",
        "pd",
        "--trajectory",
        "step",
        "--duration",
        "0.05",
        "--set",
        "pd.kp_a_per_rad=3",
        "--set",
        "amplitude_rad=0.1",
    )
    assert main(argv) == 0
    assert "PD servo" in capsys.readouterr().out
    traces = np.load(npz)
    assert "theta_imp_rad" not in traces
    # One tick of P control from rest: i = K_p (theta_d - theta) = 3 * 0.1 A.
    assert traces["current/elbow/applied_a"][0] == pytest.approx(0.3)


def test_design_command_gives_the_eq18_minimum(capsys):
    paper = ["--inertia", "1", "--stiffness", "4900", "--torque-gain", "50"]
    paper += ["--env-stiffness", "1000", "--lb-in"]
    assert main(["design", "--damping", "700", *paper]) == 0
    out = capsys.readouterr().out
    assert "non-oscillatory" in out
    # 2 sqrt(M_d (K_d + K_f K_e)) = 2 sqrt(4900 + 50 * 1000) = 468.6 lb-in·s/rad.
    assert "468.6" in out
    assert main(["design", "--damping", "100", *paper]) == 1
    assert "OSCILLATORY" in capsys.readouterr().out


def test_design_judges_the_run_against_the_scene(capsys):
    """Done-when: the controller `hydromj run` would run, against the scene's wall."""
    assert main(["design", "torsional_wall"]) == 0
    out = capsys.readouterr().out
    assert "K_f 50" in out and "scene torsional_wall" in out and "52.9464" in out
    # With the controller's K_f = 50, eq. 18 needs B_d >= 52.9 N·m·s/rad.
    assert main(["design", "torsional_wall", "--set", "impedance.damping_nm_s_rad=40"]) == 1
    assert "OSCILLATORY" in capsys.readouterr().out
    # The same judgement as the explicit flags in SI units.
    assert main(["design", "--damping", "40", "--env-stiffness", "112.985"]) == 1


def test_design_sees_what_eq18_misses(capsys):
    """Done-when: against 300 N·m/rad at 0.15 rad eq. 18 calls B_d = 160 fine; the full loop
    (and the plant, tests/test_full_loop.py) does not, and says how far K_f may go."""
    wall = ["--set", "environment.stiffness_nm_rad=300", "--set", "environment.angle_rad=0.15"]
    assert main(["design", *wall, "--set", "impedance.damping_nm_s_rad=160"]) == 1
    out = capsys.readouterr().out
    assert "eq. 18: non-oscillatory over the whole range" in out
    assert "full loop  unstable over the whole range" in out
    assert main(["design", *wall, "--set", "impedance.torque_gain=20"]) == 0
    out = capsys.readouterr().out
    assert "full loop  smooth" in out
    kf = float(out.split("K_f <= ")[1].split(";")[0])
    assert 20 < kf < 35  # measured 28.6; the plant settles at 28 and rings at 35


def test_scenes_and_params_commands(capsys):
    assert main(["scenes"]) == 0
    assert "torsional_wall" in capsys.readouterr().out
    assert main(["params", "free_space", "--set", "impedance.torque_gain=20"]) == 0
    out = capsys.readouterr().out
    assert "bulk_modulus_pa" in out and "stall_torque_nm" in out
    for group in ("impedance", "feedback", "pd", "trajectory", "run", "model", "rotor"):
        assert f"# {group}" in out, group
    rotor = next(x for x in out.splitlines() if x.startswith("shaft_stiffness_nm_rad "))
    assert rotor.split()[1:4] == ["25000", "N·m/rad", "[0.001,"]  # the folded elbow's shaft
    line = next(x for x in out.splitlines() if x.startswith("torque_gain "))
    assert line.split()[1:4] == ["20", "1", "[0,"]  # value, unit, allowed range
    assert "set by the scene or --set; default 50: K_f: paper §5.2" in line  # where 20 is from


def test_a_completed_run_has_an_empty_error_entry(tmp_path):
    argv, _, npz = run_argv(tmp_path, "free_space", "--duration", "0.01")
    assert main(argv) == 0
    traces = np.load(npz)
    assert bool(traces["completed"]) and str(traces["error"]) == ""


@pytest.mark.parametrize("failure", [MemoryError, OSError])
def test_out_of_memory_or_a_system_error_is_one_line_with_the_ticks_kept(
    tmp_path, capsys, monkeypatch, failure
):
    from hydromj.sim.summary import RunSummary

    write = RunSummary.write

    def fail_at_the_third_chunk(self, chunk):
        write(self, chunk)
        if self.ticks >= 300:
            raise failure(28, "No space left on device") if failure is OSError else failure()

    monkeypatch.setattr(RunSummary, "write", fail_at_the_third_chunk)
    argv, rrd, npz = run_argv(tmp_path, "torsional_wall", "--duration", "1")
    assert main(argv) == EXIT_ERROR
    line = single_line(capsys.readouterr().err)
    assert line.startswith("hydromj: error: ") and "300 ticks kept in" in line
    assert ("out of memory" if failure is MemoryError else "No space left") in line
    traces = np.load(npz)
    assert len(traces["time_s"]) == 300 and not bool(traces["completed"])
    assert len(read_rrd(rrd)["/joint/elbow/actual_rad"]["time_s"]) == 300


def test_spawn_without_a_display_is_only_our_line(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    argv, _, _ = run_argv(tmp_path, "free_space", "--duration", "0.01", "--spawn")
    proc = subprocess.run(
        [sys.executable, "-m", "hydromj.cli", *argv],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert proc.returncode == EXIT_ERROR
    assert "no display" in single_line(proc.stderr)


def bad_scene(tmp_path, name, text):
    path = tmp_path / f"{name}.xml"
    path.write_text(text)
    return str(path)


def _written(path, text):
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "no/such/scene.xml"], "not found"),
        (["run", "{malformed}"], "not well-formed"),
        (["run", "{no_elbow}"], "no hinge joint named 'elbow'"),
        (["run", "{no_actuator}"], "exactly one hydraulic actuator"),
        (["run", "{degrees}"], 'angle="radian"'),
        (["run", "--set", "nonsense=1"], "unknown parameter"),
        (["run", "--set", "feedback.kp_a_per_rad=nan"], "kp_a_per_rad = nan"),
        (["run", "--set", "kp_a_per_rad=1"], "ambiguous parameter"),
        (["run", "--set", "model.flow_gain_m3_s_a_sqrt_pa=-1"], "flow_gain_m3_s_a_sqrt_pa = -1"),
        (["run", "--controller", "pd", "--set", "pd.kv_a_s_per_rad=inf"], "kv_a_s_per_rad = inf"),
        (
            [
                "design",
                "--inertia",
                "1",
                "--damping",
                "nan",
                "--stiffness",
                "1",
                "--env-stiffness",
                "1",
            ],
            "damping_nm_s_rad = nan",
        ),
        (
            [
                "design",
                "--inertia",
                "1",
                "--damping",
                "1",
                "--stiffness",
                "1",
                "--env-stiffness",
                "2",
                "--env-stiffness-max",
                "1",
            ],
            "0 <= min <= max",
        ),
        (["reproduce", "--out", "{file}/sub"], "cannot create"),
        (["run", "--set", "hydraulics.bulk_modulus_pa=-1e9"], "[1e+07, 1e+11] Pa"),
        (["run", "--duration", "0"], "duration_s = 0.0"),
        (["run", "--duration", "-1"], "duration_s = -1.0"),
        (["run", "--out", "{file}/sub/run.rrd"], "cannot create folder"),
        (["run", "--set", "hydraulics.chamber_volume_m3=1e-6"], "limited within ±0.2 rad"),
        (["run", "--set", "nothing"], "expected NAME=VALUE"),
        (["run", "--spec", "{file}"], "file: unknown key"),
        (["run", "--spec", "{file}.toml"], "cannot read run description"),
        (["design", "free_space"], "declares no environment stiffness"),
        (["design", "--set", "controller=pd"], "design judges the impedance controller"),
        (["params", "--set", "pd.kp_a_per_rad=-1"], "kp_a_per_rad = -1.0"),
        (["spec", "--set", "run.fast_path=2"], "is not true or false"),
        # Each of these was a wrong number with exit 0, or a traceback.
        (["run", "--duration", "0.0025"], "not a whole number of control periods"),
        (["run", "--duration", "0.0025"], "use 0.002 s or 0.003 s"),
        (["run", "--set", "run.control_rate_hz=1", "--set", "run.duration_s=0.0025"], "use 1 s"),
        (
            ["run", "--set", "run.max_substep_s=1e-6", "--set", "run.control_rate_hz=10"],
            "sub-steps",
        ),
        (["design", "--env-damping", "-1"], "--env-damping -1: must be in [0, 1e+06]"),
        (
            ["scene", "new", "wall", "--out", "{file}.xml", "--model", "nosuch"],
            "--model nosuch: no such file, nor a shipped model (elbow, elbow_rigid, elbow_tendon)",
        ),
        (["scene", "new", "wall", "--out", "{file}.xml", "--model", "{malformed}"], "well-formed"),
        (["spec", "--spec", "{nested}"], "nested too deeply"),
        (["spec", "--spec", "{nested_json}"], "nested too deeply"),
        (["spec", "--spec", "{huge_int}"], "not valid TOML"),
        (["sweep", "--out", "{file}_out", "--scheduler", "garbage"], "not a Dask scheduler"),
        (["sweep", "--out", "{file}_out", "--scheduler", ""], "not a Dask scheduler"),
        (["sweep", "--out", "{file}_out", "--scheduler", "http://x:1/"], "not a Dask scheduler"),
    ],
)
def test_bad_input_is_one_clear_line(tmp_path, capsys, argv, message):
    blocker = tmp_path / "file"
    blocker.write_text("stray = 1\n")  # also a run description with an unknown key
    subs = {
        "{malformed}": bad_scene(
            tmp_path, "malformed", '<mujoco><compiler angle="radian"/><worldbody></mujoco>'
        ),
        "{no_elbow}": bad_scene(tmp_path, "no_elbow", NO_ELBOW),
        "{no_actuator}": bad_scene(tmp_path, "no_actuator", NO_ACTUATOR),
        "{degrees}": bad_scene(tmp_path, "degrees", DEGREES),
        "{file}": str(blocker),
        "{nested}": _written(tmp_path / "nested.toml", "x = " + "[" * 5000 + "]" * 5000 + "\n"),
        "{nested_json}": _written(tmp_path / "nested.json", "[" * 100000 + "]" * 100000),
        "{huge_int}": _written(tmp_path / "huge.toml", "[run]\nduration_s = " + "9" * 5000),
    }
    argv = [
        next((v for k, v in subs.items() if a == k), a).replace("{file}", str(blocker))
        for a in argv
    ]
    code = main(argv)
    line = single_line(capsys.readouterr().err)
    assert code == EXIT_ERROR
    assert line.startswith("hydromj: error:")
    assert message in line


def test_diverging_run_exits_nonzero_and_keeps_what_it_computed(tmp_path):
    argv, rrd, npz = run_argv(tmp_path, str(explicit_scene(tmp_path)))
    # A subprocess, so that what MuJoCo itself writes to stderr counts too.
    proc = subprocess.run(
        [sys.executable, "-m", "hydromj.cli", *argv], capture_output=True, text=True, timeout=120
    )
    line = single_line(proc.stderr)
    assert proc.returncode == EXIT_ERROR
    assert "diverged at t =" in line and "ticks kept in" in line
    traces = np.load(npz)
    assert not bool(traces["completed"]) and "diverged" in str(traces["error"])
    assert 0 < len(traces["time_s"]) < 300
    # The recording holds every tick computed up to the failure, the same values.
    angle = read_rrd(rrd)["/joint/elbow/actual_rad"]
    np.testing.assert_array_equal(angle["Scalars:scalars"][:, 0], traces["joint/elbow/actual_rad"])


def flushed_ticks(rrd) -> int:
    """Ticks of θ readable so far from a recording still being written (0 if none yet)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # no footer yet: the file is still growing
            return len(read_rrd(rrd)["/joint/elbow/actual_rad"]["time_s"])
    except Exception:  # not there yet, or its last message half-written
        return 0


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupted_run_leaves_a_readable_recording(tmp_path, sig):
    # 600 s: at over 100 × real time a shorter run may be closing when the signal comes
    argv, rrd, npz = run_argv(tmp_path, "torsional_wall", "--duration", "600")
    proc = subprocess.Popen(
        [sys.executable, "-m", "hydromj.cli", *argv],
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_signals,
    )
    # Signal once two chunks of traces can be read back from the growing file.
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and flushed_ticks(rrd) < 200:
        time.sleep(0.2)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert single_line(err).startswith("hydromj: interrupted; "), err
    traces = np.load(npz)
    assert len(traces["time_s"]) >= 200 and not bool(traces["completed"])
    # Every tick before the signal is in the recording: the chunks flushed while running
    # and the partial one flushed on the way out.
    recording = read_rrd(rrd)
    np.testing.assert_allclose(
        recording["/joint/elbow/actual_rad"]["time_s"], traces["time_s"], rtol=0, atol=2e-9
    )
    assert "stopped" in str(recording["/run/status"]["static"])


def test_a_scene_named_with_xml_special_characters_is_written_readable(tmp_path, capsys):
    """``scene new`` with a&b.xml wrote a file it could not read back."""
    out = tmp_path / "a&b <1>.xml"
    assert main(["scene", "new", "wall", "--out", str(out)]) == 0
    from hydromj.sim import load_scene

    assert load_scene(out).environment is not None


def test_every_command_named_in_help_and_a_version(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    for command in ("run", "spec", "params", "design", "sweep", "reproduce", "scenes", "scene"):
        assert command in text
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    line = capsys.readouterr().out
    assert info.value.code == 0 and line.startswith("hydromj ")
    assert line.count("\n") == 1 and f"mujoco {mujoco.__version__}" in line


@pytest.mark.parametrize("command", ["spec", "params", "design"])
def test_the_run_flags_work_on_every_spec_command(command, capsys):
    """The guide's CLI page says every command takes --trajectory, --controller and
    --duration."""
    argv = [command, "--duration", "1.5", "--trajectory", "cycloid"]
    if command != "design":
        argv += ["--controller", "pd"]
    code = main(argv)
    assert code in (0, 1), capsys.readouterr().err
    if command == "spec":
        assert "duration_s = 1.5" in capsys.readouterr().out


def test_a_new_scene_runs_from_any_folder(tmp_path, monkeypatch, capsys):
    """A scene from ``scene new``, copied to another folder, failed (its include was relative
    to where it was written) with a message naming elbow.xml. It now carries the model
    inline: the copy runs from anywhere, and its environment can still be changed."""
    import shutil

    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    monkeypatch.chdir(tmp_path / "a")
    assert main(["scene", "new", "wall", "--out", "w.xml", "--set", "angle_rad=0.12"]) == 0
    shutil.copy(tmp_path / "a" / "w.xml", tmp_path / "b" / "w.xml")
    monkeypatch.chdir(tmp_path)
    scene = str(tmp_path / "b" / "w.xml")
    rrd = str(tmp_path / "b" / "w.rrd")
    assert main(["run", scene, "--duration", "0.05", "--out", rrd]) == 0
    changed = ["--set", "environment.stiffness_nm_rad=300", "--duration", "0.05", "--out", rrd]
    assert main(["run", scene, *changed]) == 0
    assert "include" not in (tmp_path / "b" / "w.xml").read_text()


def test_a_new_scene_around_the_rigid_elbow_takes_one_step_a_tick(tmp_path, capsys):
    """`scene new --model elbow_rigid`: any environment around the one-hinge elbow, which
    runs at its 1 ms step on the compiled loop; a model given by path works the same."""
    import hydromj
    from hydromj.resources import MODELS_DIR

    out = tmp_path / "wall_rigid.xml"
    assert main(["scene", "new", "wall", "--model", "elbow_rigid", "--out", str(out)]) == 0
    by_path = tmp_path / "by_path.xml"
    rigid = str(MODELS_DIR / "sarcos_elbow" / "elbow_rigid.xml")
    assert main(["scene", "new", "wall", "--model", rigid, "--out", str(by_path)]) == 0
    assert out.read_text().replace("wall_rigid", "x") == by_path.read_text().replace("by_path", "x")
    spec = hydromj.RunSpec(scene=str(out)).with_changes({"run.duration_s": 0.6})
    assert spec.run.timestep_s == 1e-3 and spec.run.max_substep_s == 5e-4
    with spec.build() as sim:
        assert sim.config.steps_per_tick == 1 and sim.loop_refusal() is None
        result = sim.run()
    assert result.completed and np.min(result["contact_torque_nm"]) < -0.5


def test_a_stiffness_given_by_flag_keeps_the_scenes_damping(capsys):
    """--env-stiffness set B_e to 0 without a word: the damped wall (B_e 5, it limit-cycles)
    passed as smooth when its own K_e was given by flag. It keeps the scene's B_e now, says
    it, and --env-damping sets another."""
    assert main(["design", "damped_wall"]) == 1
    own = capsys.readouterr().out
    assert main(["design", "damped_wall", "--env-stiffness", "112.98482902761668"]) == 1
    flagged = capsys.readouterr().out
    line = next(x for x in own.splitlines() if x.startswith("full loop"))
    assert "B_e 5 N·m·s/rad" in line and line in flagged
    assert main(["design", "damped_wall", "--env-damping", "0"]) in (0, 1)
    assert "B_e 0 N·m·s/rad" in capsys.readouterr().out


def test_design_json_holds_every_verdict_and_number(capsys):
    import json

    assert main(["design", "torsional_wall", "--env-stiffness-max", "400", "--json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["passes"] is False and report["eq18"]["holds"] is False
    states = [p["state"] for p in report["full_loop"]["points"]]
    assert states[0] == "smooth" and states[-1] == "unstable" and len(states) == 9
    assert report["full_loop"]["worst"]["state"] == "unstable"
    assert 150 < report["full_loop"]["smooth_up_to_nm_rad"] < 200
    assert report["contact"]["damping_nm_s_rad"] == 0.0


@pytest.mark.parametrize(
    ("scene", "changes"),
    [
        ("boom_ground", ["--set", "servo.position_gain_a_per_m=0.15"]),
        ("arm_wall_press", ["--set", "controller.task.force_gain=2"]),
    ],
)
def test_every_scenes_spec_runs_again_with_spec(scene, changes, tmp_path, capsys):
    """The JSON ``hydromj spec`` printed for a circuit or arm scene could not be run with
    ``--spec`` ("unknown key(s) kind, servo, supply, waypoints"); now it prints TOML for
    every scene, and that runs again too."""
    assert main(["spec", scene, *changes]) == 0
    printed = capsys.readouterr().out
    path = tmp_path / "run.toml"
    path.write_text(printed)
    assert main(["spec", "--spec", str(path)]) == 0
    assert capsys.readouterr().out == printed  # the same run back, scene and changes
    out = tmp_path / "run.rrd"
    assert main(["run", "--spec", str(path), "--duration", "0.05", "--out", str(out)]) == 0
    assert out.stat().st_size > 0


def test_an_arm_scene_is_named_an_arm_and_what_it_takes_is_listed(capsys):
    """It was called "a hydraulic circuit (position servos ...)" and the list of what it
    takes omitted controller.*, surface.*, nominal.*; position servos are what
    ``controller=servos`` puts on it instead."""
    assert main(["run", "arm_wall_press", "--controller", "pd"]) == EXIT_ERROR
    err = capsys.readouterr().err
    assert "is an arm (impedance control" in err and "hydraulic circuit" not in err
    assert "or position servos: controller=servos)" in err
    for group in ("controller.*", "surface.*", "nominal.*", "payload.*"):
        assert group in err


@pytest.mark.parametrize("flags", [["--fps", "20"], ["--camera", "side"], ["--video-size", "9x9"]])
def test_video_settings_without_a_video_are_refused(flags, tmp_path, capsys):
    """They were accepted and ignored."""
    out = tmp_path / "run.rrd"
    assert main(["run", "--duration", "0.05", "--out", str(out), *flags]) == EXIT_ERROR
    err = capsys.readouterr().err
    assert flags[0] in err and "needs --video" in err and err.count("\n") == 1
    assert not out.exists()


def test_one_key_swept_twice_is_refused(tmp_path, capsys):
    """Two --grid flags of one key kept the second in silence (6 rows, 2 distinct points)."""
    grid = ["--grid", "impedance.torque_gain=5,10", "--grid", "impedance.torque_gain=20,30,40"]
    assert main(["sweep", "--out", str(tmp_path / "s"), *grid]) == EXIT_ERROR
    assert "impedance.torque_gain: swept twice" in capsys.readouterr().err


def test_a_params_source_is_where_the_value_came_from(capsys):
    """The arm's valve showed 1256.6 rad/s (its preset's 200 Hz) beside "estimate: 40 Hz",
    the field default's source. A value off the default now names its preset, or the scene
    and --set."""
    assert main(["params", "arm_wall_press"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if "natural_frequency" in line]
    assert rows and all("1256.64" in row and "preset 'servo_4lpm'" in row for row in rows)
    assert all("default 251.327: estimate: 40 Hz" in row for row in rows)  # the default's
    assert main(["params", "--set", "hydraulics.leakage_m3_per_s_pa=3e-13"]) == 0
    (row,) = [
        line
        for line in capsys.readouterr().out.splitlines()
        if line.startswith("leakage_m3_per_s_pa ") and "3e-13" in line
    ]
    assert "set by the scene or --set; default 2e-13: R_v" in row


def test_a_circuits_run_keeps_no_traces_in_memory(tmp_path, monkeypatch, capsys):
    """A boom's run held every trace in memory (320 MB at 5 s, 631 MB at 400 s; the elbow's
    stays flat): hydromj run now hands them to its sinks only, its summary kept by a sink of
    running extremes, the same numbers as from the whole traces."""
    from hydromj.sim.machine_run import MachineRun

    kept = []
    original = MachineRun.run

    def run(self, sinks=(), keep_traces=True):
        kept.append(keep_traces)
        return original(self, sinks, keep_traces)

    monkeypatch.setattr(MachineRun, "run", run)
    out = tmp_path / "boom.rrd"
    assert main(["run", "boom_ground", "--duration", "0.3", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert kept == [False]
    whole = original(circuit_run("boom_ground", 0.3))
    supply = whole["supply/pressure_pa"]
    assert f"supply     {supply.min() / 1e5:.1f} to {supply.max() / 1e5:.1f} bar" in printed
    error = np.abs(whole["position/boom/actual_m"] - whole["position/boom/reference_m"]).max()
    assert f"boom       max |error| {error * 1e3:.1f} mm" in printed


def circuit_run(scene: str, duration_s: float):
    from hydromj.machine_spec import MachineSpec

    return MachineSpec(scene).with_changes({"run.duration_s": str(duration_s)}).build()
