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
