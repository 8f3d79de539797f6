"""A folded actuator's implicit block (hydraulics, vane rotor, shaft): its Jacobian, its
statics, and its step against SciPy BDF on the same equations."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydromj.hydraulics.integrator import (
    advance,
    derivative,
    finite_difference_jacobian,
    scaled_jacobian,
)
from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    CHAMBER2_PRESSURE,
    LINK_ANGLE,
    N_BLOCK_STATES,
    N_ROTOR_STATES,
    N_STATES,
    ROTOR_ANGLE,
    ROTOR_SPEED,
    activation_size,
    block_scale,
    pack_parameters,
)
from hydromj.hydraulics.rotor import shaft_torque
from hydromj.hydraulics.steady_state import held_vane_state
from hydromj.params import HydraulicParams, RotorParams
from tests.utils import random_hydraulic_state

HYDRAULICS = HydraulicParams()
ROTOR = RotorParams(
    inertia_kg_m2=2e-3,
    damping_nm_s_rad=1.0,
    shaft_stiffness_nm_rad=2.5e4,
    shaft_damping_nm_s_rad=0.3,
)
P = pack_parameters(HYDRAULICS, ROTOR)
SCALE = block_scale(HYDRAULICS)


def block_state(current_a: float = 0.0, link_angle: float = 0.0) -> np.ndarray:
    z = np.zeros(N_BLOCK_STATES)
    z[:N_STATES] = held_vane_state(HYDRAULICS, current_a)
    z[ROTOR_ANGLE] = z[LINK_ANGLE] = link_angle
    return z


def test_the_rotor_is_packed_and_sized():
    assert activation_size(P) == N_ROTOR_STATES
    assert activation_size(pack_parameters(HYDRAULICS)) == N_STATES
    assert pack_parameters(HYDRAULICS)[: len(P) - 4].tolist() == P[: len(P) - 4].tolist()


def test_the_block_jacobian_is_the_finite_difference_one():
    """The analytic Jacobian of the folded block against forward differences on 200 random
    states; bound 1e-5 of the largest entry, as the hydraulics' own (test_hydraulics)."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        z = np.empty(N_BLOCK_STATES)
        random_hydraulic_state(rng, HYDRAULICS, SCALE, z)
        z[LINK_ANGLE] = rng.uniform(-1.0, 1.0)
        z[ROTOR_ANGLE] = z[LINK_ANGLE] + rng.normal() * 1e-3
        z[ROTOR_SPEED] = rng.normal() * 3.0
        u = np.array([rng.uniform(-1.2, 1.2), z[LINK_ANGLE], rng.normal() * 3.0])
        analytic = scaled_jacobian(z, u, P, SCALE)
        differences = finite_difference_jacobian(z, u, P, SCALE)
        largest = max(1.0, np.max(np.abs(differences)))
        assert np.max(np.abs(analytic - differences)) <= 1e-5 * largest


def test_a_held_link_twists_the_shaft_by_the_pressure_torque():
    """Link held (speed 0) at 0.2 rad, valve at 0.1 A: the rotor settles where the shaft
    carries the blocked vane's torque, θ_v − θ = D_v (P1 − P2) / K_s, to the Newton
    tolerance's order (1e-9 of the twist)."""
    z = block_state(0.1, link_angle=0.2)
    z[ROTOR_ANGLE] = 0.2
    end = np.empty(N_BLOCK_STATES)
    assert advance(z, np.array([0.1, 0.2, 0.0]), P, SCALE, 0.2, 5e-4, end)
    torque = HYDRAULICS.displacement_m3_per_rad * (end[CHAMBER1_PRESSURE] - end[CHAMBER2_PRESSURE])
    twist = end[ROTOR_ANGLE] - 0.2
    assert twist == pytest.approx(torque / ROTOR.shaft_stiffness_nm_rad, rel=1e-6)
    assert shaft_torque(end[ROTOR_ANGLE], end[ROTOR_SPEED], 0.2, 0.0, P) == pytest.approx(
        torque, rel=1e-6
    )
    assert end[LINK_ANGLE] == 0.2  # a link at rest stays where it is


def test_the_block_step_converges_to_bdf():
    """The block from the 0.3 A blocked steady state, its shaft twisted to carry the
    pressure torque, with the link turning at 0.5 rad/s as the block assumes, against BDF
    at rtol 1e-11 on the same right-hand side. Second order once its sub-steps resolve the
    rotor's mode (~3.9e3 rad/s with the oil's stiffness): at 0.01 s, halving a 0.1 ms
    sub-step cuts the rotor angle's error at least threefold (measured 4.4x, 5.3e-7 to
    1.2e-7 rad); coarser sub-steps damp that mode rather than follow it (2.5e-6 rad at 1 ms,
    0.2 % of the 1.4e-3 rad twist) and, once it has rung out (0.1 s), every sub-step from
    1 ms down is on BDF's track to 1e-12 rad (measured 4e-15)."""
    u = np.array([0.3, 0.0, 0.5])
    z0 = block_state(0.3)
    z0[ROTOR_ANGLE] = (
        HYDRAULICS.displacement_m3_per_rad
        * (z0[CHAMBER1_PRESSURE] - z0[CHAMBER2_PRESSURE])
        / ROTOR.shaft_stiffness_nm_rad
    )

    def f(_t, z):
        out = np.empty(N_BLOCK_STATES)
        derivative(z, u, P, out)
        return out

    def error(duration_s: float, substep_s: float) -> float:
        end = np.empty(N_BLOCK_STATES)
        assert advance(z0, u, P, SCALE, duration_s, substep_s, end)
        assert end[LINK_ANGLE] == pytest.approx(0.5 * duration_s, rel=1e-12)
        return abs(end[ROTOR_ANGLE] - references[duration_s][ROTOR_ANGLE])

    references = {
        t: solve_ivp(f, (0.0, t), z0, method="BDF", rtol=1e-11, atol=SCALE * 1e-13).y[:, -1]
        for t in (0.01, 0.1)
    }
    assert error(0.01, 5e-5) < error(0.01, 1e-4) / 3
    assert error(0.01, 1e-3) < 1e-5
    for substep in (1e-3, 5e-4, 2e-4):
        assert error(0.1, substep) < 1e-12


def stiffened_wall(folder, stiffness_nm_rad: float):
    """The wall scene around the folded elbow with its shaft's stiffness changed."""
    from hydromj.resources import MODELS_DIR, SCENES_DIR

    model = (MODELS_DIR / "sarcos_elbow" / "elbow.xml").read_text()
    shipped = 'shaft_stiffness_nm_rad" data="2.5e4"'
    assert shipped in model
    (folder / "models").mkdir()
    (folder / "models" / "elbow.xml").write_text(
        model.replace(shipped, f'shaft_stiffness_nm_rad" data="{stiffness_nm_rad}"')
    )
    (folder / "scenes").mkdir()
    scene = (SCENES_DIR / "torsional_wall.xml").read_text()
    path = folder / "scenes" / "wall.xml"
    path.write_text(scene.replace("../models/sarcos_elbow/elbow.xml", "../models/elbow.xml"))
    return path


@pytest.mark.parametrize(
    ("stiffness", "step_s", "refused"),
    [(3e6, 1e-3, True), (3e6, 2.5e-4, True), (1e6, 2.5e-4, False), (2.5e4, 1e-3, False)],
)
def test_a_shaft_too_stiff_for_the_step_is_refused_in_one_line(
    tmp_path, stiffness, step_s, refused
):
    """MuJoCo steps the link with the shaft torque of each step's start: past
    sqrt(K_s / J) · dt = 0.5 (step_limits.ROTOR_STEP_LIMIT) the contact run drifts from its fine
    step (2.5e-3 rad at 0.83) and then diverges with a message about the pressures, not the
    shaft. The run is refused before it starts, naming the step and the shaft: 2.88 and 0.72
    here refused, 0.42 and the elbow's own 0.26 at 1 ms run."""
    from hydromj.errors import ParameterError
    from hydromj.sim import RunConfig, Simulation, load_scene
    from tests.utils import OpenLoop

    scene = load_scene(stiffened_wall(tmp_path, stiffness))
    config = RunConfig(duration_s=0.01, timestep_s=step_s)
    if refused:
        with pytest.raises(ParameterError, match=r"run.timestep_s = .* too long for the shaft"):
            Simulation(scene, OpenLoop(lambda t: 0.0), config)
        return
    with Simulation(scene, OpenLoop(lambda t: 0.0), config) as sim:
        assert sim.run().completed


def test_a_shaft_damper_too_steep_for_the_step_is_refused_as_on_an_arm(tmp_path):
    """The arm's folded vanes were held to ``c_s dt / J`` below 1 (an explicit damper chatters
    above it), the elbow's were not: one check serves both now. The elbow's link is
    0.3625 kg·m² at its hinge (measured, qpos0): a shaft damping of 1e3 N·m·s/rad asks a step
    under 0.36 ms, so 1 ms is refused naming the damper and 0.1 ms is not, and the shipped
    0.3 N·m·s/rad takes 1 ms."""
    import dataclasses

    from hydromj.errors import ParameterError
    from hydromj.sim import load_scene
    from hydromj.sim.scene import check_rotor_step

    scene = load_scene("torsional_wall")
    check_rotor_step(scene, 1e-3)
    rotor = dataclasses.replace(scene.actuator.rotor, shaft_damping_nm_s_rad=1e3)
    steep = dataclasses.replace(scene, actuator=dataclasses.replace(scene.actuator, rotor=rotor))
    with pytest.raises(ParameterError, match=r"too long for the shaft .* its shaft's damping"):
        check_rotor_step(steep, 1e-3)
    check_rotor_step(steep, 1e-4)
