"""Run descriptions of any machine in files (:mod:`hydromj.descriptions`,
:mod:`hydromj.text_formats`): TOML and JSON both ways for a circuit's and an arm's run as for
the elbow's, a file written by hand with only what it changes, and every malformed file
refused by name."""

from __future__ import annotations

import shutil

import pytest

import hydromj
from hydromj.cli import main
from hydromj.descriptions import description_from_file, description_text
from hydromj.errors import ParameterError
from hydromj.resources import MODELS_DIR

SLIDE = MODELS_DIR / "cylinder_examples" / "slide.xml"


def test_a_hand_written_circuit_toml_is_the_run_its_changes_describe(tmp_path):
    """A user's TOML lists only what it changes, the actuators' changes as tables; it reads
    as the same run as ``describe`` with those changes, key included."""
    path = tmp_path / "boom.toml"
    path.write_text(
        'kind = "circuit"\nscene = "boom_ground"\n\n[run]\nduration_s = 0.25\n\n'
        "[supply]\nideal = false\n\n[hydraulics.boom.cylinder]\nbore_m = 0.09\n\n"
        "[hydraulics.boom.valve]\nnatural_frequency_rad_s = 300\n\n"
        "[waypoints]\nboom = [0, 0.1, 1, 0.2]\n"
    )
    expected = hydromj.describe(
        "boom_ground",
        {
            "run.duration_s": "0.25",
            "supply.ideal": "false",
            "hydraulics.boom.cylinder.bore_m": "0.09",
            "hydraulics.boom.valve.natural_frequency_rad_s": "300",
            "waypoints.boom": "0 0.1 1 0.2",
        },
    )
    spec = description_from_file(path)
    assert spec == expected and spec.key() == expected.key()
    again = tmp_path / "again.toml"
    again.write_text(description_text(spec))
    assert description_from_file(again) == spec


def test_an_arm_toml_reads_back_every_controller_group(tmp_path):
    changes = {
        "controller.space": "joint",
        "controller.variant": "robust",
        "controller.task.force_gain": "0.7",
        "controller.kinematics.damping_m": "0.03",
        "surface.stiffness_n_m": "2e4",
        "payload.mass_kg": "0.25",
        "task.x": "0 0.5 1 0.55",
        "hydraulics.wrist.vane.coulomb_friction_nm": "0.5",
    }
    spec = hydromj.describe("arm_wall_press", changes)
    path = tmp_path / "arm.toml"
    path.write_text(spec.to_toml())
    assert "[hydraulics.wrist.vane]" in path.read_text()
    assert description_from_file(path) == spec


def test_a_relative_scene_in_a_description_is_read_from_the_files_folder(tmp_path, monkeypatch):
    """A user's model beside their description file runs from any working folder (a
    circuit's relative scene path was taken from the working folder)."""
    (tmp_path / "models").mkdir()
    shutil.copy(SLIDE, tmp_path / "models" / "slide.xml")
    path = tmp_path / "run.toml"
    path.write_text('kind = "circuit"\nscene = "models/slide.xml"\n[run]\nduration_s = 0.1\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    spec = description_from_file(path)
    assert spec.scene == str(tmp_path / "models" / "slide.xml")
    assert main(["run", "--spec", str(path), "--out", str(elsewhere / "run.rrd")]) == 0


@pytest.mark.parametrize(
    "text, match",
    [
        (
            'kind = "circuit"\nscene = "boom_ground"\n[servos]\nposition_gain_a_per_m = 1\n',
            r"unknown key\(s\) servos; did you mean servo\? known: kind, scene, run, servo",
        ),
        ('kind = "circuit"\nscene = "boom_ground"\n[run]\nduration = 1\n', "run.duration: unknown"),
        ('kind = "circuit"\nscene = "boom_ground"\nrun = 3\n', r"\[run\] must be a table"),
        (
            'kind = "circuit"\nscene = "boom_ground"\n[hydraulics]\nboom = 3\n',
            r"hydraulics must be tables \[hydraulics.NAME.GROUP\]",
        ),
        (
            'kind = "circuit"\nscene = "boom_ground"\n'
            '[hydraulics.boom.cylinder]\nbore_m = "wide"\n',
            "hydraulics.boom.cylinder.bore_m='wide': expected a number",
        ),
        (
            'kind = "circuit"\nscene = "boom_ground"\n[servo]\nposition_gain_a_per_m = [1, 2]\n',
            "expected a number",
        ),
        (
            'kind = "circuit"\nscene = "boom_ground"\n[supply]\nideal = { a = 1 }\n',
            "supply.ideal = {'a': 1}: expected a number, true/false",
        ),
        (
            'kind = "circuit"\nscene = "boom_ground"\n[hydraulics.crane.cylinder]\nbore_m = 0.1\n',
            "hydraulics.crane: no such actuator",
        ),
        (
            'kind = "arm"\nscene = "arm_wall_press"\ncontroller = 1\n',
            r"\[controller\] must be a table",
        ),
        ('kind = "arm"\nscene = "arm_wall_press"\n[controller.task]\nforce_gan = 1\n', "force_gan"),
        ('kind = "circuit"\n', "scene must be a name or a path"),
        ('kind = "crane"\nscene = "boom_ground"\n', "kind 'crane' unknown; known: circuit, arm"),
        ('kind = "circuit"\nscene = "boom_ground"\n[run\n', "not valid TOML"),
    ],
)
def test_a_malformed_description_file_is_refused_by_name(text, match, tmp_path, capsys):
    path = tmp_path / "run.toml"
    path.write_text(text)
    with pytest.raises(ParameterError, match=match) as caught:
        description_from_file(path)
    assert str(caught.value).startswith("run.toml: ")
    assert main(["run", "--spec", str(path)]) == 2  # one line, no traceback
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_a_description_and_a_scene_of_another_machine_are_refused(tmp_path, capsys):
    """``--spec`` of a circuit's run with an elbow's scene replaced the scene and built a
    broken run; now it names both."""
    path = tmp_path / "boom.toml"
    path.write_text(hydromj.describe("boom_ground").to_toml())
    assert main(["run", "--spec", str(path), "torsional_wall"]) == 2
    assert (
        "--spec boom.toml describes a circuit's run; scene torsional_wall takes an elbow's run"
        in capsys.readouterr().err
    )
    assert main(["spec", "--spec", str(path), "boom_free_space", "--duration", "0.1"]) == 0
    assert 'scene = "boom_free_space"' in capsys.readouterr().out
