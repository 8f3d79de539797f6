"""Seeing a run: frames rendered offscreen from the recorded poses (hydromj.logging.video),
into the recording as an H.264 stream beside the plots or into an .mp4, and the failures a
user meets named in one line."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys

import av
import numpy as np
import pytest

from hydromj.cli import main
from hydromj.logging.readback import read_rrd
from hydromj.logging.video import FrameClock, FrameRenderer, VideoSettings, pixel_of
from hydromj.sim.scene import load_scene


def _red_centroid(image: np.ndarray) -> tuple[float, float, int]:
    """Centre [px] of the red tip's pixels (red well above green, green and blue alike:
    the grey link and the orange vane are neither), and how many."""
    rgb = image.astype(float)
    red = (rgb[..., 0] > rgb[..., 1] + 50) & (np.abs(rgb[..., 1] - rgb[..., 2]) < 15)
    ys, xs = np.nonzero(red)
    return xs.mean() + 0.5, ys.mean() + 0.5, int(red.sum())


@pytest.mark.parametrize("angle", [-0.8, 0.0, 0.5, 1.2])
def test_a_frame_shows_the_tip_where_qpos_puts_it(angle):
    """The elbow at ``angle`` seen by its ``side`` camera: the red tip's centroid against
    the tip's centre projected through the camera's pose and field of view, within 2 px
    (measured under 0.8 px at 320x240: the forearm's capsule hides a sliver of the tip)."""
    scene = load_scene("free_space")
    model = scene.model
    width, height = 320, 240
    with FrameRenderer(model, VideoSettings(width_px=width, height_px=height, camera="side")) as r:
        qpos = model.qpos0.copy()
        qpos[scene.actuator.qpos_adr] = angle
        image = r.render(qpos)
        camera = model.camera("side").id
        u, v = pixel_of(model, r.data, camera, r.data.geom("tip").xpos, (width, height))
    x, y, count = _red_centroid(image)
    assert count > 10
    assert math.hypot(x - u, y - v) < 2.0


def test_the_frame_clock_takes_the_last_row_at_or_before_each_frame():
    clock = FrameClock(10.0)
    assert list(clock.rows(np.array([0.001, 0.05, 0.099, 0.1, 0.15]))) == [0, 3]
    assert list(clock.rows(np.array([0.2, 0.25]))) == [0]  # 0.2 s, from the next chunk


def _decode(samples) -> list[np.ndarray]:
    codec = av.CodecContext.create("h264", "r")
    frames = []
    for sample in samples:
        for packet in codec.parse(bytes(np.asarray(sample, dtype=np.uint8))):
            frames += [f.to_ndarray(format="rgb24") for f in codec.decode(packet)]
    for packet in codec.parse(None):  # what the parser still holds: the last sample
        frames += [f.to_ndarray(format="rgb24") for f in codec.decode(packet)]
    frames += [f.to_ndarray(format="rgb24") for f in codec.decode(None)]
    return frames


def test_a_video_run_records_its_frames_beside_the_plots(tmp_path, capsys):
    """``hydromj run --video``: the recording verifies (``rerun rrd verify``), its video has
    duration × fps samples on the run's timeline, each decodes to a frame of the size
    asked, and the first and last frames differ where the link moved into the wall."""
    out = tmp_path / "wall.rrd"
    args = ["run", "--duration", "1.0", "--out", str(out), "--video", "--fps", "20"]
    assert main([*args, "--video-size", "160x120"]) == 0
    rerun = shutil.which("rerun")
    assert rerun is not None, "the rerun CLI (rerun-sdk's) is not on PATH"
    verified = subprocess.run([rerun, "rrd", "verify", str(out)], capture_output=True, text=True)
    assert verified.returncode == 0, verified.stderr
    video = read_rrd(out)["/video"]
    times = video["time_s"]
    assert len(times) == 20  # frames at 0, 0.05, ... 0.95 s: the last tick is at 0.999 s
    assert np.allclose(np.diff(times), 1 / 20)
    frames = _decode(video["VideoStream:sample"])
    assert len(frames) == len(times) and frames[0].shape == (120, 160, 3)
    assert np.abs(frames[-1].astype(float) - frames[0].astype(float)).mean() > 0.5


def test_a_video_into_an_mp4_file(tmp_path, capsys):
    """``--video FILE.mp4`` on an arm's scene: duration × fps frames in the file (its rows
    are its ticks' starts, as the elbow's: the last at 0.499 s), none in the recording."""
    out, clip = tmp_path / "arm.rrd", tmp_path / "arm.mp4"
    args = ["run", "arm_reach", "--duration", "0.5", "--out", str(out)]
    assert main([*args, "--video", str(clip), "--fps", "20", "--video-size", "160x120"]) == 0
    assert str(clip) in capsys.readouterr().out
    with av.open(str(clip)) as container:
        count = sum(1 for _ in container.decode(video=0))
    assert count == 10  # frames at 0, 0.05, ... 0.45 s
    assert "/video" not in read_rrd(out)


def test_a_run_that_stops_keeps_its_video_up_to_there(tmp_path, capsys):
    """5000 N asked of the wall drives the arm's impedance trajectory out of reach and the
    run stops (exit 2): the recording still verifies and holds a frame for every 1/20 s
    of simulated time up to its last tick, each decoding."""
    out = tmp_path / "far.rrd"
    args = ["run", "arm_wall_press", "--set", "force.x=0 0 0.5 5000", "--out", str(out)]
    video = ["--video", "--fps", "20", "--video-size", "160x120"]
    assert main([*args, "--duration", "1", *video]) == 2
    assert "left the arm's reach" in capsys.readouterr().err
    verified = subprocess.run([shutil.which("rerun"), "rrd", "verify", str(out)], check=False)
    assert verified.returncode == 0
    recording = read_rrd(out)
    last_tick = recording["/task/pose/actual_x_m"]["time_s"][-1]
    times = recording["/video"]["time_s"]
    assert last_tick > 0.1 and times[-1] <= last_tick + 1e-9
    assert len(times) == math.floor(last_tick * 20 + 1e-9) + 1
    assert len(_decode(recording["/video"]["VideoStream:sample"])) == len(times)


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--video", "clip.avi"], "the file must end in .mp4"),
        (
            ["--video", "--camera", "nowhere"],
            "video camera 'nowhere': the scene has no such camera",
        ),
        (["--video", "--video-size", "161x120"], "width_px must be an even whole number"),
        (["--video", "--video-size", "big"], "give WIDTHxHEIGHT in pixels"),
        (["--video", "--fps", "0"], "VideoSettings.fps"),
    ],
)
def test_bad_video_settings_are_one_clear_line(tmp_path, capsys, extra, message):
    out = tmp_path / "x.rrd"
    assert main(["run", "--duration", "0.1", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_without_a_gl_backend_the_video_names_what_to_install(tmp_path):
    """MuJoCo on GLX with no display (as on a server without EGL): one line naming the
    packages, exit 2, before any step."""
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"} | {"MUJOCO_GL": "glx"}
    out = tmp_path / "x.rrd"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "hydromj.cli",
            "run",
            "--duration",
            "0.1",
            "--out",
            str(out),
            "--video",
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "install Debian's libegl1" in lines[0]
