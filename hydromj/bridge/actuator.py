"""One hydraulic actuator of one simulation: where it sits in the compiled model, its packed
parameters and its implicit step."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from hydromj.bridge import blocks
from hydromj.hydraulics.integrator import MAX_SUBSTEPS_PER_TICK, step_activation
from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    CHAMBER2_PRESSURE,
    N_BLOCK_STATES,
    ROTOR_ANGLE,
    ROTOR_SPEED,
    activation_size,
    block_scale,
    pack_parameters,
)
from hydromj.hydraulics.rotor import joint_torque
from hydromj.params import HydraulicParams, RotorParams


@dataclasses.dataclass(frozen=True)
class ActuatorSpec:
    """Where a hydraulic actuator sits in a compiled model, and the parameters it names."""

    actuator_id: int
    name: str
    joint_id: int
    qpos_adr: int
    dof_adr: int
    act_adr: int
    ctrl_adr: int  # its one control in d.ctrl (MuJoCo's actuator_ctrladr)
    params: HydraulicParams
    rotor: RotorParams | None = None  # a folded actuator's rotor and shaft (None: on the vane)


class HydraulicActuator:
    """One hydraulic actuator of one simulation: its place, packed parameters and sub-step.
    The native callbacks read them from the model's parameter block; :meth:`hand_step`
    computes a step in plain Python (:func:`~hydromj.hydraulics.integrator.step_activation`,
    the very function the callbacks run compiled) for the callback to hand over."""

    def __init__(self, spec: ActuatorSpec, params: HydraulicParams, max_substep_s: float) -> None:
        self.actuator_id = spec.actuator_id
        self.act_adr = spec.act_adr
        self.qpos_adr = spec.qpos_adr
        self.dof_adr = spec.dof_adr
        self.ctrl_adr = spec.ctrl_adr
        self.params = params
        self.rotor = spec.rotor
        self.max_substep_s = max_substep_s
        self.vector = pack_parameters(params, spec.rotor)
        self.scale = block_scale(params)
        self.size = activation_size(self.vector)
        self._inputs = np.zeros(blocks.D_RATE - blocks.D_INPUTS)
        self._next = np.zeros(N_BLOCK_STATES)

    def hand_step(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """The plain path, between ``mj_step1`` and ``mj_step2``: integrate this actuator's
        state over one step in Python and leave the rate in the data block, where the
        callback takes it from (a failure is recorded there as the compiled step does)."""
        block = blocks.data_block(m, d)
        rate = np.zeros(self.act_adr + self.size)
        ok = step_activation(
            d.act,
            rate,
            d.ctrl,
            d.qpos,
            d.qvel,
            self.ctrl_adr,
            self.act_adr,
            self.qpos_adr,
            self.dof_adr,
            self.vector,
            self.scale,
            m.opt.timestep,
            self.max_substep_s,
            self._inputs,
            self._next,
        )
        block[blocks.D_RATE : blocks.D_RATE + self.size] = rate[self.act_adr :]
        block[blocks.D_HANDED] = 1.0
        if not ok and not block[blocks.D_FAILED]:
            block[blocks.D_FAILED] = 1.0
            block[blocks.D_INPUTS : blocks.D_RATE] = self._inputs

    def align_rotor(self, d: mujoco.MjData) -> None:
        """A folded actuator's rotor moved to where its joint is: turning with it, the shaft
        twisted by the torque its pressures hold (nothing without a rotor). Call it after
        setting ``d.qpos``/``d.qvel`` of the joint by hand: a rotor left behind would pull the
        link through the stiff shaft."""
        if self.rotor is None:
            return
        adr = self.act_adr
        torque = self.params.displacement_m3_per_rad * (
            d.act[adr + CHAMBER1_PRESSURE] - d.act[adr + CHAMBER2_PRESSURE]
        )
        d.act[adr + ROTOR_ANGLE] = (
            d.qpos[self.qpos_adr] + torque / self.rotor.shaft_stiffness_nm_rad
        )
        d.act[adr + ROTOR_SPEED] = d.qvel[self.dof_adr]

    def failure(self, m: mujoco.MjModel, d: mujoco.MjData) -> str | None:
        """Why the implicit step failed in ``d`` (the first time it did), or None."""
        inputs = blocks.failed_inputs(m, d)
        return None if inputs is None else failure_message(inputs)

    def torque(self, d: mujoco.MjData) -> float:
        """The torque on the joint it drives [N·m]: the vane's ``D_v (P1 - P2)``, or a folded
        actuator's shaft torque."""
        return joint_torque(
            d.act, self.act_adr, d.qpos[self.qpos_adr], d.qvel[self.dof_adr], self.vector
        )


def failure_message(inputs: np.ndarray) -> str:
    """Which step failed; the loop adds when (the same for both paths)."""
    current, angle, speed, step, substep = inputs
    if not (step > 0 and substep > 0 and math.isfinite(step)):
        return (
            f"the hydraulic step was asked for a MuJoCo step of {step:.4g} s with sub-steps "
            f"of {substep:.4g} s (both must be positive: was the model's timestep changed?)"
        )
    if step > MAX_SUBSTEPS_PER_TICK * substep:
        return (
            f"the hydraulic step was asked for {step / substep:.4g} sub-steps of {substep:.4g} s "
            f"in one MuJoCo step (at most {MAX_SUBSTEPS_PER_TICK})"
        )
    return (
        f"the hydraulic integrator did not converge (current {current:.4g} A, "
        f"vane {angle:.4g} rad, {speed:.4g} rad/s)"
    )
