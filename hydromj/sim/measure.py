"""Reading the plant's sensors out of MuJoCo's data."""

from __future__ import annotations

import mujoco

_FRICTION_ROWS = (
    int(mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF),
    int(mujoco.mjtConstraint.mjCNSTR_FRICTION_TENDON),
)


def environment_torque(model: mujoco.MjModel, data: mujoco.MjData, dof: int) -> float:
    """tau_e: the torque the environment applies on ``dof`` [N·m].

    MuJoCo's constraint forces projected on the joint (contacts, limits, equalities of any
    body the user adds), less the dry-friction rows, which belong to the joint itself.
    Values are those of the last ``mj_forward`` (inside ``mj_step``: one step before the
    current state).
    """
    torque = float(data.qfrc_constraint[dof])
    nv = model.nv
    sparse = mujoco.mj_isSparse(model)
    for row in range(data.nefc):
        if data.efc_type[row] not in _FRICTION_ROWS:
            continue
        if sparse:
            start = data.efc_J_rowadr[row]
            for k in range(start, start + data.efc_J_rownnz[row]):
                if data.efc_J_colind[k] == dof:
                    torque -= data.efc_J[k] * data.efc_force[row]
        else:
            torque -= data.efc_J[row * nv + dof] * data.efc_force[row]
    return torque
