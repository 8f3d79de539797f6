"""The full-loop rule over any machine's tick (:mod:`hydromj.design.machine_loop`), on the
boom's position servos: its linearisation is the plant's own small-signal response, and its
verdict is what the plant does when run."""

import numpy as np
import pytest

from hydromj.design.machine_loop import MachineLoop, linearised, machine_loop_verdict
from hydromj.machine_spec import MachineSpec


def _kick_errors(kick_rad_s: float) -> list[float]:
    """From the boom's held state in free space, the boom joint's rate kicked by
    ``kick_rad_s``: the deviation of the nonlinear tick map (the run's own code) from the
    held state after 1, 20, 100 and 300 ticks against the Jacobian's powers applied to the
    kick, each state scaled by its difference step; the largest disagreement over the largest
    predicted deviation."""
    with MachineSpec("boom_free_space").build() as run:
        linear = linearised(run, 3.0, "the boom's loop")
        loop = MachineLoop(run)
        scale = loop.steps().copy()
        scale[scale == 0] = np.inf  # the constants: never moved
        kick = np.zeros_like(linear.state)
        kick[run.plant.model.nq] = kick_rad_s  # the state starts with qpos, then qvel
        x, predicted, errors = linear.state + kick, kick.copy(), []
        for tick in range(1, 301):
            x = loop.tick(x, linear.time_s, linear.warmstart)
            predicted = linear.jacobian @ predicted
            if tick in (1, 20, 100, 300):
                measured, expected = (x - linear.state) / scale, predicted / scale
                errors.append(float(np.abs(measured - expected).max() / np.abs(expected).max()))
    return errors


def test_the_linearised_tick_predicts_the_plants_response_to_a_small_kick():
    """After a kick of 1e-3 rad/s the linear prediction holds to 1 % over 300 ticks
    (measured 0.05-0.2 %). Ten times smaller, the disagreement
    falls by more than ten (measured 21-205 times): it is the plant's curvature, second
    order in the kick, not an error of the Jacobian."""
    large, small = _kick_errors(1e-3), _kick_errors(1e-4)
    assert max(large) < 0.01, large
    assert all(s < e / 10 for s, e in zip(small, large, strict=True)), (small, large)


@pytest.mark.parametrize(
    ("scene", "changes", "state"),
    [
        ("boom_free_space", {}, "smooth"),
        ("boom_ground", {}, "smooth"),
        ("boom_free_space", {"servo.velocity_gain_a_s_per_m": "0.005"}, "oscillatory"),
        ("boom_free_space", {"servo.position_gain_a_per_m": "0.6"}, "unstable"),
        ("boom_ground", {"servo.position_gain_a_per_m": "0.6"}, "smooth"),
    ],
)
def test_the_servo_rule_says_what_the_plant_does(scene, changes, state):
    """The verdict at the held state against the plant run 6 s: where the rule says smooth,
    every cylinder is still over the last second (peak to peak under 0.01 mm; measured at most
    0.0006 mm); where it says oscillatory (damping ratio 0.043) or unstable, the servos
    limit-cycle (measured 9.1 and 10.8 mm peak to peak; over 1 mm asked)."""
    with MachineSpec(scene).with_changes(changes).build() as run:
        verdict = machine_loop_verdict(run)
    assert verdict.state == state and verdict.residual < 1e-9
    long = MachineSpec(scene).with_changes({**changes, "run.duration_s": "6"})
    result = long.build().run(keep_traces=True)
    swings = [
        np.ptp(result[f"position/{name}/actual_m"][-1000:]) for name in ("boom", "stick", "tool")
    ]
    if state == "smooth":
        assert max(swings) < 1e-5, swings
    else:
        assert max(swings) > 1e-3, swings


def test_the_servo_rule_reads_the_run_not_the_loop_it_took():
    """The compiled circuit loop and the Python loop give the same verdict, bit for bit (the
    rule differences the Python tick; the run to the held state takes either)."""
    verdicts = []
    for fast in ("true", "false"):
        with MachineSpec("boom_ground").with_changes({"run.fast_path": fast}).build() as run:
            verdicts.append(machine_loop_verdict(run))
    assert verdicts[0] == verdicts[1]


def _elbow_rule_and_the_machines(tmp_path, at_state: bool, relays: bool = False):
    """The elbow's design rule on the paper's torsional wall, and the machine's rule on the
    same elbow declared as a one-branch circuit under the same controller (its relays, the
    torque motor's play and the joint's frictionloss, out of the scene unless ``relays``: the
    elbow's rule takes them out of its plant and of the valve its controller is fitted to):
    the elbow's verdict, and the machine's modes (design.poles.loop_modes)."""
    from hydromj.design.linearise import mujoco_loop_verdict
    from hydromj.sim.circuit_scene import load_circuit_scene
    from hydromj.sim.machine_control import JointImpedance
    from hydromj.sim.machine_run import MachineRun
    from hydromj.spec import RunSpec
    from tests.test_circuit_jet_pipe import _elbow_scene_as_circuit

    spec = RunSpec(scene="torsional_wall")
    elbow = mujoco_loop_verdict(spec, kick=False)
    with spec.build() as sim:
        c = sim.controller
    vane = JointImpedance.like(c)
    scene = load_circuit_scene(_elbow_scene_as_circuit(tmp_path, "torsional_wall", relays))
    with MachineRun(scene, duration_s=spec.run.duration_s, impedance={"valve": vane}) as run:
        linear = linearised(run, run.ticks * run.period_s, "the loop", at_state=at_state)
    assert len(linear.speeds) == 1  # the folded vane's hinge and rotor
    machine = linear.modes()
    return elbow, machine


def test_the_machines_rule_on_the_elbow_as_a_circuit_is_the_elbows_rule(tmp_path):
    """One rule: the machine's, its readings computed at the state as the elbow's rule
    computes them, finds the elbow's modes on the torsional wall: the spectral radius to
    1e-8, the contact mode's (26.4 Hz, ζ 0.34) and the folded rotor's (406 Hz, ζ 0.13)
    frequency and damping to 1e-6 (measured 4e-10, 2e-8 and 2e-7: two central-difference
    Jacobians of one tick map at one fixed point, Newton's residuals 1e-9)."""
    elbow, machine = _elbow_rule_and_the_machines(tmp_path, at_state=True)
    assert elbow.stable and machine.spectral_radius < 1.0
    assert machine.spectral_radius == pytest.approx(elbow.spectral_radius, rel=1e-8)
    assert machine.frequency_hz == pytest.approx(elbow.frequency_hz, rel=1e-6)
    assert machine.damping_ratio == pytest.approx(elbow.damping_ratio, rel=1e-6)
    assert machine.rotor_frequency_hz == pytest.approx(elbow.rotor_frequency_hz, rel=1e-6)
    assert machine.rotor_damping_ratio == pytest.approx(elbow.rotor_damping_ratio, rel=1e-6)


def test_the_machines_rule_reads_the_wall_a_step_late_as_the_run_does(tmp_path):
    """The machine's rule as it judges (its readings a MuJoCo step behind the state, as the
    run reads them): the contact torque on the hinge is such a reading (MuJoCo's constraint
    forces of the step before), a state of the loop. Left out, it was held at the last
    tick's, and the loop on the wall had a pole at 1.033 in the chambers' load pressure, an
    instability the plant does not have; now the loop is stable and its contact mode a read
    a quarter millisecond late (a 0.04 rad lag at 26 Hz) moves from the elbow's rule's by
    1.2 % in frequency, 4 % in damping (measured 26.09 Hz, ζ 0.324; 26.40 Hz, ζ 0.338)."""
    elbow, machine = _elbow_rule_and_the_machines(tmp_path, at_state=False)
    assert machine.spectral_radius < 0.98
    assert machine.frequency_hz == pytest.approx(elbow.frequency_hz, rel=0.02)
    assert machine.damping_ratio == pytest.approx(elbow.damping_ratio, rel=0.06)
    assert machine.rotor_frequency_hz == pytest.approx(elbow.rotor_frequency_hz, rel=1e-3)


def test_the_machines_rule_sets_the_relays_aside_itself(tmp_path):
    """The elbow as a circuit with its relays in the scene (the torque motor's play, 2 N·m
    of joint friction): the rule takes them out of its copy of the plant and out of what the
    controller believes of the joint's friction, as the elbow's rule does, and judges the
    loop. Before, Newton stopped at a residual of 1e-3 (with the play alone, a pole at 1).
    Its modes are the relay-free scene's to within what differs between them: the
    controller that runs is fitted to its valve with the play, whose flow gain and leakage
    are 1.3 % above the valve's without it (measured: spectral radius 1e-4 apart, the
    contact mode's frequency 3e-4 and damping 1.1 %)."""
    (tmp_path / "kept").mkdir()
    (tmp_path / "out").mkdir()
    _, kept = _elbow_rule_and_the_machines(tmp_path / "kept", at_state=False, relays=True)
    _, out = _elbow_rule_and_the_machines(tmp_path / "out", at_state=False, relays=False)
    assert kept.spectral_radius < 0.98
    assert kept.spectral_radius == pytest.approx(out.spectral_radius, rel=1e-3)
    assert kept.frequency_hz == pytest.approx(out.frequency_hz, rel=1e-2)
    assert kept.damping_ratio == pytest.approx(out.damping_ratio, rel=0.03)


def _machine_rule_on_the_elbow_scene(folder, scene: str):
    """The machine's rule on a shipped elbow scene declared as a one-branch circuit (its
    relays out) under the scene's own impedance controller: the verdict, and the run after
    it (the rule's)."""
    from hydromj.sim.circuit_scene import load_circuit_scene
    from hydromj.sim.machine_control import JointImpedance
    from hydromj.sim.machine_run import MachineRun
    from hydromj.spec import RunSpec
    from tests.test_circuit_jet_pipe import _elbow_scene_as_circuit

    spec = RunSpec(scene=scene)
    with spec.build() as sim:
        c = sim.controller
    vane = JointImpedance.like(c)
    folder.mkdir()
    loaded = load_circuit_scene(_elbow_scene_as_circuit(folder, scene, relays=False))
    run = MachineRun(loaded, duration_s=spec.run.duration_s, impedance={"valve": vane})
    with run:
        return machine_loop_verdict(run), run


def test_the_machines_rule_judges_a_moving_environment_as_its_run_leaves_it(tmp_path):
    """An environment that moves by a driver moves while the rule's run settles, and is held
    as it stands from there on (the elbow's rule finds it so). The swaying pole (±0.01 rad
    at 1 Hz) is then where its last step posed it, 1.6e-5 rad ahead of its mean at the
    settled time (4 s): its loop is the torsional wall's, whose contact it shares, to 1e-6
    (measured: radius 6e-10, frequency 3e-8, damping 9e-8). The brittle roof broke under the
    run's 2 N·m (it gives way at 1.5): its face no longer touches, and the rule judges the
    loop in free space, not the wall's (98 Hz where the wall's contact mode is 26 Hz). The
    rule's run keeps no environment trace and takes the compiled loop again."""
    wall, _ = _machine_rule_on_the_elbow_scene(tmp_path / "wall", "torsional_wall")
    pole, run = _machine_rule_on_the_elbow_scene(tmp_path / "pole", "swaying_pole")
    assert run.compiled_loop and not any(n.startswith("environment/") for n in run.names)
    assert pole.spectral_radius == pytest.approx(wall.spectral_radius, rel=1e-6)
    assert pole.frequency_hz == pytest.approx(wall.frequency_hz, rel=1e-6)
    assert pole.damping_ratio == pytest.approx(wall.damping_ratio, rel=1e-6)
    roof, run = _machine_rule_on_the_elbow_scene(tmp_path / "roof", "brittle_roof")
    face = run.plant.model.geom("face")
    assert face.contype == 0 and face.conaffinity == 0  # broken: it touches nothing
    assert roof.stable and roof.frequency_hz > 2 * wall.frequency_hz
