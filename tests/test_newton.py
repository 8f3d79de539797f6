"""The design rules' one Newton against maps whose fixed points are known in closed form: an
affine map (exact in one step, to rounding: 1e-12 relative), a state on the Pa scale
coupled to one on the rad scale (the scaling keeps the small one's step), cos (the Dottie
number), the halving where a full step overshoots, a domain the map refuses, and the states
it holds."""

import math

import numpy as np
import pytest

from hydromj.design.differences import central_differences
from hydromj.design.newton import (
    SETTLED_RESIDUAL,
    TOLERANCE,
    fixed_point,
    moving,
    residual,
    scale_of,
)
from hydromj.errors import HydromjError

DOTTIE = 0.7390851332151607  # the fixed point of cos [rad]


def _solve(tick, x, steps, known=None):
    steps = np.asarray(steps, dtype=float)
    x = np.asarray(x, dtype=float)

    def jacobian(state):
        return central_differences(tick, state, steps, known)

    return fixed_point(tick, x, scale_of(x, steps), jacobian, known)


def test_an_affine_maps_fixed_point_is_found_in_one_step():
    a = np.array([[0.5, 0.2], [-0.1, 0.9]])
    b = np.array([1.0, -2.0])
    calls = []

    def tick(x):
        calls.append(1)
        return a @ x + b

    # steps of 1e-3: central differences of an affine map are exact but for rounding
    x, left = _solve(tick, [0.0, 0.0], [1e-3, 1e-3])
    assert x == pytest.approx(np.linalg.solve(np.eye(2) - a, b), rel=1e-12)
    assert left < TOLERANCE
    # the start's residual, the Jacobian's 4 differences, the step's move, its trial: done
    assert len(calls) == 7


def test_states_twenty_decades_apart_are_each_solved_on_their_scale():
    """A pressure [Pa] near 2e7 beside an angle [rad] near 1e-3, coupled by 1e9 Pa/rad (a
    stiff contact's): unscaled, the system's singular values span 19 decades and the
    least-squares solve gets the angle's step wrong (checked below)."""
    pressure, angle = 2.0e7, 1.0e-3

    def tick(x):
        p, theta = x
        return np.array(
            [0.5 * p + 0.5 * pressure + 1e9 * (theta - angle), 0.5 * theta + 0.5 * angle]
        )

    x, left = _solve(tick, [1.5e7, 0.0], [100.0, 1e-7])
    assert x[0] == pytest.approx(pressure, rel=1e-12)
    assert x[1] == pytest.approx(angle, rel=1e-9)
    assert left < TOLERANCE
    unscaled = np.array([[-0.5, 1e9], [0.0, -0.5]])
    lost = np.linalg.lstsq(unscaled, -(tick(np.array([1.5e7, 0.0])) - [1.5e7, 0.0]), rcond=None)
    assert abs(lost[0][1] - angle) > 0.1 * angle  # unscaled, the angle's step is lost


def test_cos_converges_to_the_dottie_number():
    x, left = _solve(lambda x: np.cos(x), [0.2], [1e-6])
    assert x[0] == pytest.approx(DOTTIE, rel=1e-9)
    assert left < SETTLED_RESIDUAL


def _toward_one(x):
    """``tick(x) = x - arctan(x - 1)``: its fixed point is 1; a full Newton step from
    ``|x - 1| > 1.39`` overshoots further than it started (the classic divergence)."""
    return x - np.arctan(x - 1.0)


def test_a_step_that_overshoots_is_halved_until_the_residual_falls():
    x, left = _solve(_toward_one, [4.0], [1e-6])
    assert x[0] == pytest.approx(1.0, abs=4.0 * TOLERANCE)  # the tolerance on the start's scale
    assert left < SETTLED_RESIDUAL


def test_a_step_out_of_the_maps_domain_counts_as_no_better_and_is_halved():
    """The map refuses a negative state (a pressure below 0): from 4 the full step lands at
    -8.5, a halved one inside the domain."""

    def tick(x):
        if x[0] < 0:
            raise HydromjError("pressure below 0")
        return _toward_one(x)

    assert residual(tick, np.array([-1.0]), np.array([1.0])) == math.inf
    x, left = _solve(tick, [4.0], [1e-6])
    assert x[0] == pytest.approx(1.0, abs=4.0 * TOLERANCE)
    assert left < SETTLED_RESIDUAL


def test_states_not_known_and_states_the_tick_never_moves_are_held():
    def tick(x):
        return np.array([0.5 * x[0] + 1.0, x[1], x[2] * 0.0 + 7.0])

    known = np.array([True, True, False])
    steps = [2.0**-20, 2.0**-20, 0.0]  # binary: 3 ± h and their difference exact, the row 1's
    x, left = _solve(tick, [0.0, 3.0, math.nan], steps, known)
    assert x[0] == pytest.approx(2.0, rel=1e-12)
    assert x[1] == 3.0  # a row of the identity: held, never stepped
    assert math.isnan(x[2])  # not known: never read, never stepped
    assert left < TOLERANCE
    a = central_differences(tick, np.array([2.0, 3.0, 0.0]), steps, known)
    assert moving(a, known).tolist() == [True, False, False]
    assert moving(a).tolist() == [True, False, True]
