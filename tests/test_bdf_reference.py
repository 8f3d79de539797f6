"""The MuJoCo-integrated plant against SciPy BDF on the very same hydraulic right-hand side.

Open loop, free space, 0.3 A sine at 1 Hz, zero-order hold at 1 kHz, 1 s. The reference
couples the hydraulics to the same mechanics written in plain Python (vane and link joined by
the shaft spring, vane damping, gravity W sin(theta)); the scene's folded actuator carries the
rotor and shaft in its implicit block, MuJoCo the link. Coulomb friction is switched off in both,
because MuJoCo's dry friction is a soft constraint with no exact ODE twin.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydromj.sim import RunConfig, Simulation, load_scene, run_loop
from hydromj.sim.reference import PlantODE, ReferencePlant
from tests.utils import OpenLoop, modified_scene, no_friction, sine_current

DURATION_S = 1.0
RATE_HZ = 1000.0
CURRENT = sine_current(0.3, 1.0)
TICKS = round(DURATION_S * RATE_HZ)


def reference_plant(scene, method, rtol, atol_relative, wall=None):
    """The same plant as one ODE for ``solve_ivp(method)``, behind the loop's interface."""
    ode = PlantODE(scene, wall=wall)
    atol = ode.atol(atol_relative)

    def solve(f, span, x, args):
        return solve_ivp(f, span, x, method=method, args=args, rtol=rtol, atol=atol)

    return ReferencePlant(ode, solve, 1 / RATE_HZ, scene.name)


def bdf_reference(scene):
    """Traces (theta, p1, p2) at the controller ticks from solve_ivp(BDF), interval by
    interval, through the same loop as the MuJoCo plant."""
    result = run_loop(reference_plant(scene, "BDF", 1e-9, 1e-9), OpenLoop(CURRENT), TICKS)
    return np.column_stack([result["theta_rad"], result["p1_pa"], result["p2_pa"]])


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
    angle, pressure = errors(scene, reference, scene.model.opt.timestep)
    # Issue bounds: 1e-3 rad and 1 % of the supply pressure (measured at the default 0.25 ms
    # step: 1.0e-4 rad, 1.1 kPa; the tendon elbow's held vane gave 5.9e-4 rad, 3.0 kPa).
    assert angle <= 1e-3, angle
    assert pressure <= 0.01 * scene.actuator.params.supply_pressure_pa, pressure


def test_error_shrinks_with_the_step(scene, reference):
    """Second order: halving the step quarters the error (measured ratios 3.78-3.98 from
    1 ms to 0.125 ms, angle and pressure). The rotor rides in the implicit block (SDIRK2),
    and MuJoCo's semi-implicit Euler of the link, its torque taken at the step's start, is
    Störmer-Verlet for positions. (The tendon elbow, its light vane held over each step by
    the hydraulics, was first order: ratios 2.00-2.04.)"""
    steps = (1e-3, 5e-4, 2.5e-4, 1.25e-4)
    found = [errors(scene, reference, dt) for dt in steps]
    for errors_by_step in zip(*found, strict=True):
        ratios = np.array(errors_by_step[:-1]) / np.array(errors_by_step[1:])
        assert np.all((ratios > 3.5) & (ratios < 4.5)), ratios


def test_contact_experiment_agrees_with_the_ode_of_the_same_plant():
    """The paper's contact experiment (impedance control into the wall), friction off: the
    fast path against LSODA on ``PlantODE`` with the wall's closed-form law, 0.6 s (impact at
    0.415 s). Bound 1e-3 rad, the issue's accuracy for the plant (measured 3.4e-4 rad: the
    step splitting plus MuJoCo's soft contact sampled one step late)."""
    from hydromj.paper.experiments import experiment
    from hydromj.sim.scene import environment_numbers

    exp = experiment("contact_cycloid")
    scene = modified_scene(load_scene("torsional_wall"), no_friction)
    env = environment_numbers(scene)
    wall = (env["stiffness_nm_rad"], env["angle_rad"])
    reference = run_loop(
        reference_plant(scene, "LSODA", 1e-7, 1e-9, wall), exp.controller(scene), 600
    )
    result = Simulation(scene, exp.controller(scene), RunConfig(duration_s=0.6)).run()
    assert np.min(result["contact_torque_nm"]) < -1.0  # well into the wall
    assert np.max(np.abs(result["theta_rad"] - reference["theta_rad"])) <= 1e-3


def test_the_default_step_against_a_fine_step_of_the_same_spec():
    """The paper's contact run (3 s) at the default step, and at 1 ms (one MuJoCo step a
    tick), against the same spec at ``run.timestep_s=1e-4``: max |Δθ| ≤ 1e-3 rad and the
    settled contact torque within 1 % (the issue's bounds; measured 5.4e-6 rad and 2e-6 %
    at 0.25 ms, 2.1e-4 rad and 2e-6 % at 1 ms; the tendon elbow at 0.25 ms: 1.1e-4 rad and
    0.03 %)."""
    from hydromj import RunSpec
    from hydromj.batch import run_one
    from hydromj.paper.experiments import SPECS_DIR

    spec = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
    coarse = run_one(spec)  # the scene's default step, written into the shipped spec
    fine = run_one(spec.with_changes({"run.timestep_s": 1e-4}))
    one_step = run_one(spec.with_changes({"run.timestep_s": 1e-3}))
    assert coarse.metadata["spec"]["run"]["timestep_s"] == 2.5e-4
    settled = slice(-500, None)  # the last 0.5 s
    tau_fine = np.mean(fine["contact_torque_nm"][settled])
    for run in (coarse, one_step):
        assert run.completed and fine.completed
        assert np.max(np.abs(run["theta_rad"] - fine["theta_rad"])) <= 1e-3
        tau = np.mean(run["contact_torque_nm"][settled])
        assert abs(tau - tau_fine) <= 0.01 * abs(tau_fine)


def test_the_rigid_elbow_against_bdf_is_first_order_in_the_step(tmp_path):
    """The one-hinge elbow (the reference then integrates one body): first order, halving
    with the step (measured 2.4e-3 rad at its 1 ms step, 5.95e-4 at 0.25 ms: the
    hydraulics integrated with the vane's motion held over each step, as the tendon
    elbow's; the folded elbow, its rotor inside the block, is second order); within the
    bounds at 0.25 ms."""
    from hydromj.cli import model_file
    from hydromj.environments.builder import write_scene

    free = load_scene("free_space")
    path = write_scene(free.environment, tmp_path / "rigid.xml", model=model_file("elbow_rigid"))
    rigid = modified_scene(load_scene(path), no_friction)
    reference = bdf_reference(rigid)
    found = [errors(rigid, reference, dt) for dt in (1e-3, 5e-4, 2.5e-4)]
    for errors_by_step in zip(*found, strict=True):
        ratios = np.array(errors_by_step[:-1]) / np.array(errors_by_step[1:])
        assert np.all((ratios > 1.8) & (ratios < 2.2)), ratios
    angle, pressure = found[-1]
    assert angle <= 1e-3 and pressure <= 0.01 * rigid.actuator.params.supply_pressure_pa
