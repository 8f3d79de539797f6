"""Mechanics of the scenes: gravity W sin(theta), the wall's stiffness and contact frequency."""

import math

import mujoco
import numpy as np

from hydromj.control import Cycloid, PDServo
from hydromj.sim import RunConfig, Simulation, load_scene
from hydromj.sim.measure import environment_torque
from hydromj.units import lb_in_to_nm
from tests.utils import OpenLoop, modified_scene, no_friction

K_E = lb_in_to_nm(1000.0)  # paper §5.2: 1000 lb-in/rad
THETA_E = 0.1
# From the MJCF: 5 kg at 0.25 m; J = 0.05 + 5 * 0.25^2.
W = 5.0 * 9.81 * 0.25
J_LINK = 0.05 + 5.0 * 0.25**2


def test_gravity_torque_is_w_sin_theta():
    scene = load_scene("free_space")
    m = scene.model
    d = mujoco.MjData(m)
    for theta in np.linspace(-1.2, 1.2, 9):
        d.qpos[:] = 0.0
        d.qpos[scene.elbow_qpos_adr] = theta
        mujoco.mj_forward(m, d)
        # qfrc_bias is the force to cancel: +W sin(theta) means gravity pulls back to 0.
        assert math.isclose(
            d.qfrc_bias[scene.elbow_dof_adr], W * math.sin(theta), rel_tol=1e-9, abs_tol=1e-12
        )


def test_wall_static_stiffness_is_ke_within_2_percent():
    sim = Simulation("torsional_wall", PDServo(Cycloid()), RunConfig(duration_s=0.01))
    scene, m, d = sim.scene, sim.model, sim.data
    for depth in (0.002, 0.005, 0.01, 0.02):
        d.qpos[:] = THETA_E + depth
        d.qvel[:] = 0.0
        sim.actuator.align_rotor(d)  # the rotor with the link: the shaft holds the null torque
        mujoco.mj_forward(m, d)
        tau = environment_torque(m, d, scene.elbow_dof_adr)
        assert abs(-tau / depth - K_E) <= 0.02 * K_E, (depth, -tau / depth)
    d.qpos[:] = THETA_E - 0.01
    sim.actuator.align_rotor(d)
    mujoco.mj_forward(m, d)
    assert environment_torque(m, d, scene.elbow_dof_adr) == 0.0
    sim.close()


def test_wall_stiffness_measured_in_a_closed_loop_run():
    result = Simulation("torsional_wall", PDServo(Cycloid()), RunConfig(duration_s=1.2)).run()
    depth = result["theta_rad"] - THETA_E
    tau = result["contact_torque_nm"]
    # A flat wall is linear in the penetration depth r sin(delta), so tau/delta falls as
    # 1 - 2 delta^2 / 3: within 0.2 % up to 0.05 rad, the range the paper's contact reaches.
    contact = (depth > 0.003) & (depth < 0.05)
    assert contact.sum() > 50
    slope = np.polyfit(depth[contact], -tau[contact], 1)[0]
    # tau_e is sampled one MuJoCo step (5e-4 s) before theta: a lag well under 1 % here.
    assert abs(slope - K_E) <= 0.02 * K_E, slope


def test_contact_oscillation_frequency_is_sqrt_ke_over_j():
    """The link alone (shaft cut, gravity and friction off) pressed on the wall by a constant
    torque oscillates at sqrt(K_e / J): the contact does not inflate the link's inertia."""

    def no_gravity(model):
        no_friction(model)
        model.opt.gravity[:] = 0.0

    scene = modified_scene(load_scene("torsional_wall"), no_gravity)
    sim = Simulation(scene, OpenLoop(lambda t: 0.0), RunConfig(duration_s=0.01))
    m, d = sim.model, sim.data
    m.actuator_gear[:, 0] = 0.0  # the shaft cut: the folded actuator's rotor pulls on nothing
    push = 5.0
    rest = THETA_E + push / K_E
    d.qfrc_applied[scene.elbow_dof_adr] = push
    d.qpos[scene.elbow_qpos_adr] = rest + 0.01
    d.qvel[:] = 0.0
    angles = []
    for _ in range(round(0.8 / m.opt.timestep)):  # 0.8 s: more than two periods
        mujoco.mj_step(m, d)
        angles.append(d.qpos[scene.elbow_qpos_adr] - rest)
    angles = np.array(angles)
    crossings = np.flatnonzero(np.diff(np.sign(angles)) != 0) * m.opt.timestep
    assert len(crossings) >= 4
    period = 2 * np.mean(np.diff(crossings))
    expected = 2 * math.pi / math.sqrt(K_E / J_LINK)
    assert abs(period - expected) <= 0.02 * expected, (period, expected)
