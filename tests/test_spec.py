"""The run description: complete, editable with --set's semantics, exact through TOML and
JSON, hashed the same in every process, and built into the very run the CLI makes."""

import dataclasses
import json
import random
import subprocess
import sys

import numpy as np
import pytest

from hydromj.cli import main
from hydromj.control import Cycloid, ImpedanceParams, Step
from hydromj.errors import ParameterError, SceneError
from hydromj.paper.experiments import EXPERIMENTS, SPECS_DIR, spec_text
from hydromj.params import HydraulicParams, field_names
from hydromj.sim import load_scene
from hydromj.sim.mechanics import nominal_reduced_model
from hydromj.spec import RunSpec


def test_defaults_are_the_scene_and_the_paper():
    spec = RunSpec()
    assert spec.scene == "torsional_wall" and spec.controller == "impedance"
    assert spec.trajectory == Cycloid() and spec.impedance == ImpedanceParams()
    assert spec.hydraulics == load_scene("torsional_wall").actuator.params
    # The run's step is the scene's own <option timestep>.
    assert spec.run.timestep_s == load_scene("torsional_wall").model.opt.timestep == 2.5e-4


def random_spec(seed: int) -> RunSpec:
    """A spec with awkward floats in every group (random within each allowed range)."""
    rng = random.Random(seed)
    spec = RunSpec()
    changes = {}
    for group, cls in (("impedance", ImpedanceParams), ("hydraulics", HydraulicParams)):
        for f in dataclasses.fields(cls):
            low, high = f.metadata["range"]
            changes[f"{group}.{f.name}"] = rng.uniform(low, high)
    changes["hydraulics.return_pressure_pa"] = 1e5  # below any supply
    changes["hydraulics.displacement_m3_per_rad"] = 5e-6  # keep the vane's travel legal
    changes["hydraulics.chamber_volume_m3"] = 1e-5
    changes["model.leakage_m3_per_s_pa"] = rng.uniform(0, 1e-8)
    changes["trajectory.amplitude_rad"] = rng.uniform(-3, 3)
    changes["run.fast_path"] = False
    return spec.with_changes(changes)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_toml_and_json_round_trip_exactly(tmp_path, seed):
    spec = random_spec(seed)
    toml = tmp_path / "s.toml"
    toml.write_text(spec.to_toml())
    back = RunSpec.from_toml(toml)
    assert back == spec and back.key() == spec.key()
    jsn = tmp_path / "s.json"
    jsn.write_text(spec.to_json())
    assert RunSpec.from_toml(jsn) == spec
    assert RunSpec.from_json(spec.to_json()) == spec


def test_key_is_the_same_in_another_process_and_changes_with_any_field():
    spec = random_spec(3)
    code = (
        "import sys; from hydromj.spec import RunSpec; "
        "print(RunSpec.from_json(sys.stdin.read()).key())"
    )
    other = subprocess.run(
        [sys.executable, "-c", code], input=spec.to_json(), capture_output=True, text=True
    )
    assert other.stdout.strip() == spec.key(), other.stderr
    assert len(spec.key()) == 20
    nudged = spec.with_changes({"impedance.torque_gain": spec.impedance.torque_gain * (1 + 1e-15)})
    assert nudged.key() != spec.key()


def test_a_partial_file_fills_in_the_rest(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text(
        'scene = "free_space"\ncontroller = "pd"\n[pd]\nkp_a_per_rad = 3\n'
        '[trajectory]\nkind = "step"\namplitude_rad = 0.2\n[run]\nduration_s = 0.5\n'
    )
    spec = RunSpec.from_toml(path)
    assert spec.controller == "pd" and spec.pd.kp_a_per_rad == 3.0
    assert spec.trajectory == Step(amplitude_rad=0.2)
    assert spec.run.duration_s == 0.5 and spec.run.timestep_s == 2.5e-4
    assert spec.hydraulics == load_scene("free_space").actuator.params


def test_a_relative_scene_path_is_read_from_the_file_folder(tmp_path):
    scene = tmp_path / "mine.xml"
    wall = load_scene("torsional_wall").path
    elbow = wall.parent.parent / "models" / "sarcos_elbow" / "elbow.xml"
    scene.write_text(f'<mujoco><compiler angle="radian"/><include file="{elbow}"/></mujoco>')
    (tmp_path / "s.toml").write_text('scene = "mine.xml"\n')
    spec = RunSpec.from_toml(tmp_path / "s.toml")
    assert spec.scene == str(scene)


def test_with_changes_has_the_semantics_of_set():
    spec = RunSpec()
    changed = spec.with_changes({"torque_gain": "20", "feedback.kp_a_per_rad": 5})
    assert changed.impedance.torque_gain == 20.0 and changed.feedback.kp_a_per_rad == 5.0
    assert spec.impedance.torque_gain == 50.0  # frozen: a new spec
    assert changed.with_changes({"controller": "pd"}).controller == "pd"
    stepped = spec.with_changes({"trajectory.kind": "step", "trajectory.amplitude_rad": 0.1})
    assert stepped.trajectory == Step(amplitude_rad=0.1)
    modelled = spec.with_changes({"model.friction_torque_nm": 0.0})
    assert modelled.model == (("friction_torque_nm", 0.0),)
    assert modelled.with_changes({"run.fast_path": "false"}).run.fast_path is False


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"nonsense": 1}, "nonsense: unknown parameter"),
        ({"torque_gan": 1}, "did you mean torque_gain"),
        ({"kp_a_per_rad": 1}, "say feedback.kp_a_per_rad or pd.kp_a_per_rad"),
        ({"inertia.x": 1}, "unknown group 'inertia'"),
        ({"impedance.torque_gain": "lots"}, "impedance.torque_gain: 'lots' is not a number"),
        ({"impedance.torque_gain": float("nan")}, "torque_gain = nan is outside"),
        ({"feedback.current_limit_a": -1}, "[0.001, 100] A"),
        ({"model.flow_gain_m3_s_a_sqrt_pa": -1}, "flow_gain_m3_s_a_sqrt_pa = -1.0"),
        ({"model.nonsense": 1}, "unknown parameter 'nonsense' for ReducedModel"),
        ({"run.fast_path": "maybe"}, "is not true or false"),
        ({"run.control_rate_hz": 300}, "whole number of MuJoCo steps"),
        ({"trajectory.kind": "spiral"}, "trajectory.kind 'spiral' unknown"),
        ({"controller": "fuzzy"}, "controller 'fuzzy' unknown; known: impedance, pd"),
        ({"controller.variant": "fuzzy"}, "controller.variant 'fuzzy' unknown; known: paper"),
        ({"environment.break_torque_nm": 1}, "unknown parameter 'break_torque_nm' for Wall"),
        ({"environment.stiffness_nm_rad": -1}, "Wall.stiffness_nm_rad = -1.0 is outside"),
        ({"stiffness_nm_rad": 300}, "say impedance.stiffness_nm_rad or environment."),
        ({"scene": "free_space"}, "scene: not a parameter"),
        ({"hydraulics.supply_pressure_pa": 1e5}, "must be below supply_pressure_pa"),
    ],
)
def test_bad_changes_name_the_key_and_the_range(changes, message):
    with pytest.raises(ParameterError) as info:
        RunSpec().with_changes(changes)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("format = 2\n", "format = 2"),
        ("colour = 'red'\n", "unknown key(s) colour"),
        ("impedance = 3\n", "[impedance] must be a table"),
        ("[impedance\n", "not valid TOML"),
        ("[impedance]\ntorque_gain = 'x'\n", "impedance.torque_gain: 'x' is not a number"),
        ('scene = "no/such.xml"\n', "not found"),
    ],
)
def test_bad_files_fail_in_one_line(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises((ParameterError, SceneError)) as info:
        RunSpec.from_toml(path)
    assert message in str(info.value)


def test_build_derives_the_controller_model_from_the_spec_plant():
    spec = RunSpec().with_changes({"hydraulics.bulk_modulus_pa": 5e8, "run.duration_s": 0.01})
    with spec.build() as sim:
        assert sim.params.bulk_modulus_pa == 5e8
        expected = nominal_reduced_model(sim.scene, spec.hydraulics)
        assert sim.controller.model == expected
        assert expected.bulk_modulus_pa < 5e8  # the entrained air softens it further
        assert sim.metadata()["spec"] == spec.to_dict()


def test_the_spec_runs_exactly_what_the_command_line_runs(tmp_path, capsys):
    """Done-when of the run description: spec file and flags give bit-identical traces."""
    assert main(["spec", "torsional_wall"]) == 0
    (tmp_path / "s.toml").write_text(capsys.readouterr().out)
    a, b = tmp_path / "a.npz", tmp_path / "b.npz"
    common = ["--duration", "0.2", "--out", str(tmp_path / "x.rrd")]
    assert main(["run", "--spec", str(tmp_path / "s.toml"), *common, "--traces", str(a)]) == 0
    assert main(["run", "torsional_wall", *common, "--traces", str(b)]) == 0
    ta, tb = np.load(a), np.load(b)
    traces = [k for k in ta.files if k not in ("metadata_json", "completed", "error")]
    assert set(traces) == {k for k in tb.files if k not in ("metadata_json", "completed", "error")}
    for name in traces:
        np.testing.assert_array_equal(ta[name], tb[name], err_msg=name)
    spec = json.loads(str(ta["metadata_json"]))["spec"]
    assert RunSpec.from_dict(spec).with_changes({"run.duration_s": 3.0}) == RunSpec()


def test_spec_command_prints_json_too(capsys):
    assert main(["spec", "free_space", "--json", "--set", "controller=pd"]) == 0
    spec = RunSpec.from_json(capsys.readouterr().out)
    assert spec.scene == "free_space" and spec.controller == "pd"


@pytest.mark.parametrize("exp", EXPERIMENTS, ids=lambda e: e.name)
def test_the_shipped_paper_specs_are_what_the_definitions_write(exp):
    committed = (SPECS_DIR / f"{exp.name}.toml").read_text(encoding="utf-8")
    assert committed == spec_text(exp), "run: python scripts/write_paper_specs.py"
    assert RunSpec.from_toml(SPECS_DIR / f"{exp.name}.toml") == exp.spec


def test_a_shipped_paper_spec_runs_from_the_command_line(tmp_path, capsys):
    spec = str(SPECS_DIR / "step_zeta_1.0.toml")
    argv = ["run", "--spec", spec, "--duration", "0.3", "--out", str(tmp_path / "s.rrd")]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "free_space" in out and "step trajectory" in out


def test_every_group_of_set_is_reachable():
    spec = RunSpec()
    for group in ("hydraulics", "impedance", "feedback", "pd", "run"):
        for name in field_names(type(getattr(spec, group))):
            assert spec._locate(f"{group}.{name}") == (group, name)


def test_a_worker_rebuilds_the_run_bit_for_bit(tmp_path):
    """Another process, given the spec as JSON (or a pickle), runs the very same traces."""
    import pickle

    spec = RunSpec().with_changes({"impedance.torque_gain": 30.0, "run.duration_s": 0.6})
    assert pickle.loads(pickle.dumps(spec)) == spec
    (tmp_path / "s.json").write_text(spec.to_json())
    npz = tmp_path / "worker.npz"
    argv = [sys.executable, "-m", "hydromj.cli", "run", "--spec", str(tmp_path / "s.json")]
    argv += ["--out", str(tmp_path / "w.rrd"), "--traces", str(npz)]
    worker = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert worker.returncode == 0, worker.stderr
    with spec.build() as sim:
        here = sim.run()
    there = np.load(npz)
    assert np.min(here["contact_torque_nm"]) < -0.5  # the wall is part of it
    for name, values in here.traces.items():
        np.testing.assert_array_equal(there[name], values, err_msg=name)


def test_the_spec_file_folder_wins_over_the_working_directory(tmp_path, monkeypatch):
    elbow = load_scene("torsional_wall").path.parent.parent / "models/sarcos_elbow/elbow.xml"
    text = f'<mujoco><compiler angle="radian"/><include file="{elbow}"/></mujoco>'
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "mine.xml").write_text(text)
    (tmp_path / "mine.xml").write_text(text)  # the same name where the user stands
    (tmp_path / "sub" / "s.toml").write_text('scene = "mine.xml"\n')
    monkeypatch.chdir(tmp_path)
    assert RunSpec.from_toml(tmp_path / "sub" / "s.toml").scene == str(
        tmp_path / "sub" / "mine.xml"
    )
    assert RunSpec.from_toml(tmp_path / "sub" / "s.toml").scene != "mine.xml"


def test_value_reads_back_what_with_changes_sets():
    spec = RunSpec().with_changes(
        {"torque_gain": 20, "model.leakage_m3_per_s_pa": 2e-12, "controller.variant": "robust"}
    )
    assert spec.value("torque_gain") == spec.value("impedance.torque_gain") == 20.0
    assert spec.value("model.leakage_m3_per_s_pa") == 2e-12  # the nominal model, changed
    assert spec.value("controller.variant") == "robust"
    assert spec.value("trajectory.kind") == "cycloid"
    assert spec.value("environment.stiffness_nm_rad") == spec.environment.stiffness_nm_rad
    with pytest.raises(ParameterError, match=r"impedance\.nonsense: not a parameter"):
        spec.value("impedance.nonsense")


def test_the_key_follows_the_content_of_the_scene_and_its_includes(tmp_path):
    """The key hashed the scene's path: an edited model or scene file kept its key, and a
    sweep answered "0 computed now" with the old metrics. It now hashes the content of the
    scene and of everything it includes."""
    import shutil

    from tests.test_scenes import ROOT

    for copy in ("a", "b"):
        (tmp_path / copy / "scenes").mkdir(parents=True)
        shutil.copytree(ROOT / "models", tmp_path / copy / "models")
        shutil.copy(ROOT / "scenes" / "torsional_wall.xml", tmp_path / copy / "scenes")
    a, b = (str(tmp_path / c / "scenes" / "torsional_wall.xml") for c in ("a", "b"))

    def key(path):
        return RunSpec(scene=path).key(), None

    assert key(a)[0] != key(b)[0]  # the path is part of the description
    model = tmp_path / "b" / "models" / "sarcos_elbow" / "elbow.xml"
    before = key(b)[0]
    text = model.read_text()
    edit = 'shaft_damping_nm_s_rad" data="0.3"', 'shaft_damping_nm_s_rad" data="0.31"'
    model.write_text(text.replace(*edit))
    assert model.read_text() != text
    assert key(b)[0] != before
    scene = tmp_path / "b" / "scenes" / "torsional_wall.xml"
    edited = key(b)[0]
    scene.write_text(scene.read_text().replace('castshadow="true"', 'castshadow="false"'))
    assert key(b)[0] != edited


def test_one_set_grammar_spells_the_elbows_keys_as_every_machines():
    """The circuit's and the arm's spellings work on the elbow: ``controller.GROUP.FIELD``,
    ``hydraulics.NAME.FIELD`` (NAME the scene's one actuator, ``valve``), ``supply.FIELD``
    for its ideal supply; each gives the very spec (and key) of the short form, and reads
    back the same value."""
    base = RunSpec()
    pairs = [
        ("controller.impedance.torque_gain", "impedance.torque_gain", 20.0),
        ("controller.feedback.kp_a_per_rad", "feedback.kp_a_per_rad", 2.0),
        ("hydraulics.valve.bulk_modulus_pa", "hydraulics.bulk_modulus_pa", 1.1e9),
        ("supply.supply_pressure_pa", "hydraulics.supply_pressure_pa", 2.0e7),
    ]
    for long, short, value in pairs:
        spelled = base.with_changes({long: value})
        assert spelled == base.with_changes({short: value}) and spelled.key() != base.key()
        assert spelled.value(long) == spelled.value(short) == value


@pytest.mark.parametrize(
    ("key", "message"),
    [
        ("supply.pump_flow_m3_s", "draws from an ideal supply"),
        ("supply.ideal", "draws from an ideal supply"),
        ("hydraulics.ram.bulk_modulus_pa", "has one hydraulic actuator, 'valve'"),
    ],
)
def test_the_elbow_refuses_what_its_machine_has_not_by_name(key, message):
    with pytest.raises(ParameterError, match=message):
        RunSpec().with_changes({key: 1.0})


def test_a_circuits_servo_is_spelled_as_a_controller_too():
    from hydromj.machine_spec import MachineSpec

    base = MachineSpec("boom_ground")
    long = base.with_changes({"controller.servo.position_gain_a_per_m": "0.1"})
    assert long == base.with_changes({"servo.position_gain_a_per_m": "0.1"})
    assert long.value("controller.servo.position_gain_a_per_m") == 0.1
