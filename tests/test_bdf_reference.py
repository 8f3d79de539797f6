"""The MuJoCo-integrated plant against SciPy BDF on the very same hydraulic right-hand side.

Open loop, free space, 0.3 A sine at 1 Hz, zero-order hold at 1 kHz, 1 s. The reference
couples the hydraulics to the same mechanics written in plain Python (vane and link joined by
the shaft spring, vane damping, gravity W sin(theta)). Coulomb friction is switched off in both,
because MuJoCo's dry friction is a soft constraint with no exact ODE twin.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydromj.hydraulics import N_STATES, pack_parameters, rhs, state_scale
from hydromj.hydraulics.steady_state import held_vane_state
from hydromj.sim import RunConfig, Simulation, load_scene
from hydromj.sim.mechanics import link_mechanics
from tests.utils import OpenLoop, modified_scene, no_friction, sine_current

DURATION_S = 1.0
RATE_HZ = 1000.0
CURRENT = sine_current(0.3, 1.0)


def bdf_reference(scene):
    """Traces (theta, p1, p2) at the controller ticks from solve_ivp(BDF), interval by interval."""
    params = scene.actuator.params
    mech = link_mechanics(scene)
    p = pack_parameters(params)
    scale = state_scale(params)
    n = N_STATES
    dydt = np.empty(n)

    def f(_t, x, current):
        y = x[:n]
        vane, vane_speed, theta, omega = x[n:]
        rhs(y, np.array([current, vane, vane_speed]), p, dydt)
        twist = mech.shaft_stiffness_nm_rad * (vane - theta) + mech.shaft_damping_nm_s_rad * (
            vane_speed - omega
        )
        torque = params.displacement_m3_per_rad * (y[7] - y[8])
        vane_acc = (
            torque - mech.vane_damping_nm_s_rad * vane_speed - twist
        ) / mech.vane_inertia_kg_m2
        link_acc = (twist - mech.gravity_torque_nm * math.sin(theta)) / mech.link_inertia_kg_m2
        return np.concatenate([dydt, [vane_speed, vane_acc, omega, link_acc]])

    x = np.concatenate([held_vane_state(params, 0.0), np.zeros(4)])
    atol = np.concatenate([scale * 1e-9, [1e-10] * 4])
    ticks = round(DURATION_S * RATE_HZ)
    out = np.empty((ticks, 3))
    for k in range(ticks):
        t0 = k / RATE_HZ
        out[k] = x[n + 2], x[7], x[8]
        sol = solve_ivp(
            f, (t0, t0 + 1 / RATE_HZ), x, method="BDF", args=(CURRENT(t0),), rtol=1e-9, atol=atol
        )
        assert sol.success, sol.message
        x = sol.y[:, -1]
    return out


@pytest.fixture(scope="module")
def scene():
    return modified_scene(load_scene("free_space"), no_friction)


@pytest.fixture(scope="module")
def reference(scene):
    return bdf_reference(scene)


def errors(scene, reference, timestep_s):
    config = RunConfig(duration_s=DURATION_S, timestep_s=timestep_s, max_substep_s=timestep_s)
    result = Simulation(scene, OpenLoop(CURRENT), config).run()
    angle = np.max(np.abs(result["theta_rad"] - reference[:, 0]))
    pressure = max(
        np.max(np.abs(result["p1_pa"] - reference[:, 1])),
        np.max(np.abs(result["p2_pa"] - reference[:, 2])),
    )
    return angle, pressure


def test_motion_is_large_enough_to_mean_something(reference):
    assert np.ptp(reference[:, 0]) > 0.2  # rad
    assert np.ptp(reference[:, 1]) > 5e5  # Pa


def test_default_step_agrees_with_bdf(scene, reference):
    angle, pressure = errors(scene, reference, 1e-4)
    # Issue bounds: 1e-3 rad and 1 % of the supply pressure.
    assert angle <= 1e-3, angle
    assert pressure <= 0.01 * scene.actuator.params.supply_pressure_pa, pressure


def test_error_shrinks_with_the_step(scene, reference):
    steps = (2.5e-4, 1e-4, 5e-5)
    found = [errors(scene, reference, dt) for dt in steps]
    angles = [a for a, _ in found]
    pressures = [p for _, p in found]
    assert angles[0] > angles[1] > angles[2], angles
    assert pressures[0] > pressures[1] > pressures[2], pressures
