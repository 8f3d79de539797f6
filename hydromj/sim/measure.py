"""Reading the plant's sensors out of MuJoCo's data."""

from __future__ import annotations

import mujoco
import numpy as np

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


def applied_torque(model: mujoco.MjModel, data: mujoco.MjData, dof: int) -> float:
    """The torque on ``dof`` of the forces and torques applied to bodies from outside
    (``xfrc_applied``: a hand in the viewer pushing a link, say) [N·m]: each body's
    ``J(com)ᵀ [f; t]`` on the joint, from the current kinematics. 0 where none is applied."""
    bodies = [b for b in range(1, model.nbody) if data.xfrc_applied[b].any()]
    if not bodies:
        return 0.0
    jacp = np.empty((3, model.nv))
    jacr = np.empty((3, model.nv))
    torque = 0.0
    for b in bodies:
        mujoco.mj_jacBodyCom(model, data, jacp, jacr, b)
        wrench = data.xfrc_applied[b]
        torque += float(jacp[:, dof] @ wrench[:3] + jacr[:, dof] @ wrench[3:])
    return torque
