"""What a hydraulic actuator carries inside MuJoCo's own structs, so that the native callbacks
(:mod:`hydromj.bridge.native_callbacks`) are pure functions of the ``(m, d, actuator_id)``
MuJoCo hands them:

- **the parameter block**, the last :data:`USER_WIDTH` columns of the actuator's
  ``actuator_user`` row: a tag and a checksum marking it as ours, the actuator's addresses,
  the mode, the longest sub-step and the packed hydraulic (and rotor) parameters and the
  block's state scale. Every
  copy of the model carries it; a batch gives each simulation its own values through
  ``expand("actuator_user")``;
- **the data block**, the last :data:`USERDATA_WIDTH` entries of ``userdata``: the first
  failed step's inputs, and the step the plain path computed in Python for the callback to
  hand MuJoCo (once: stepped again without a fresh one, the callback answers NaN);
- **the state** in ``act``: the nine hydraulic states, and a folded actuator's rotor.

Nothing is looked up by an address outside the structs, so any ``MjData`` of our model works:
copies, rollouts, batches. :func:`reserve` widens a model's ``nuser_actuator`` and
``nuserdata`` while it is compiled, after the scene's own values.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from hydromj.hydraulics.jit import jitable
from hydromj.hydraulics.layout import N_BLOCK_STATES, N_PARAMS, N_ROTOR_STATES

# Columns of the parameter block (offsets from its start).
(
    U_TAG,
    U_CHECK,
    U_ACT_ADR,
    U_QPOS_ADR,
    U_DOF_ADR,
    U_USERDATA_ADR,
    U_CTRL_ADR,
    U_MODE,
    U_SUBSTEP,
) = range(9)
U_PARAMS = 9
U_SCALE = U_PARAMS + N_PARAMS
U_END = U_SCALE + N_BLOCK_STATES
USER_WIDTH = 76
"""Columns of ``actuator_user`` that a hydraulic actuator takes (after the scene's own): the
elbow's block (:data:`U_END`) or a circuit member's, whichever is wider (a jet-pipe branch
carries the elbow's packed valve: :mod:`.circuit_blocks` checks that it fits)."""
assert U_END <= USER_WIDTH

MODE_COMPILED = 0.0
"""The callback integrates the step itself (the fast path)."""
MODE_HANDED = 1.0
"""The callback hands MuJoCo the step the plain Python path computed into the data block."""

TAG = -7.130095402381793e-101
"""A value no user writes into ``actuator_user`` by chance, marking the block as ours."""
UNSERVED = -3.0517578125e-102
"""The tag of a hydraulic actuator that no simulation serves (compiled, or closed): its
callbacks answer NaN, loudly, instead of treating it as someone else's."""

# Entries of the data block.
D_FAILED = 0  # 1 once a step's implicit solve failed
D_HANDED = 1  # 1 while a plain-path step waits to be handed over (a stale one is refused)
D_INPUTS = 2  # the failed step's current [A], vane angle [rad], vane speed [rad/s]
D_STEP = D_INPUTS + 3  # the failed step's MuJoCo step and longest sub-step [s]
D_RATE = D_STEP + 2  # the plain path's act_dot for the callback to hand over
USERDATA_WIDTH = D_RATE + N_ROTOR_STATES


@jitable
def block_check(
    act_adr: int, qpos_adr: int, dof_adr: int, userdata_adr: int, ctrl_adr: int, mode: int
) -> float:
    """The checksum of a block's integer columns (exact in a double); the native callbacks
    compile this very function."""
    return float(
        act_adr * 7919
        + qpos_adr * 104729
        + dof_adr * 1299709
        + userdata_adr * 15485863
        + ctrl_adr * 179424673
        + mode * 31
        + 12345
    )


def reserve(spec: mujoco.MjSpec) -> None:
    """Widen a model being compiled by the blocks: ``nuser_actuator`` by :data:`USER_WIDTH`
    and ``nuserdata`` by :data:`USERDATA_WIDTH`, after what the scene itself declares or
    uses. Every user-dynamics actuator's block is tagged :data:`UNSERVED` (a hydraulic
    actuator not yet served answers NaN, never someone else's callback's value)."""
    longest = max((len(a.userdata) for a in spec.actuators), default=0)
    own = max(spec.nuser_actuator, longest, 0)
    spec.nuser_actuator = own + USER_WIDTH
    spec.nuserdata = max(spec.nuserdata, 0) + USERDATA_WIDTH
    for actuator in spec.actuators:
        if actuator.dyntype == mujoco.mjtDyn.mjDYN_USER:
            row = np.zeros(own + USER_WIDTH)
            row[: len(actuator.userdata)] = actuator.userdata
            row[own + U_TAG] = UNSERVED
            actuator.userdata = row


def unactuated(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of ``model`` with MuJoCo's actuation switched off: its mechanics (poses,
    contacts, mass matrix, bias forces, actuator moments) computed without calling an
    actuator callback, so a model no simulation serves answers them without a NaN force
    (and without the warning every NaN force of ours is counted as). Never the caller's."""
    copied = copy.copy(model)
    copied.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION
    return copied


def reserved(model: mujoco.MjModel) -> bool:
    """True when ``model`` was compiled with room for the blocks."""
    return model.nuser_actuator >= USER_WIDTH and model.nuserdata >= USERDATA_WIDTH


def parameter_block(model: mujoco.MjModel, actuator_id: int) -> np.ndarray:
    """A live view of the parameter block of ``actuator_id``."""
    return model.actuator_user[actuator_id, model.nuser_actuator - USER_WIDTH :]


def userdata_adr(model: mujoco.MjModel) -> int:
    """Where the data block starts in ``userdata``."""
    return model.nuserdata - USERDATA_WIDTH


def write_block(model: mujoco.MjModel, actuator, mode: float) -> None:
    """Fill ``actuator``'s parameter block in ``model`` (``actuator``: a
    :class:`~hydromj.bridge.actuator.HydraulicActuator`)."""
    block = parameter_block(model, actuator.actuator_id)
    adr = userdata_adr(model)
    block[U_ACT_ADR] = actuator.act_adr
    block[U_QPOS_ADR] = actuator.qpos_adr
    block[U_DOF_ADR] = actuator.dof_adr
    block[U_USERDATA_ADR] = adr
    block[U_CTRL_ADR] = actuator.ctrl_adr
    block[U_MODE] = mode
    block[U_SUBSTEP] = actuator.max_substep_s
    block[U_PARAMS:U_SCALE] = actuator.vector
    block[U_SCALE:U_END] = actuator.scale
    block[U_CHECK] = block_check(
        actuator.act_adr, actuator.qpos_adr, actuator.dof_adr, adr, actuator.ctrl_adr, int(mode)
    )
    block[U_TAG] = TAG


def clear_block(model: mujoco.MjModel, actuator_id: int) -> None:
    """Mark the block :data:`UNSERVED`: stepped anyway, the actuator answers NaN."""
    parameter_block(model, actuator_id)[U_TAG] = UNSERVED


def data_block(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """A live view of the data block of ``data``."""
    return data.userdata[userdata_adr(model) :]


def failed_inputs(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray | None:
    """The inputs of the first step whose implicit solve failed, or None."""
    block = data_block(model, data)
    return block[D_INPUTS:D_RATE].copy() if block[D_FAILED] else None
