"""The elbow's own declaration read as a circuit's (:mod:`hydromj.model.elbow_circuit`): every
shipped elbow scene loads as a one-branch circuit, the one written by hand in the circuit's
words; the elbow's overrides carry over; what cannot be translated is refused by name."""

from __future__ import annotations

import pytest

from hydromj.errors import SceneError
from hydromj.model.elbow_circuit import SUPPLY_ACTUATOR
from hydromj.resources import MODELS_DIR, SCENES_DIR
from hydromj.sim.circuit_scene import load_circuit_scene
from hydromj.sim.scene import load_scene
from tests.test_circuit_jet_pipe import ELBOW_SCENES, _elbow_scene_as_circuit


@pytest.mark.parametrize("scene", ELBOW_SCENES)
def test_a_shipped_elbow_scene_loads_as_the_circuit_written_by_hand(scene, tmp_path):
    """The shipped scene, its model in the elbow's words, and the same scene with its model
    rewritten by hand in the circuit's (an ideal supply, a jet-pipe vane folded with its
    rotor): the same supply, valve, vane and rotor, field for field, the same environment
    and the same declared step."""
    read = load_circuit_scene(scene)
    written = load_circuit_scene(_elbow_scene_as_circuit(tmp_path, scene))
    assert read.circuit.supply == written.circuit.supply
    ((ours,), (theirs,)) = read.circuit.branches, written.circuit.branches
    assert ours.valve == theirs.valve
    assert ours.actuator == theirs.actuator
    assert ours.rotor == theirs.rotor
    assert read.environment == written.environment
    assert read.timestep_declared == written.timestep_declared
    assert read.circuit.supply_member.name == SUPPLY_ACTUATOR


def _elbow_model(tmp_path, old: str = "", new: str = "") -> str:
    """The shipped elbow model, ``old`` replaced by ``new`` in its text, as a file."""
    text = (MODELS_DIR / "sarcos_elbow" / "elbow.xml").read_text()
    if old:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "elbow.xml"
    path.write_text(text)
    return str(path)


def test_the_elbows_overrides_carry_into_the_circuit(tmp_path):
    """A field the elbow's words override (the supply pressure, the valve's rated current,
    the vane's displacement) is the circuit's supply's, valve's and vane's: the elbow's own
    reader reads them, as the elbow's loader does."""
    overrides = (
        '<numeric name="hydromj:valve:supply_pressure_pa" data="1.5e7"/>\n'
        '<numeric name="hydromj:valve:rated_current_a" data="0.5"/>\n'
        '<numeric name="hydromj:valve:displacement_m3_per_rad" data="5e-6"/>\n'
    )
    declared = '<text name="hydromj:valve" data="sarcos_elbow"/>'
    path = _elbow_model(tmp_path, declared, declared + "\n" + overrides)
    elbow = load_scene(path).actuator.params
    assert (elbow.supply_pressure_pa, elbow.rated_current_a) == (1.5e7, 0.5)
    circuit = load_circuit_scene(path).circuit
    (branch,) = circuit.branches
    assert circuit.supply.supply_pressure_pa == 1.5e7
    assert branch.valve.rated_current_a == 0.5
    assert branch.actuator.displacement_m3_per_rad == 5e-6


def test_an_unknown_override_is_refused_as_the_elbows_loader_refuses_it(tmp_path):
    """An override the elbow's parameters lack is refused by the elbow's reader, by name."""
    declared = '<text name="hydromj:valve" data="sarcos_elbow"/>'
    typo = '<numeric name="hydromj:valve:suply_pressure_pa" data="1.5e7"/>'
    path = _elbow_model(tmp_path, declared, declared + "\n" + typo)
    with pytest.raises(SceneError, match="suply_pressure_pa"):
        load_circuit_scene(path)


def test_an_actuator_named_as_the_supply_is_refused(tmp_path):
    """The translation adds a supply actuator; a model that already has an actuator of that
    name is refused, naming it, not given two."""
    path = _elbow_model(
        tmp_path,
        "</actuator>",
        '  <motor name="supply" joint="elbow" gear="0"/>\n  </actuator>',
    )
    with pytest.raises(SceneError, match="already has an actuator of that name"):
        load_circuit_scene(path)


def test_a_hinge_without_a_range_is_refused(tmp_path):
    """A vane's travel is its hinge's range: a hinge without one cannot be read as a vane."""
    path = _elbow_model(tmp_path, ' range="-1.5 1.5"', "")
    with pytest.raises(SceneError, match="its hinge has no range"):
        load_circuit_scene(path)


def test_the_elbows_files_stay_as_written(tmp_path):
    """Reading a scene as a circuit writes nothing: the translation is made on its spec."""
    before = {p: p.read_bytes() for p in (SCENES_DIR / "torsional_wall.xml",)}
    before[MODELS_DIR / "sarcos_elbow" / "elbow.xml"] = (
        MODELS_DIR / "sarcos_elbow" / "elbow.xml"
    ).read_bytes()
    load_circuit_scene("torsional_wall")
    assert all(p.read_bytes() == data for p, data in before.items())


def test_a_circuit_description_runs_the_elbow_through_the_circuits_code(tmp_path, capsys):
    """``hydromj run --spec`` on a description of kind ``circuit`` naming an elbow scene: the
    circuit's plant and compiled loop run it under the paper's controller on its vane, and
    the recording holds the hinge's angle under the one vocabulary's name."""
    import json

    from hydromj.cli import main
    from hydromj.logging.readback import read_rrd

    description = {
        "kind": "circuit",
        "scene": "torsional_wall",
        "run": {"duration_s": 0.2},
        "impedance": {"valve": {"trajectory": {"amplitude_rad": 0.3}}},
    }
    spec, rrd = tmp_path / "elbow.json", tmp_path / "elbow.rrd"
    spec.write_text(json.dumps(description))
    assert main(["run", "--spec", str(spec), "--out", str(rrd)]) == 0
    out = capsys.readouterr().out
    assert "hydraulic circuit" in out and "the paper's impedance controller on valve" in out
    assert "compiled loop" in out
    assert "/joint/elbow/actual_rad" in read_rrd(rrd)


def test_the_machines_rule_read_at_the_state_finds_the_elbow_rules_contact_mode():
    """On the paper's wall, the machine's rule with the readings taken at the state (as the
    elbow's rule takes them) finds the elbow rule's contact mode (26.42 Hz, ζ 0.338,
    ``docs/design_check.json``'s rule on this wall): measured 26.40 Hz (0.1 %), ζ 0.334; taken
    a step behind, as the run reads them, 26.1 Hz. The bounds, 0.5 % and 0.01, are the
    largest the 26 held-out points show read at the state (0.7 %, 0.005) on the wall the
    elbow was tuned on."""
    from hydromj.design.machine_loop import machine_loop_verdict
    from hydromj.sim.machine_control import JointImpedance
    from hydromj.sim.machine_run import MachineRun
    from hydromj.spec import RunSpec

    with RunSpec(scene="torsional_wall").build() as sim:
        c = sim.controller
    vane = JointImpedance.like(c)
    verdicts = {}
    for at_state in (False, True):
        scene = load_circuit_scene("torsional_wall")
        with MachineRun(scene, duration_s=3.0, impedance={"valve": vane}) as run:
            verdicts[at_state] = machine_loop_verdict(run, at_state=at_state)
    assert abs(verdicts[True].frequency_hz / 26.42 - 1) < 0.005
    assert abs(verdicts[True].damping_ratio - 0.338) < 0.01
    assert verdicts[False].frequency_hz < verdicts[True].frequency_hz  # the step's lag


def test_every_command_takes_the_elbow_as_a_circuit(tmp_path, capsys):
    """``spec`` writes the circuit's description of the elbow and reads it back, ``params``
    lists the supply's fields read from the elbow's preset, and ``design`` judges the loop by
    the machine's rule: smooth at the paper's wall, its contact mode near the elbow's own
    rule's 26.4 Hz (it reads the wall a step late, as the run does: 26.1 Hz measured)."""
    import json
    import re

    from hydromj.cli import main

    description = {
        "kind": "circuit",
        "scene": "torsional_wall",
        "impedance": {"valve": {"trajectory": {"amplitude_rad": 0.3}}},
    }
    spec = tmp_path / "elbow.json"
    spec.write_text(json.dumps(description))
    assert main(["spec", "--spec", str(spec)]) == 0
    toml = tmp_path / "elbow.toml"
    toml.write_text(capsys.readouterr().out)
    assert main(["spec", "--spec", str(toml)]) == 0
    assert capsys.readouterr().out == toml.read_text()
    assert main(["params", "--spec", str(spec)]) == 0
    assert "supply_pressure_pa               2.06843e+07" in capsys.readouterr().out
    assert main(["design", "--spec", str(spec)]) == 0
    verdict = capsys.readouterr().out
    assert "full loop  smooth" in verdict
    frequency = float(re.search(r"least damped mode ([0-9.]+) Hz", verdict).group(1))
    assert abs(frequency - 26.4) < 0.02 * 26.4
