"""Trajectories and desired-torque profiles: their derivatives are the derivatives of their
angles (central differences away from the kinks), and they go where they say."""

import numpy as np
import pytest

from hydromj.control import ConstantTorque, Cycloid, InOut, Ramp, RampTorque, Sine
from hydromj.errors import ParameterError

H = 1e-6  # [s] central-difference step


def central(f, t):
    return (f(t + H) - f(t - H)) / (2 * H)


@pytest.mark.parametrize(
    "trajectory",
    [Cycloid(), InOut(), InOut(retract_rad=0.05, taps=2, hold_time_s=0.0), Sine(), Ramp()],
    ids=lambda t: type(t).__name__,
)
def test_derivatives_match_the_angle(trajectory):
    for t in np.linspace(0.013, 2.97, 57):
        sp = trajectory(t)
        np.testing.assert_allclose(
            sp.velocity_rad_s, central(lambda s: trajectory(s).angle_rad, t), atol=1e-5
        )
        if isinstance(trajectory, Ramp):
            continue  # piecewise linear: no acceleration
        np.testing.assert_allclose(
            sp.acceleration_rad_s2, central(lambda s: trajectory(s).velocity_rad_s, t), atol=1e-3
        )
        np.testing.assert_allclose(
            sp.jerk_rad_s3, central(lambda s: trajectory(s).acceleration_rad_s2, t), atol=1e-1
        )


def test_in_out_taps_press_and_retract_then_rest():
    tr = InOut(press_rad=0.3, retract_rad=0.0, taps=3, move_time_s=0.3, hold_time_s=0.2)
    assert tr(0.0).angle_rad == 0.0
    for tap in range(3):
        assert tr(tap + 0.4).angle_rad == 0.3  # pressed, holding
        assert tr(tap + 0.9).angle_rad == 0.0  # retracted, holding
    assert tr(10.0).angle_rad == 0.0 and tr(10.0).velocity_rad_s == 0.0
    # Smooth at every seam: zero velocity where each move starts and ends.
    for seam in (0.3, 0.5, 0.8, 1.0, 1.3):
        assert abs(tr(seam).velocity_rad_s) < 1e-9
    with pytest.raises(ParameterError, match="whole number"):
        InOut(taps=2.5)


def test_ramp_sine_and_torque_profiles_go_where_they_say():
    assert Ramp(amplitude_rad=0.3, rise_time_s=1.0)(0.5).angle_rad == pytest.approx(0.15)
    assert Ramp()(5.0).angle_rad == 0.3
    assert Sine(amplitude_rad=0.1, frequency_hz=1.0)(0.25).angle_rad == pytest.approx(0.1)
    ramp = RampTorque(torque_nm=2.0, rise_time_s=0.5, start_s=1.0)
    assert ramp(0.5).torque_nm == 0.0 and ramp(1.25).torque_nm == pytest.approx(1.0)
    assert ramp(1.25).rate_nm_s == pytest.approx(4.0) and ramp(3.0).torque_nm == 2.0
    assert ConstantTorque(torque_nm=1.0, start_s=0.5)(0.4).torque_nm == 0.0


def test_each_kind_says_when_it_stops_moving():
    """When the setpoints come to rest [s] (what the design rule of a machine's vane needs):
    a step at its start, a rise or ramp at its end, taps after their last retraction, a
    swinging sine never; the torque profiles alike."""
    import math

    from hydromj.control.trajectories import (
        ConstantTorque,
        Cycloid,
        InOut,
        Ramp,
        RampTorque,
        Sine,
        Step,
        moves_until_s,
    )

    assert moves_until_s(Step(start_s=0.2)) == 0.2
    assert moves_until_s(Cycloid(rise_time_s=1.0, start_s=0.5)) == 1.5
    assert moves_until_s(Ramp(rise_time_s=2.0)) == 2.0
    taps = InOut(taps=2, move_time_s=0.3, hold_time_s=0.2, start_s=0.1)
    assert moves_until_s(taps) == pytest.approx(0.1 + 2 * 1.0 - 0.2)
    assert taps(moves_until_s(taps)).angle_rad == pytest.approx(taps.retract_rad)
    assert moves_until_s(Sine()) == math.inf
    assert moves_until_s(Sine(amplitude_rad=0.0, start_s=0.3)) == 0.3
    assert moves_until_s(ConstantTorque(start_s=0.4)) == 0.4
    assert moves_until_s(RampTorque(rise_time_s=0.5, start_s=1.0)) == 1.5
    assert moves_until_s(lambda t: None) == math.inf  # not built in: it may never stop
