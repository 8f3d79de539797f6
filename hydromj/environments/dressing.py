"""What makes a written scene look like something: a floor, a sky, a key light and a named
camera framing the joint and its environment, placed from the compiled scene's own geometry.
None of it touches the physics: the floor collides with nothing, the rest is not a body."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from hydromj.model.camera import SCENE_CAMERA
from hydromj.model.mjcf import start_pose

CAMERA_FOVY_DEG = 45.0
"""The scene camera's vertical field of view [deg]."""
CAMERA_TILT_DEG = 15.0
"""How far the scene camera looks down [deg]."""
CAMERA_YAW_DEG = 35.0
"""How far the scene camera turns from looking along the first hinge's axis, towards the
hinge's side of the scene: the link then stands in front of its environment [deg]."""
FRAME_MARGIN = 1.25
"""The framed box's size over the geometry's (room around the joint and its environment)."""
ASPECT = 4.0 / 3.0
"""The picture's width over its height the camera frames for (the video's default 640x480)."""
FLOOR_GAP_M = 0.05
"""The floor's height under the lowest geom at the home pose [m]."""


def _home(model: mujoco.MjModel) -> mujoco.MjData:
    """The model at the pose its runs start from (:func:`~hydromj.model.mjcf.start_pose`),
    its kinematics computed."""
    data = mujoco.MjData(model)
    start_pose(model, data)
    mujoco.mj_kinematics(model, data)
    return data


def geometry_box(
    model: mujoco.MjModel, data: mujoco.MjData | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The world box [m] holding every geom but planes at ``data``'s pose (default: the home
    pose): its lower and upper corners (from each geom's own bounding box, turned into the
    world)."""
    data = data if data is not None else _home(model)
    lows, highs = [], []
    for g in range(model.ngeom):
        if int(model.geom_type[g]) in (
            int(mujoco.mjtGeom.mjGEOM_PLANE),
            int(mujoco.mjtGeom.mjGEOM_HFIELD),
        ):
            continue
        rotation = data.geom_xmat[g].reshape(3, 3)
        centre = data.geom_xpos[g] + rotation @ model.geom_aabb[g, :3]
        half = np.abs(rotation) @ model.geom_aabb[g, 3:]
        lows.append(centre - half)
        highs.append(centre + half)
    if not lows:
        return np.zeros(3), np.zeros(3)
    return np.min(lows, axis=0), np.max(highs, axis=0)


def _sideways(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The level direction the camera looks along before its yaw: the first hinge's axis
    (the joint then turns across the picture), pointed the +y or +x way; +y where the model
    has no hinge or it stands upright (a yaw joint seen from its side is no better)."""
    hinges = np.flatnonzero(model.jnt_type == int(mujoco.mjtJoint.mjJNT_HINGE))
    if len(hinges):
        axis = data.xaxis[hinges[0]].copy()
        axis[2] = 0.0
        length = float(np.linalg.norm(axis))
        if length > 0.5:
            axis /= length
            flip = axis[1] < -1e-9 or (abs(axis[1]) <= 1e-9 and axis[0] < 0.0)
            return -axis if flip else axis
    return np.array([0.0, 1.0, 0.0])


def has_floor(model: mujoco.MjModel) -> bool:
    return bool((model.geom_type == int(mujoco.mjtGeom.mjGEOM_PLANE)).any())


def has_sky(model: mujoco.MjModel) -> bool:
    return bool((model.tex_type == int(mujoco.mjtTexture.mjTEXTURE_SKYBOX)).any())


def dressing(model: mujoco.MjModel) -> tuple[str, str]:
    """The MJCF a scene gains around ``model`` (compiled with its environment): the part
    before ``<worldbody>`` (visual settings, textures) and the part inside it (light, floor,
    camera). A model with a floor or a sky of its own keeps it."""
    data = _home(model)
    low, high = geometry_box(model, data)
    centre, size = 0.5 * (low + high), FRAME_MARGIN * (high - low)
    along = _sideways(model, data)
    across_axis = np.cross(along, (0.0, 0.0, 1.0))  # the picture's right before the yaw
    hinges = np.flatnonzero(model.jnt_type == int(mujoco.mjtJoint.mjJNT_HINGE))
    hinge = data.xanchor[hinges[0]] if len(hinges) else centre
    side = 1.0 if (hinge - centre) @ across_axis >= -1e-9 else -1.0
    yaw, tilt = side * math.radians(CAMERA_YAW_DEG), math.radians(CAMERA_TILT_DEG)
    level = math.cos(yaw) * along - math.sin(yaw) * across_axis  # along, turned by the yaw
    forward = np.array([*(math.cos(tilt) * level[:2]), -math.sin(tilt)])
    right = np.cross(forward, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    across = abs(right[0]) * size[0] + abs(right[1]) * size[1]  # the box's width in view
    deep = abs(forward[0]) * size[0] + abs(forward[1]) * size[1]
    half_view = math.tan(math.radians(CAMERA_FOVY_DEG) / 2)
    distance = max(size[2], across / ASPECT, 0.2) / (2 * half_view) + 0.5 * deep
    eye = centre - distance * forward
    head = (
        "  <visual>\n"
        '    <headlight ambient="0.3 0.3 0.3" diffuse="0.4 0.4 0.4" specular="0.1 0.1 0.1"/>\n'
        '    <rgba haze="0.15 0.2 0.25 1"/>\n'
        "  </visual>\n"
    )
    textures = []
    if not has_sky(model):
        textures.append(
            '    <texture name="hydromj_sky" type="skybox" builtin="gradient" '
            'rgb1="0.42 0.55 0.68" rgb2="0.06 0.08 0.11" width="256" height="1536"/>'
        )
    floor = ""
    if not has_floor(model):
        textures.append(
            '    <texture name="hydromj_floor" type="2d" builtin="checker" rgb1="0.27 0.29 0.31" '
            'rgb2="0.2 0.22 0.24" width="256" height="256" mark="edge" markrgb="0.34 0.36 0.38"/>\n'
            '    <material name="hydromj_floor" texture="hydromj_floor" texrepeat="4 4" '
            'texuniform="true" reflectance="0.08"/>'
        )
        extent = max(2.0 * float(np.max(size[:2])), 1.0)
        where = _xyz((*centre[:2], low[2] - FLOOR_GAP_M))
        floor = (
            f'    <geom name="hydromj_floor" type="plane" pos="{where}" '
            f'size="{extent:.6g} {extent:.6g} 0.05" material="hydromj_floor" contype="0" '
            'conaffinity="0"/>\n'
        )
    if textures:
        head += "  <asset>\n" + "\n".join(textures) + "\n  </asset>\n"
    key = centre + np.array([-0.6, -1.0, 1.2]) * max(float(np.max(size)), 0.5)
    body = (
        f'    <light name="hydromj_key" pos="{_xyz(key)}" dir="{_xyz(centre - key)}" '
        'diffuse="0.6 0.6 0.6" castshadow="true"/>\n'
        + floor
        + f'    <camera name="{SCENE_CAMERA}" pos="{_xyz(eye)}" xyaxes="{_xyz((*right, *up))}" '
        f'fovy="{CAMERA_FOVY_DEG:g}"/>\n'
    )
    return head, body


def _xyz(values) -> str:
    return " ".join(f"{float(v):.6g}" for v in values)
