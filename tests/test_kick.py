"""The design rule's kicked settled contact (hydromj.design.kick) against the plant's own runs,
and what each relay the linear loop leaves out does to it.

Points from the stored maps (θ_e = 0.15 rad, 3 s runs of the §5.2 cycloid), measured by
``scripts/relay_check.py`` (docs/relays.json):
- K_e 268, K_f 36: the linear loop is oscillatory (ζ 0.09 at 32 Hz); the plant settles.
- robust, K_e 193, B_d 29.7: the linear loop is smooth (ζ 0.12); the plant limit-cycles at
  28 Hz with a ripple of 5.4 % of its torque.
"""

import math

import numpy as np
import pytest

from hydromj import RunSpec
from hydromj.batch import run_one
from hydromj.design.full_loop import Contact, LoopVerdict
from hydromj.design.judge import full_loop_verdict
from hydromj.design.kick import KICK_FLOOR_RAD_S, KICK_FRACTIONS, kick_settled, kick_speeds
from hydromj.design.linearise import settled_state, with_kicks
from hydromj.design.settled import OSCILLATION_FRACTION, judge_settled
from hydromj.errors import DivergenceError
from hydromj.sim.mujoco_plant import MujocoPlant
from hydromj.study.metrics import trace_metrics
from hydromj.study.validation import wall_point

WALL = RunSpec(scene="torsional_wall")
KE = np.geomspace(100.0, 1000.0, 8)  # the maps' grids
QUIET = wall_point(WALL, float(KE[3]), float(np.geomspace(5.0, 50.0, 8)[6]))
CYCLE = wall_point(
    WALL.with_changes({"controller.variant": "robust"}),
    float(KE[2]),
    50.0,
    float(np.geomspace(20.0, 320.0, 8)[1]),
)
FRICTIONLESS = {"model.friction_torque_nm": 0.0}  # the feed-forward's term goes with the joints'


def plant_settled(spec: RunSpec) -> dict:
    result = run_one(spec)
    assert result.completed, result.error
    return trace_metrics(result, "theta_imp_rad", spec.feedback.current_limit_a)


def test_a_lightly_damped_loop_that_the_friction_holds_still_is_quiet():
    verdict = full_loop_verdict(QUIET)
    assert not verdict.smooth and verdict.stable  # the linear loop alone: oscillatory
    assert verdict.state == "quiet" and verdict.settles
    assert verdict.ripple_nm < OSCILLATION_FRACTION * verdict.contact_torque_nm
    assert not plant_settled(QUIET)["oscillating"]  # the plant settles too (0.01 %)


def test_a_quiet_verdict_reports_the_friction_it_leans_on():
    """A quiet verdict leans on the joints' Coulomb friction: it reports the least share of
    it that still holds the kicked contact still, found by bisection, and the kicks agree
    either side of it (still at the margin, ringing below it by a bisection step)."""
    from hydromj.design.kick import FRICTION_MARGIN_STEPS

    verdict = full_loop_verdict(QUIET)
    margin = verdict.friction_margin
    assert verdict.state == "quiet" and 0.0 < margin <= 1.0
    settled = settled_state(QUIET)
    step = 2.0**-FRICTION_MARGIN_STEPS
    assert not any(k.rings for k in kick_settled(QUIET, settled, friction_scale=margin))
    assert any(k.rings for k in kick_settled(QUIET, settled, friction_scale=margin - step))
    assert math.isnan(full_loop_verdict(WALL).friction_margin)  # smooth: no margin asked


def test_the_play_makes_the_loop_ring_and_the_friction_holds_it():
    """Measured, each relay alone: without Coulomb friction (the joints' and the
    feed-forward's term) the play keeps a cycle of about 3 % going; without the play the
    friction stops the kick dead; without both the linear loop's mode dies as its ζ says."""
    settled = settled_state(QUIET)
    no_play = QUIET.with_changes({"hydraulics.hysteresis_half_width_a": 0.0})

    def rings(spec, friction_scale):
        return kick_settled(spec, settled, friction_scale)[-1].rings

    assert rings(QUIET.with_changes(FRICTIONLESS), friction_scale=0.0)
    assert not rings(no_play, friction_scale=1.0)
    assert not rings(no_play.with_changes(FRICTIONLESS), friction_scale=0.0)
    assert not rings(QUIET, friction_scale=1.0)


def test_a_cycle_the_linear_loop_misses_is_oscillatory_with_the_plants_amplitude():
    """The kicked contact and the run are the same plant in the same limit cycle, judged
    over a second each: amplitude within 10 % (measured 2 %), frequency within 1 Hz (the
    resolution of a one-second window)."""
    verdict = full_loop_verdict(CYCLE)
    assert verdict.smooth  # the linear loop alone calls it smooth
    assert verdict.state == "oscillatory" and not verdict.settles
    plant = plant_settled(CYCLE)
    assert plant["oscillating"]
    assert verdict.ripple_nm == pytest.approx(plant["ripple_nm"], rel=0.1)
    assert abs(verdict.ripple_frequency_hz - plant["ripple_frequency_hz"]) <= 1.0
    assert verdict.ripple_current_a > CYCLE.hydraulics.hysteresis_half_width_a  # out of the play


def test_the_paper_set_at_200_is_quiet_and_at_210_rings_as_the_plant_does():
    """The plant settles at 200 N·m/rad and rings at 210 (tests/test_robust.py); the linear
    loop alone calls both oscillatory (ζ 0.086 and 0.067)."""
    base = wall_point(WALL, 200.0, 50.0)
    quiet = full_loop_verdict(base)
    ringing = full_loop_verdict(base, Contact(210.0, 0.15))
    assert quiet.state == "quiet" and not quiet.smooth
    assert ringing.state == "oscillatory" and 30.0 <= ringing.ripple_frequency_hz <= 34.0


def test_searches_judge_the_linear_loop_alone_and_name_it():
    verdict = full_loop_verdict(QUIET, kick=False)
    assert not verdict.kicked and math.isnan(verdict.ripple_nm)
    assert verdict.state == "oscillatory"  # the linear loop's word, unchanged


def test_an_infeasible_point_is_not_kicked():
    verdict = full_loop_verdict(WALL.with_changes({"desired_torque.torque_nm": 200.0}))
    assert verdict.state == "infeasible" and not verdict.kicked


def test_the_kicks_scale_with_the_trajectorys_peak_speed():
    # The §5.2 cycloid rises 0.3 rad in 1 s: its peak speed is 2 × 0.3 / 1 = 0.6 rad/s.
    assert kick_speeds(WALL) == pytest.approx(tuple(f * 0.6 for f in KICK_FRACTIONS), rel=1e-6)
    still = WALL.with_changes({"trajectory.kind": "step"})  # a step's derivatives are zero
    assert kick_speeds(still) == pytest.approx(tuple(f * KICK_FLOOR_RAD_S for f in KICK_FRACTIONS))


def test_a_kicked_run_that_fails_rings_and_says_why(monkeypatch):
    settled = settled_state(QUIET)

    def diverge(self):
        raise DivergenceError("the test's plant diverged", 1.0)

    monkeypatch.setattr(MujocoPlant, "advance", diverge)
    kicks = kick_settled(QUIET, settled)
    assert all(k.rings and "the test's plant diverged" in k.error for k in kicks)
    linear = LoopVerdict(True, 0.9, 30.0, 0.3, 0.2, 5.0)
    judged = with_kicks(linear, kicks)
    assert judged.state == "oscillatory" and "diverged" in judged.kick_error


def test_verdict_states_from_the_linear_loop_and_the_kick():
    smooth = LoopVerdict(True, 0.9, 30.0, 0.3, 0.2, 5.0)
    light = LoopVerdict(True, 0.99, 30.0, 0.05, 0.2, 5.0)
    growing = LoopVerdict(False, 1.01, 30.0, -0.01, 0.2, 5.0)
    still = {"kicked_rad_s": 0.6}
    rang = {"kicked_rad_s": 0.6, "rings_from_rad_s": 0.03}
    states = {
        (name, kick): LoopVerdict(**{**v.__dict__, **extra}).state
        for name, v in {"smooth": smooth, "light": light, "growing": growing}.items()
        for kick, extra in {"none": {}, "still": still, "rang": rang}.items()
    }
    assert states == {
        ("smooth", "none"): "smooth",
        ("smooth", "still"): "smooth",
        ("smooth", "rang"): "oscillatory",
        ("light", "none"): "oscillatory",
        ("light", "still"): "quiet",
        ("light", "rang"): "oscillatory",
        ("growing", "none"): "unstable",
        ("growing", "still"): "quiet",
        ("growing", "rang"): "unstable",
    }


def test_the_settled_judgement_measures_a_sine_about_its_trend():
    t = np.arange(1000) * 1e-3
    creeping = 4.0 + 0.5 * t  # settling slowly: no ripple
    # A cosine over whole periods, sampled on its crests: the fitted line takes up next to
    # nothing of it (0.3 % measured; a sine's slope would take 3 %).
    ringing = creeping + 0.1 * np.cos(2 * np.pi * 25.0 * t)
    assert judge_settled(creeping, 1e-3).ripple_nm == pytest.approx(0.0, abs=1e-12)
    judged = judge_settled(ringing, 1e-3)
    assert judged.ripple_nm == pytest.approx(0.1, rel=0.01) and judged.oscillating
    assert judged.frequency_hz == 25.0 and judged.touching
    lost = judge_settled(np.where(t < 0.5, 4.0, 0.0), 1e-3)
    assert not lost.touching and lost.oscillating


def test_a_paddles_range_is_judged_in_its_scene_through_its_spring():
    """A felt K_e below the face's comes from the paddle's spring (K in series with the
    face): the scene judges it, kicked; at or above the face's no spring gives it, and the
    hand-built plant (linear only) stands in."""
    from hydromj.design.judge import HAND_BUILT_PLANT, MUJOCO_PLANT, in_scene, judge

    paddle = RunSpec(scene="spring_paddle")
    env = paddle.environment
    softer = Contact(0.5 * env.stiffness_felt_nm_rad(), env.contact_angle_rad)
    moved = in_scene(paddle, softer)
    assert moved is not None
    assert moved.environment.stiffness_felt_nm_rad() == pytest.approx(softer.stiffness_nm_rad)
    assert moved.environment.contact_stiffness_nm_rad == env.contact_stiffness_nm_rad
    verdict, _, plant = judge(paddle, softer)
    assert plant == MUJOCO_PLANT and verdict.kicked
    # A damped face is not this paddle's: its damper is the spring's (even at B = 0, where
    # setting it would have passed unnoticed), so the scene cannot take the contact.
    undamped = paddle.with_changes({"environment.damping_nm_s_rad": 0.0})
    assert in_scene(undamped, Contact(softer.stiffness_nm_rad, softer.angle_rad, 5.0)) is None
    beyond = Contact(2.0 * env.contact_stiffness_nm_rad, env.contact_angle_rad)
    assert in_scene(paddle, beyond) is None
    verdict, _, plant = judge(paddle, beyond)
    assert plant == HAND_BUILT_PLANT and not verdict.kicked


def test_a_tick_starts_from_the_reset_state_until_a_start_replaces_it():
    """A search's next point starts Newton from a neighbour's vector, with no run behind it:
    the ticks then start from MuJoCo's freshly reset integration state (the controls, the
    applied forces, the warm start and the actuator's user data), never from uninitialised
    memory."""
    import mujoco

    from hydromj.design.kick import STATE_SIGNATURE
    from hydromj.design.linearise import _Tick

    tick = _Tick(QUIET)
    try:
        m, d = tick.sim.model, tick.sim.data
        reset = np.empty(mujoco.mj_stateSize(m, STATE_SIGNATURE))
        mujoco.mj_getState(m, d, reset, STATE_SIGNATURE)
        assert np.array_equal(tick.base, reset)
    finally:
        tick.close()


def test_a_small_kicks_cycle_is_reported_even_where_the_large_kick_dies():
    from hydromj.design.kick import Kick

    linear = LoopVerdict(True, 0.99, 30.0, 0.05, 0.2, 5.0)
    small = Kick(0.03, True, 5.0, 0.2, 0.05, 31.0)
    large = Kick(0.6, False, 5.0, 1e-4, 1e-5, 0.0)
    judged = with_kicks(linear, (small, large))
    assert judged.state == "oscillatory" and judged.rings_from_rad_s == 0.03
    assert (judged.ripple_nm, judged.ripple_frequency_hz) == (0.2, 31.0)
    assert judged.kicked_rad_s == 0.6
