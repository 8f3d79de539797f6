"""The paper's impedance controller on a machine's vane in its run description
(:mod:`hydromj.impedance_spec`): ``impedance.NAME.*`` by ``--set``, TOML and JSON both ways,
the run it builds, and every bad key or value refused by name."""

from __future__ import annotations

import pytest

import hydromj
from hydromj.cli import main
from hydromj.descriptions import description_from_file
from hydromj.errors import ParameterError
from hydromj.resources import MODELS_DIR

WRIST = str(MODELS_DIR / "cylinder_examples" / "jet_pipe_wrist.xml")
CHANGES = {
    "impedance.wrist.variant": "robust",
    "impedance.wrist.trajectory.kind": "sine",
    "impedance.wrist.trajectory.amplitude_rad": "0.2",
    "impedance.wrist.trajectory.frequency_hz": "0.5",
    "impedance.wrist.desired_torque.kind": "ramp",
    "impedance.wrist.impedance.torque_gain": "1",
    "impedance.wrist.feedback.kp_a_per_rad": "5",
}


def _spec():
    return hydromj.describe(WRIST, {"run.duration_s": "0.2", **CHANGES})


def test_the_impedance_keys_land_where_they_say():
    spec = _spec()
    setup = dict(spec.impedance)["wrist"]
    assert setup.variant == "robust"
    assert type(setup.trajectory).__name__ == "Sine"
    assert setup.trajectory.amplitude_rad == 0.2 and setup.trajectory.frequency_hz == 0.5
    assert type(setup.contact_torque).__name__ == "RampTorque"
    assert setup.impedance.torque_gain == 1.0
    assert setup.gains.kp_a_per_rad == 5.0
    assert spec.value("impedance.wrist.trajectory.kind") == "sine"
    assert spec.value("impedance.wrist.feedback.kp_a_per_rad") == 5.0
    assert spec.ticks_compiled()  # the impedance tick is compiled with the servos'
    with spec.build() as run:
        assert run.compiled_loop == spec.ticks_compiled()
        assert run.metadata()["loop"] == "compiled"
    plain = spec.with_changes({"run.fast_path": "false"})
    assert not plain.ticks_compiled()
    with plain.build() as run:
        assert run.metadata()["loop"].startswith("python: the plain path")


@pytest.mark.parametrize("suffix", ["toml", "json"])
def test_a_vanes_impedance_controller_reads_back_from_its_file(tmp_path, suffix):
    """Written as TOML (``[impedance.wrist.trajectory]`` tables, each value commented) or
    JSON, the description reads back as the same run, key included."""
    spec = _spec()
    path = tmp_path / f"wrist.{suffix}"
    path.write_text(spec.to_toml() if suffix == "toml" else spec.to_json())
    back = description_from_file(path)
    assert back == spec
    assert back.key() == spec.key()
    if suffix == "toml":
        text = path.read_text()
        assert "[impedance.wrist.trajectory]" in text
        assert 'kind = "sine"  # step | cycloid | in_out | ramp | sine' in text
        assert "kp_a_per_rad = 5.0  # [A/rad] in [0, 10000]" in text


def test_a_hand_written_partial_impedance_table_takes_the_defaults(tmp_path):
    path = tmp_path / "wrist.toml"
    path.write_text(
        f'kind = "circuit"\nscene = "{WRIST}"\n\n[impedance.wrist.trajectory]\n'
        "amplitude_rad = 0.4\n"
    )
    spec = description_from_file(path)
    setup = dict(spec.impedance)["wrist"]
    assert type(setup.trajectory).__name__ == "Cycloid"  # the default kind
    assert setup.trajectory.amplitude_rad == 0.4
    assert setup.variant == "paper"


def test_a_run_of_the_description_puts_the_controller_on_the_vane(capsys, tmp_path):
    """``hydromj run`` of the description says which controller drives what and records the
    controller's signals."""
    out = tmp_path / "wrist.rrd"
    code = main(
        [
            "run",
            WRIST,
            "--duration",
            "0.2",
            "--set",
            "impedance.wrist.trajectory.amplitude_rad=0.4",
            "--out",
            str(out),
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0
    assert "position servos, the paper's impedance controller on wrist, compiled loop" in printed
    from hydromj.logging.readback import read_rrd

    recorded = read_rrd(out)
    assert "/joint/wrist/impedance_rad" in recorded
    assert "/torque/wrist/environment_nm" in recorded
    assert "/joint/wrist/actual_rad" in recorded  # the angle it measured, beside θ_I


@pytest.mark.parametrize(
    "key, value, match",
    [
        ("impedance.wrist.trajectory.kind", "zigzag", "'zigzag' unknown; known: step, cycloid"),
        ("impedance.wrist.trajectory.frequency_hz", "1", "unknown parameter 'frequency_hz'"),
        ("impedance.wrist.feedback.kp_a_per_rad", "-1", r"outside the allowed range \[0, 10000\]"),
        ("impedance.wrist.variant", "fast", "controller.variant 'fast' unknown"),
        ("impedance.wrist.gains.kp_a_per_rad", "1", "a vane's impedance controller takes"),
        ("impedance.wrist", "1", "a vane's impedance controller takes"),
        ("impedance.wrist.impedance.torque_gain", "lots", "impedance.wrist.impedance.torque_gain"),
    ],
)
def test_a_bad_impedance_key_or_value_is_refused_by_name(key, value, match):
    with pytest.raises(ParameterError, match=match):
        hydromj.describe(WRIST, {key: value})


def test_the_controller_on_a_cylinder_or_on_an_arm_is_refused_by_name():
    with pytest.raises(ParameterError, match="'boom' is a cylinder"):
        hydromj.describe(WRIST, {"impedance.boom.variant": "paper"}).build()
    with pytest.raises(ParameterError, match="an arm's joints follow its impedance controller"):
        hydromj.describe("arm_reach", {"impedance.shoulder.variant": "paper"})


@pytest.mark.parametrize(
    "changes, match",
    [
        (
            {"impedance.wrist.trajectory.kind": "sine"},
            "the impedance setpoints of 'wrist' never stop moving",
        ),
        (
            {"impedance.wrist.trajectory.start_s": "2.5"},
            "the impedance setpoints of 'wrist' move until 3.5 s, the run's end",
        ),
    ],
)
def test_the_design_rule_refuses_a_vanes_setpoints_that_do_not_come_to_rest(changes, match, capsys):
    """The rule judges a held state: an impedance trajectory that never stops, or stops only
    after the run's end, is named (it had been linearised while moving)."""
    args = ["design", WRIST]
    for key, value in changes.items():
        args += ["--set", f"{key}={value}"]
    assert main(args) != 0
    assert match in capsys.readouterr().err


def test_the_elbows_controller_flag_on_a_machine_names_the_impedance_keys(capsys):
    """``--controller`` is the elbow's; on a machine it is refused, naming what the machine
    takes instead, ``impedance.*`` among its ``--set`` groups (the list had lacked it)."""
    assert main(["run", WRIST, "--controller", "impedance", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hydromj: error: --controller: scene jet_pipe_wrist is a hydraulic")
    assert "impedance.*" in err and "hydromj params jet_pipe_wrist" in err
    assert len(err.strip().splitlines()) == 1
