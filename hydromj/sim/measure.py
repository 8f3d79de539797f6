"""Reading the plant's sensors out of MuJoCo's data."""

from __future__ import annotations

import mujoco

from hydromj.bridge.readings import constraint_torque


def environment_torque(model: mujoco.MjModel, data: mujoco.MjData, dof: int) -> float:
    """tau_e: the torque the environment applies on ``dof`` [N·m].

    MuJoCo's constraint forces projected on the joint (contacts, limits, equalities of any
    body the user adds), less the dry-friction rows, which belong to the joint itself
    (:func:`hydromj.bridge.readings.constraint_torque`, the compiled loop's too). Values are
    those of the last ``mj_forward`` (inside ``mj_step``: one step before the current state).
    """
    return float(
        constraint_torque(
            data.qfrc_constraint,
            data.efc_type,
            data.efc_force,
            data.efc_J,
            data.efc_J_rownnz,
            data.efc_J_rowadr,
            data.efc_J_colind,
            data.nefc,
            dof,
            model.nv,
            mujoco.mj_isSparse(model),
        )
    )
