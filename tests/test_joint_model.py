"""A vane's reduced model from its hinge's mechanics (hydromj.sim.joint_model): gravity's
torque as a sinusoid of the hinge's own angle, checked against MuJoCo's bias force."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from hydromj.control.reduced_model import ReducedModel
from hydromj.sim.circuit_scene import load_circuit_scene
from hydromj.sim.joint_model import hinge_reduced_model
from tests.test_circuit_jet_pipe import _elbow_as_one_branch_circuit


def _gravity_torque(m: ReducedModel, angle_rad: float) -> float:
    return m.gravity_torque_nm * math.sin(angle_rad - m.gravity_angle_rad)


@pytest.mark.parametrize("tilt_rad", [0.0, 0.4, -1.1, 2.9])
def test_gravity_about_a_hinge_is_the_sinusoid_mujoco_computes(tilt_rad, tmp_path):
    """Gravity tilted by ``tilt_rad`` in the hinge's plane (the elbow turns about y): the
    model's ``W_t sin(θ − θ_g)`` is MuJoCo's bias force at rest at every angle to 1e-12 of
    ``W_t`` (it is a sinusoid of the hinge's angle exactly, fitted from two poses: rounding
    alone), ``W_t`` is the upright elbow's (m g l_c, 12.26 N·m) to 1e-12, and the hanging
    angle moves with the tilt, by its size."""
    scene = load_circuit_scene(_elbow_as_one_branch_circuit(tmp_path))
    model, branch, supply = scene.model, scene.circuit.branches[0], scene.circuit.supply
    upright = hinge_reduced_model(model, mujoco.MjData(model), branch, supply)
    g = float(np.linalg.norm(model.opt.gravity))
    model.opt.gravity[:] = (g * math.sin(tilt_rad), 0.0, -g * math.cos(tilt_rad))
    data = mujoco.MjData(model)
    believed = hinge_reduced_model(model, data, branch, supply)
    assert upright.gravity_angle_rad == 0.0 and upright.gravity_torque_nm > 12.0
    assert believed.gravity_torque_nm == pytest.approx(upright.gravity_torque_nm, rel=1e-12)
    assert abs(abs(believed.gravity_angle_rad) - abs(tilt_rad)) <= 1e-12
    joint = int(model.actuator_trnid[branch.member.actuator_id, 0])
    qpos, dof = int(model.jnt_qposadr[joint]), int(model.jnt_dofadr[joint])
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION  # mechanics alone
    probe = mujoco.MjData(model)
    for angle in np.linspace(-1.5, 1.5, 13):
        probe.qpos[qpos] = angle
        mujoco.mj_forward(model, probe)
        expected = probe.qfrc_bias[dof]
        assert abs(_gravity_torque(believed, angle) - expected) <= 1e-12 * upright.gravity_torque_nm
