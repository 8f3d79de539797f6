"""Scenes that look like something (hydromj.environments.dressing): a floor, a sky, a key
light and a named camera framing the joint and its environment, in every written scene and
the hand-made ones, touching nothing of the physics."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from hydromj.environments import builder
from hydromj.environments.builder import BUILTIN, scene_text, write_scene
from hydromj.environments.dressing import geometry_box
from hydromj.logging.geometry import camera_eye
from hydromj.logging.video import FrameRenderer, VideoSettings, pixel_of
from hydromj.model.camera import SCENE_CAMERA, default_camera
from hydromj.sim.circuit_scene import load_circuit_scene
from hydromj.sim.scene import load_scene, load_scene_text
from hydromj.sim.simulation import Simulation
from hydromj.spec import RunSpec

HAND_MADE = ["boom_free_space", "boom_ground", "arm_free_space", "arm_reach", "arm_table_wipe"]
HAND_MADE += ["arm_wall_press", "arm_wall_taps", "boom_press", "boom_grade", "boom_taps"]
HAND_MADE += ["boom_press_loose", "boom_press_slab"]


def _looks(model: mujoco.MjModel) -> None:
    planes = np.flatnonzero(model.geom_type == int(mujoco.mjtGeom.mjGEOM_PLANE))
    assert len(planes) == 1
    assert model.geom_contype[planes[0]] == 0 and model.geom_conaffinity[planes[0]] == 0
    assert (model.tex_type == int(mujoco.mjtTexture.mjTEXTURE_SKYBOX)).sum() == 1
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_LIGHT, "hydromj_key") >= 0
    assert default_camera(model) == model.camera(SCENE_CAMERA).id


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_a_written_scene_has_a_floor_a_sky_a_light_and_its_camera(name):
    _looks(load_scene(name).model)


@pytest.mark.parametrize("name", HAND_MADE)
def test_the_hand_made_scenes_have_them_too(name):
    _looks(load_circuit_scene(name).model)


def test_the_dressing_leaves_the_physics_alone(monkeypatch, tmp_path):
    """The wall's scene with its floor, sky, light and camera and without them: the same
    traces to the bit over 0.5 s of contact (the floor collides with nothing)."""
    env = BUILTIN["torsional_wall"]
    path = tmp_path / "wall.xml"
    dressed = scene_text(env, "wall", builder.DEFAULT_MODEL)
    monkeypatch.setattr(builder, "dressing", lambda model: ("", ""))
    bare = scene_text(env, "wall", builder.DEFAULT_MODEL)
    assert "hydromj_floor" in dressed and "hydromj_floor" not in bare
    results = []
    spec = RunSpec(scene="torsional_wall").with_changes({"run.duration_s": "0.5"})
    for text in (dressed, bare):
        scene = load_scene_text(text, path)
        with Simulation(scene, spec.make_controller(scene), spec.run, spec.hydraulics) as sim:
            results.append(sim.run())
    for key in results[0].traces:
        np.testing.assert_array_equal(results[0][key], results[1][key], err_msg=key)


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_the_scene_camera_frames_the_joint_and_shows_the_tip(name):
    """Seen through the scene camera at 320x240: every corner of the geometry's box projects
    inside the picture, and the link's red tip is in sight (its pixels counted: the link
    stands in front of its environment, not behind the wall)."""
    scene = load_scene(name)
    model = scene.model
    width, height = 320, 240
    with FrameRenderer(model, VideoSettings(width_px=width, height_px=height)) as r:
        image = r.render(model.qpos0.copy())
        camera = default_camera(model)
        low, high = geometry_box(model)
        for corner in np.array(np.meshgrid(*zip(low, high, strict=True))).T.reshape(-1, 3):
            u, v = pixel_of(model, r.data, camera, corner, (width, height))
            assert 0 <= u <= width and 0 <= v <= height, (corner, u, v)
    # The tip's red (rgba 0.9 0.2 0.2): red over three times green, green and blue alike;
    # the roof's (0.7 0.4 0.3) and the pole's are not. Measured 20-49 pixels; bound 10.
    rgb = image.astype(int)
    tip = (rgb[..., 0] > 3 * rgb[..., 1] + 10) & (abs(rgb[..., 1] - rgb[..., 2]) < 15)
    assert tip.sum() >= 10


def test_the_recordings_3d_view_looks_through_the_scene_camera():
    model = load_scene("torsional_wall").model
    eye, target, up = camera_eye(model)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    camera = model.camera(SCENE_CAMERA).id
    np.testing.assert_allclose(eye, data.cam_xpos[camera], atol=1e-12)
    forward = (target - eye) / np.linalg.norm(target - eye)
    np.testing.assert_allclose(forward, -data.cam_xmat[camera].reshape(3, 3)[:, 2], atol=1e-12)
    assert up[2] > 0.9


def test_a_model_with_its_own_floor_and_sky_keeps_them(tmp_path):
    text = builder.DEFAULT_MODEL.read_text(encoding="utf-8")
    text = text.replace(
        "<worldbody>",
        '<asset><texture name="mine" type="skybox" builtin="flat" rgb1="1 1 1" width="8" '
        'height="48"/></asset><worldbody><geom name="my_floor" type="plane" size="1 1 0.1" '
        'pos="0 0 -2" contype="0" conaffinity="0"/>',
        1,
    )
    model_path = tmp_path / "elbow_with_floor.xml"
    model_path.write_text(text, encoding="utf-8")
    path = write_scene(BUILTIN["torsional_wall"], tmp_path / "scene.xml", model=model_path)
    written = path.read_text(encoding="utf-8")
    assert "hydromj_floor" not in written and "hydromj_sky" not in written
    model = load_scene(path).model
    assert model.geom("my_floor").id >= 0 and model.camera(SCENE_CAMERA).id >= 0


@pytest.mark.parametrize(("axis", "along"), [("0 1 0", 1), ("0 -1 0", 1), ("1 0 0", 0)])
def test_the_scene_camera_looks_along_the_hinge(axis, along):
    """A link on a hinge about y (either way) or about x: the camera looks across the plane
    the link turns in, along the hinge's axis turned by the yaw (its level part 35° off the
    axis), and down by the tilt."""
    from hydromj.environments.dressing import CAMERA_TILT_DEG, CAMERA_YAW_DEG, dressing

    body = (
        f'<body name="link"><joint name="hinge" type="hinge" axis="{axis}"/>'
        '<geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.03"/></body>'
    )
    bare = f"<mujoco><worldbody>{body}</worldbody></mujoco>"
    head, inside = dressing(mujoco.MjModel.from_xml_string(bare))
    model = mujoco.MjModel.from_xml_string(
        f"<mujoco>{head}<worldbody>{inside}{body}</worldbody></mujoco>"
    )
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    forward = -data.cam_xmat[model.camera(SCENE_CAMERA).id].reshape(3, 3)[:, 2]
    tilt, yaw = math.radians(CAMERA_TILT_DEG), math.radians(CAMERA_YAW_DEG)
    assert forward[2] == pytest.approx(-math.sin(tilt), abs=1e-6)
    assert abs(forward[along]) == pytest.approx(math.cos(tilt) * math.cos(yaw), abs=1e-6)
    assert abs(forward[1 - along]) == pytest.approx(math.cos(tilt) * math.sin(yaw), abs=1e-6)
