"""The camera a scene is seen through, and how it looks at the model."""

from __future__ import annotations

import mujoco
import numpy as np

SCENE_CAMERA = "scene"
"""The camera a written scene frames its joint and environment with: renders, the viewer and
the recording's 3D view look through it by default."""


def default_camera(model: mujoco.MjModel) -> int:
    """The camera a scene is seen through unless another is asked: :data:`SCENE_CAMERA`, else
    the first camera, else -1 (none: a free camera framing the model)."""
    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, SCENE_CAMERA)
    if index >= 0:
        return index
    return 0 if model.ncam else -1


def camera_view(
    model: mujoco.MjModel, data: mujoco.MjData, camera: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """How ``camera`` looks at the data's pose (its kinematics and cameras computed): its
    position, the point of its line of sight nearest the model's centre, and its up
    direction [m, world frame]."""
    eye = data.cam_xpos[camera].copy()
    axes = data.cam_xmat[camera].reshape(3, 3)
    forward = -axes[:, 2]  # a camera looks along its -z
    distance = max(float(forward @ (model.stat.center - eye)), 0.1)
    return eye, eye + distance * forward, axes[:, 1].copy()
