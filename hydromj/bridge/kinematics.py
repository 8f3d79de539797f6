"""The bodies' poses for many rows of ``qpos`` in one compiled call (compiled when this module
is imported; cached on disk). Import through :func:`pose_kernel`, never directly.

The 3D view of a recording needs every body's pose at every tick; MuJoCo's
``mj_kinematics`` row by row from Python cost about 2 µs a tick, as much as a third of the
compiled loop's tick. Here one call runs all the rows of a chunk.
"""

from __future__ import annotations

import numba

from hydromj.bridge.compile_cache import kinematics_cache_stamp
from hydromj.bridge.mujoco_c import mj_kinematics
from hydromj.hydraulics.compiled import caching, guard_cache

guard_cache(__file__, kinematics_cache_stamp(), stale="kinematics.*.nb[ic]")


@numba.njit(nogil=True, cache=caching())
def body_poses(model_address, data_address, data_qpos, xpos, xquat, rows, positions, quats):
    """For each row of ``rows`` (``nq`` columns): write it into ``data_qpos`` (the ``qpos``
    of the data at ``data_address``), run ``mj_kinematics`` and copy ``xpos`` and ``xquat``
    (``nbody`` × 3 and × 4) into ``positions[r]`` and ``quats[r]``."""
    for r in range(rows.shape[0]):
        for k in range(data_qpos.shape[0]):
            data_qpos[k] = rows[r, k]
        mj_kinematics(model_address, data_address)
        for b in range(xpos.shape[0]):
            for i in range(3):
                positions[r, b, i] = xpos[b, i]
            for i in range(4):
                quats[r, b, i] = xquat[b, i]
