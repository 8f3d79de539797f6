"""The position servos (:mod:`hydromj.control.servo`): the controller of a circuit's run,
with the protocol every machine's controller has (reset, update to currents, the state the
design rule differences)."""

import numpy as np
import pytest

from hydromj.control.servo import CylinderServoParams, PositionServos


def test_each_servo_is_its_gains_on_its_errors_clipped_to_its_valve():
    """At t = 0.5 s on a ramp from 0 to 1 over 1 s (minimum jerk: x = 0.5, v = 1.875 /s):
    ``K_p (x_ref - x) + K_v (v_ref - v)``, the second clipped at its 0.01 A."""
    ramp = np.array([[0.0, 0.0], [1.0, 1.0]])
    servos = PositionServos([ramp, ramp], [(0.2, 0.01), (5.0, 0.0)], [1.0, 0.01])
    servos.reset(1e-3)
    currents, refs = servos.update(0.5, [0.4, 0.4], [1.0, 1.0])
    assert refs[0] == pytest.approx((0.5, 1.875), rel=1e-12)
    assert currents[0] == pytest.approx(0.2 * 0.1 + 0.01 * 0.875, rel=1e-12)
    assert currents[1] == 0.01  # 5 A/unit on 0.1: clipped
    currents, _ = servos.update(0.5, [0.6, 0.6], [1.0, 1.0])
    assert currents[1] == -0.01


def test_the_servos_carry_no_state_for_the_rule():
    servos = PositionServos(
        [np.array([[0.0, 0.1]])], [CylinderServoParams().gains("cylinder")], [0.01]
    )
    assert servos.state_vector().size == 0 and servos.state_steps().size == 0
    servos.set_state_vector(np.zeros(0))


@pytest.mark.parametrize("scene", ["boom_ground", "arm_wall_press"])
def test_every_machines_controller_has_the_protocol(scene):
    """A circuit's run ticks its servos, an arm's its impedance controller: both take reset,
    update, state_vector, set_state_vector and state_steps (a step per state, 0 for a
    constant), which the run hands the design rule."""
    import hydromj

    with hydromj.describe(scene, {"run.duration_s": 0.01}).build() as run:
        controller = run.controller
        for method in ("reset", "update", "state_vector", "set_state_vector", "state_steps"):
            assert callable(getattr(controller, method)), method
        state = run.controller_state()
        assert len(run.controller_steps()) == len(state)
        run.set_controller_state(state)
        np.testing.assert_array_equal(run.controller_state(), state, strict=False)
