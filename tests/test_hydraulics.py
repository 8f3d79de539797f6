"""Steady states and limits of the truth model, integrated vs predicted by the algebra."""

import dataclasses

import numpy as np
import pytest

from hydromj.errors import ParameterError
from hydromj.hydraulics import N_STATES, advance, pack_parameters, state_scale
from hydromj.hydraulics.layout import CHAMBER1_PRESSURE as P1
from hydromj.hydraulics.layout import CHAMBER2_PRESSURE as P2
from hydromj.hydraulics.steady_state import held_vane_state, no_load_speed
from hydromj.hydraulics.truth_model import overlap_area
from hydromj.params import HydraulicParams, replace_checked
from hydromj.sim import RunConfig, Simulation, load_scene
from hydromj.sim.mechanics import link_mechanics
from tests.utils import OpenLoop, modified_scene, random_hydraulic_state

PARAMS = HydraulicParams()


def integrate(y0, current_a, vane_speed=0.0, duration_s=0.1):
    """Integrate the hydraulics alone with the vane held (or turning at a fixed speed)."""
    out = np.empty(N_STATES)
    ok = advance(
        y0,
        np.array([current_a, 0.0, vane_speed]),
        pack_parameters(PARAMS),
        state_scale(PARAMS),
        duration_s,
        1e-4,
        out,
    )
    assert ok
    return out


def test_overlap_area_limits():
    r = 1e-3
    assert overlap_area(0.0, r) == pytest.approx(np.pi * r * r, rel=1e-12)
    assert overlap_area(2 * r, r) == 0.0
    # Two unit circles one radius apart overlap by 2 pi / 3 - sqrt(3) / 2.
    assert overlap_area(r, r) == pytest.approx((2 * np.pi / 3 - np.sqrt(3) / 2) * r * r, rel=1e-12)


def test_null_pressures_settle_to_the_orifice_law_prediction():
    y0 = held_vane_state(PARAMS, 0.0).copy()
    y0[P1], y0[P2] = 15e6, 5e6  # disturbed
    settled = integrate(y0, 0.0, duration_s=0.2)
    predicted = held_vane_state(PARAMS, 0.0)
    # Symmetric valve: both chambers at the same null pressure, near (P_S + P_R) / 2.
    assert predicted[P1] == pytest.approx(predicted[P2], rel=1e-9)
    mid = 0.5 * (PARAMS.supply_pressure_pa + PARAMS.return_pressure_pa)
    assert abs(predicted[P1] - mid) < 0.05 * PARAMS.supply_pressure_pa
    # Newton converges to 1e-10 of the state scale; measured agreement is 5e-15.
    np.testing.assert_allclose(settled[[P1, P2]], predicted[[P1, P2]], rtol=1e-9)


@pytest.mark.parametrize("current_a", [1.0, -1.0])
def test_blocked_vane_goes_to_supply_and_return(current_a):
    settled = integrate(held_vane_state(PARAMS, 0.0), current_a, duration_s=0.1)
    high, low = (settled[P1], settled[P2]) if current_a > 0 else (settled[P2], settled[P1])
    ps, pr = PARAMS.supply_pressure_pa, PARAMS.return_pressure_pa
    # Within the drop that leakage (clearance spill, R_v) costs: a few per cent of P_S.
    assert ps - 0.05 * ps < high < ps
    assert pr < low < pr + 0.05 * ps
    effective = current_a - np.sign(current_a) * PARAMS.hysteresis_half_width_a
    # Newton converges to 1e-10 of the state scale; measured agreement is 1e-11.
    np.testing.assert_allclose(
        settled[[P1, P2]], held_vane_state(PARAMS, effective)[[P1, P2]], rtol=1e-9
    )


def test_pressures_stay_positive_when_the_vane_draws_a_vacuum():
    # Valve at null while the vane turns at -10 rad/s: chamber 2 grows faster than the valve
    # refills it. The entrained-air bulk modulus keeps its pressure above zero, unclamped.
    y = integrate(held_vane_state(PARAMS, 0.0), 0.0, vane_speed=-10.0, duration_s=0.2)
    assert 0.0 < y[P2] < 0.05 * PARAMS.return_pressure_pa


def test_no_load_speed_matches_the_orifice_law_in_mujoco():
    def free_running(model):
        model.opt.gravity[:] = 0.0
        model.dof_frictionloss[:] = 0.0

    scene = modified_scene(load_scene("free_space"), free_running)
    current = 0.3
    result = Simulation(scene, OpenLoop(lambda t: current), RunConfig(duration_s=0.15)).run()
    measured = np.mean(result["omega_rad_s"][-20:])
    mech = link_mechanics(scene)  # the rotor's seal drag and the link's
    damping = mech.vane_damping_nm_s_rad + mech.link_damping_nm_s_rad
    effective = current - PARAMS.hysteresis_half_width_a
    predicted, _ = no_load_speed(PARAMS, effective, damping)
    # What is left is the first-order splitting of hydraulics and mechanics at dt = 1e-4 s
    # (measured 3e-5); a wrong orifice, line or leakage term would show at the 1e-2 level.
    assert measured == pytest.approx(predicted, rel=1e-3)
    assert np.ptp(result["omega_rad_s"][-20:]) < 1e-3 * predicted  # it is steady


def test_parameters_are_validated():
    with pytest.raises(ParameterError, match=r"bulk_modulus_pa = -1.0 .*\[1e\+07, 1e\+11\] Pa"):
        replace_checked(PARAMS, {"bulk_modulus_pa": -1.0})
    with pytest.raises(ParameterError, match="supply_pressure_pa"):
        dataclasses.replace(PARAMS, supply_pressure_pa=float("nan"))
    with pytest.raises(ParameterError, match="unknown parameter 'bulk'"):
        replace_checked(PARAMS, {"bulk": 1.0})
    with pytest.raises(ParameterError, match="below supply"):
        dataclasses.replace(PARAMS, supply_pressure_pa=5e6, return_pressure_pa=6e6)


def test_the_analytic_jacobian_is_the_finite_difference_one():
    """The step's analytic Jacobian against forward differences of the same right-hand side
    on 300 random states (currents beyond the rated one, the jet over both receivers and
    past them, pressures from near zero to supply, any line flow and vane motion). Bound
    1e-5 of the largest entry: forward differences of step 1e-7 (scaled) carry a truncation
    error of about 1e-7 times the curvature; measured worst 3.9e-6 (near the laminar
    transition of an orifice, where the curvature is largest)."""
    from hydromj.hydraulics.integrator import finite_difference_jacobian, scaled_jacobian
    from hydromj.hydraulics.layout import pack_parameters, state_scale
    from hydromj.sim import load_scene

    hp = load_scene("free_space").actuator.params
    p, scale = pack_parameters(hp), state_scale(hp)
    rng = np.random.default_rng(1)
    for _ in range(300):
        y = np.empty(9)
        random_hydraulic_state(rng, hp, scale, y)
        u = np.array([rng.uniform(-1.2, 1.2), rng.uniform(-1.0, 1.0), rng.normal() * 3.0])
        analytic = scaled_jacobian(y, u, p, scale)
        differences = finite_difference_jacobian(y, u, p, scale)
        largest = max(1.0, np.max(np.abs(differences)))
        assert np.max(np.abs(analytic - differences)) <= 1e-5 * largest


def test_the_steady_state_is_solved_once_and_handed_out_fresh():
    """Held states are cached per parameter set (a batch's runs share them): each call gets
    its own array, so a caller that writes into it changes nothing for the next."""
    hp = load_scene("free_space").actuator.params
    first = held_vane_state(hp, 0.0)
    kept = first.copy()
    first[:] = -1.0
    again = held_vane_state(hp, 0.0)
    np.testing.assert_array_equal(again, kept)
    other = held_vane_state(dataclasses.replace(hp, supply_pressure_pa=1.5e7), 0.0)
    assert not np.array_equal(other, again)  # another parameter set, another solve
