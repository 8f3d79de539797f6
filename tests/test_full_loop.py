"""The full-loop design rule against the nonlinear plant, on points it was not tuned on.

The rule has one chosen number, the damping floor of a smooth contact (0.1), picked from the
paper's set at K_e = 150 and 200 N·m/rad (θ_e = 0.15 rad); stability itself (spectral radius
below 1) is not tuned at all. The points here vary K_f, K_e and B_d instead.
"""

import math

import numpy as np
import pytest

from hydromj import RunSpec
from hydromj.batch import run_one
from hydromj.design.full_loop import DAMPING_FLOOR, Contact
from hydromj.design.judge import full_loop_verdict
from hydromj.paper.experiments import SPECS_DIR
from hydromj.study.validation import wall_point

BASE = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
RIPPLE_SMOOTH = 0.02
"""A settled contact: the torque's peak-to-peak over the last second under 2 % of its mean."""


def plant_ripple(spec: RunSpec) -> float:
    result = run_one(spec)
    assert result.completed, result.error
    tail = result["contact_torque_nm"][-1000:]
    return float(np.ptp(tail) / abs(np.mean(tail)))


@pytest.mark.parametrize(
    ("stiffness", "torque_gain", "damping", "smooth"),
    [
        (300.0, 20.0, None, True),
        (300.0, 40.0, None, False),
        (500.0, 10.0, None, True),
        (500.0, 25.0, None, False),
        (1000.0, 5.0, None, True),
        (300.0, 50.0, 160.0, False),  # eq. 18 calls this fine; the plant bounces
    ],
)
def test_the_rule_predicts_the_plant(stiffness, torque_gain, damping, smooth):
    spec = wall_point(BASE, stiffness, torque_gain, damping)
    verdict = full_loop_verdict(spec)
    assert verdict.smooth is smooth
    ripple = plant_ripple(spec)  # measured: under 0.001 where smooth, over 0.18 where not
    assert (ripple < RIPPLE_SMOOTH) is smooth, ripple


def test_the_paper_set_stops_being_smooth_where_the_plant_starts_to_ring():
    """At θ_e = 0.15 rad the plant settles at 200 N·m/rad and rings at 210
    (tests/test_robust.py). The rule: smooth at 185, damped below the 0.1 floor from 200 on
    (a little cautious), unstable by 260, the growing mode at 30-40 Hz, the contact against
    the oil column."""
    smooth = full_loop_verdict(BASE, Contact(185.0, 0.15))
    ringing = full_loop_verdict(BASE, Contact(210.0, 0.15))
    growing = full_loop_verdict(BASE, Contact(260.0, 0.15))
    assert smooth.state == "smooth" and ringing.state == "oscillatory"
    assert growing.state == "unstable" and 30.0 < growing.frequency_hz < 40.0
    assert growing.damping_ratio < 0 < ringing.damping_ratio < 0.1 <= smooth.damping_ratio


def test_the_rule_linearises_the_scene_and_the_hand_built_plant_agrees_on_a_wall():
    """On a rigid wall both plants (MuJoCo's scene and the hand-built spring and damper)
    give the same contact mode within a few per cent; on a paddle only the scene sees it."""
    from hydromj.design.full_loop import hand_built_verdict

    wall = wall_point(BASE, 300.0, BASE.impedance.torque_gain)
    scene, hand = full_loop_verdict(wall), hand_built_verdict(wall)
    assert scene.state == hand.state == "unstable"
    assert abs(scene.frequency_hz - hand.frequency_hz) < 0.05 * hand.frequency_hz
    paddle = RunSpec.from_dict({**BASE.to_dict(), "scene": "spring_paddle", "environment": {}})
    assert full_loop_verdict(paddle).state == "unstable"  # the plant limit-cycles here
    assert hand_built_verdict(paddle).state == "smooth"  # a static series spring


def test_a_point_the_plant_cannot_hold_is_a_verdict_with_its_reason():
    """ "No contact" and "the valve cannot hold the load pressure" aborted the whole design
    command (exit 2, half a report). Each is now a verdict: infeasible, with the reason."""
    short = BASE.with_changes({"trajectory.amplitude_rad": 0.05})  # stops short of θ_e 0.1
    none = full_loop_verdict(short)
    assert none.state == "infeasible" and "no contact at the" in none.infeasible
    assert not none.stable and not none.smooth
    # Asked to press 200 N·m: the vane gives D_v P_S ≈ 103 N·m at the most.
    crushing = full_loop_verdict(BASE.with_changes({"desired_torque.torque_nm": 200.0}))
    assert crushing.state == "infeasible"
    assert "cannot hold the contact's load pressure" in crushing.infeasible
    assert " bar" in crushing.infeasible


def test_range_wording_names_the_sub_ranges():
    from hydromj.design.judge import range_wording

    assert range_wording([(50.0, "smooth"), (100.0, "smooth")]) == "smooth over the whole range"
    points = [(50.0, "smooth"), (100.0, "smooth"), (171.0, "oscillatory"), (222.0, "unstable")]
    assert range_wording(points) == "smooth 50-171, oscillatory 171-222, unstable 222-222 N·m/rad"


def test_design_on_an_infeasible_point_is_exit_1_with_the_reason(capsys):
    from hydromj.cli import main

    code = main(["design", "torsional_wall", "--set", "trajectory.amplitude_rad=0.05"])
    captured = capsys.readouterr()
    assert code == 1 and "error" not in captured.err
    assert "full loop  infeasible over the whole range" in captured.out
    assert "no contact at the" in captured.out


def test_design_on_the_readme_point_that_crashed_gives_its_verdict(capsys):
    """K_e 1000, K_f 5, θ_e 0.15, a point of the README's own table: it printed half a
    report and failed (the K_f search met a load the valve cannot hold). Now it reports
    smooth, and the largest K_f as the plant shows it (settled at 6.9, rings at 9.7)."""
    from hydromj.cli import main

    argv = ["design", "torsional_wall", "--set", "environment.angle_rad=0.15"]
    argv += ["--set", "environment.stiffness_nm_rad=1000", "--set", "impedance.torque_gain=5"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    largest = float(out.split("K_f <= ")[1].split(";")[0])
    assert 6.9 < largest < 9.7


def test_the_settling_time_is_the_slowest_pole_and_a_creeping_point_shows_it():
    """ "Smooth" said nothing about how long contact takes to settle. The verdict now carries
    the time to 2 % on the slowest pole: the paper's wall settles within a fraction of a
    second; a B_d ten times the paper's, with its K_d / B_d pole, creeps for seconds."""
    quick = full_loop_verdict(BASE)
    creeping = full_loop_verdict(BASE.with_changes({"impedance.damping_nm_s_rad": 800.0}))
    assert quick.smooth and 0.05 < quick.settling_time_s < 0.5
    assert creeping.settling_time_s > 3 * quick.settling_time_s


def test_the_rotors_own_mode_is_named_and_left_out_of_the_damping_floor(tmp_path):
    """The folded elbow's rotor swings on its shaft at ~600 Hz (aliased by the 1 kHz tick),
    damped about 0.09 by its seal drag and the shaft: the same at any gain, so not the
    loop's to judge. The rule names it (the twist rate carries its motion) and judges the
    contact's mode, far slower. At 1 ms steps it sits below the damping floor (measured
    ζ 0.09; 0.13 at the default 0.25 ms), where judging it would call every contact rough;
    on the tendon elbow MuJoCo's discrete integrator damps the shaft mode away and there is
    none to name."""
    from hydromj.cli import model_file
    from hydromj.environments.builder import write_scene
    from hydromj.sim import load_scene

    spec = wall_point(BASE, 300.0, 20.0, None)
    for step in (None, 1e-3):
        judged = spec if step is None else spec.with_changes({"run.timestep_s": step})
        verdict = full_loop_verdict(judged, kick=False)
        assert verdict.smooth and verdict.frequency_hz < 100.0
        assert 300.0 < verdict.rotor_frequency_hz < 500.0  # aliased below the tick's Nyquist
        assert verdict.rotor_damping_ratio > 0.0
    assert verdict.rotor_damping_ratio < DAMPING_FLOOR  # at 1 ms: it would fail the floor
    path = write_scene(
        load_scene("torsional_wall").environment,
        tmp_path / "tendon.xml",
        model=model_file("elbow_tendon"),
    )
    on_tendon = RunSpec.from_dict({**BASE.to_dict(), "scene": str(path)})
    tendon = full_loop_verdict(wall_point(on_tendon, 300.0, 20.0, None), kick=False)
    assert math.isnan(tendon.rotor_frequency_hz) and tendon.smooth


def test_the_folded_and_the_tendon_elbow_are_one_plant(tmp_path):
    """The contact spec's first 1.5 s (the impact and its settling) on both elbows at 0.1
    ms: the same physics, the rotor and shaft in the actuator's block or in MuJoCo. Bound
    1e-4 rad: the tendon elbow's own first-order error at 0.1 ms (0.44 of its 1.1e-4 rad at
    0.25 ms); measured 4.2e-5 rad over 3 s (docs/benchmark.json, other_elbows)."""
    from hydromj.cli import model_file
    from hydromj.environments.builder import write_scene
    from hydromj.sim import load_scene

    contact = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
    fine = {"run.timestep_s": 1e-4, "run.duration_s": 1.5}
    path = write_scene(
        load_scene("torsional_wall").environment,
        tmp_path / "tendon.xml",
        model=model_file("elbow_tendon"),
    )
    folded = run_one(contact.with_changes(fine))
    tendon = run_one(
        RunSpec.from_dict({**contact.to_dict(), "scene": str(path)}).with_changes(fine)
    )
    assert np.min(folded["contact_torque_nm"]) < -1.0  # well into the wall
    assert np.max(np.abs(folded["theta_rad"] - tendon["theta_rad"])) <= 1e-4
