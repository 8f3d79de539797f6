"""Video of a run: the scene rendered offscreen from the recorded ``qpos`` (MuJoCo's
``Renderer``, headless through EGL or OSMesa) at a set frame rate of simulated time, and
encoded to H.264 by PyAV (its wheel carries ffmpeg), into the recording beside the plots or
into an ``.mp4``.

A frame at time ``t`` shows the pose of the last recorded tick at or before ``t``; the
first frame is the first tick's. MuJoCo picks its GL backend from ``MUJOCO_GL`` when it is
first imported (``import hydromj`` sets ``egl`` where no display is and none is asked),
so a backend that cannot start is named here, with what to install.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
import warnings
from collections.abc import Iterator
from fractions import Fraction
from pathlib import Path

import mujoco
import numpy as np

from hydromj.errors import ParameterError, RenderError
from hydromj.logging.layout import QPOS_PREFIX
from hydromj.model.camera import default_camera
from hydromj.params import param, validate

PACKAGES = "Debian's libegl1 and libgl1-mesa-dri (MUJOCO_GL=egl), or libosmesa6 (MUJOCO_GL=osmesa)"


@dataclasses.dataclass(frozen=True)
class VideoSettings:
    """What a run's video is: its frame rate of simulated time, its size, its camera (a
    named camera of the scene; empty: its ``scene`` camera, else its first, else a free camera
    framing the whole model)."""

    fps: float = param(30.0, "1/s", 1.0, 240.0, "frames per second of simulated time")
    width_px: int = param(640, "px", 16, 3840, "even: H.264 samples colour in 2x2 blocks")
    height_px: int = param(480, "px", 16, 2160, "even, as the width")
    camera: str = ""

    def __post_init__(self) -> None:
        validate(self)
        for name in ("width_px", "height_px"):
            value = getattr(self, name)
            if value != int(value) or int(value) % 2:
                raise ParameterError(
                    f"VideoSettings.{name} must be an even whole number, got {value}"
                )


class FrameRenderer:
    """Renders poses of ``model`` offscreen: :meth:`render` one ``qpos`` to an RGB image
    (height × width × 3, uint8). Close it (or use it as a context manager): the GL context
    is released then."""

    def __init__(self, model: mujoco.MjModel, settings: VideoSettings) -> None:
        model = copy.copy(model)  # its offscreen buffer sized for the frames: not the caller's
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), int(settings.width_px))
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), int(settings.height_px))
        self.model = model
        self.settings = settings
        self.data = mujoco.MjData(model)
        self.camera = _camera(model, settings.camera)
        try:
            with warnings.catch_warnings():  # GLFW warns of a missing display, then fails
                warnings.simplefilter("ignore")
                self._renderer = mujoco.Renderer(
                    model, int(settings.height_px), int(settings.width_px)
                )
        except ValueError as exc:  # a size beyond the model's offscreen buffer
            raise ParameterError(
                f"video size {settings.width_px}x{settings.height_px}: {exc}"
            ) from None
        except Exception as exc:  # no GL backend: a missing library, no display
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise RenderError(
                f"offscreen rendering failed ({_backend()}: {first}); install {PACKAGES}"
            ) from None

    def render(self, qpos: np.ndarray) -> np.ndarray:
        """The frame of pose ``qpos`` [MuJoCo's generalised coordinates]."""
        d = self.data
        d.qpos[:] = qpos
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        mujoco.mj_camlight(self.model, d)
        self._renderer.update_scene(d, self.camera)
        return self._renderer.render()

    def close(self) -> None:
        renderer, self._renderer = getattr(self, "_renderer", None), None
        if renderer is not None:
            renderer.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def pixel_of(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    camera: int,
    point: np.ndarray,
    size: tuple[int, int],
) -> np.ndarray:
    """Where the world ``point`` [m] falls in a ``size`` (width, height) [px] picture through
    ``camera`` at the data's pose: a pinhole of the camera's vertical field of view, x to the
    right and y down from the top-left corner [px]."""
    width, height = size
    relative = data.cam_xmat[camera].reshape(3, 3).T @ (point - data.cam_xpos[camera])
    focal = (height / 2) / math.tan(math.radians(model.cam_fovy[camera]) / 2)
    depth = -relative[2]  # a camera looks along its -z
    return np.array(
        [width / 2 + focal * relative[0] / depth, height / 2 - focal * relative[1] / depth]
    )


def _backend() -> str:
    """The GL backend MuJoCo chose when it was imported, and whether ``MUJOCO_GL`` changed
    since (MuJoCo reads it once)."""
    try:
        from mujoco.rendering.classic import gl_context

        chosen = getattr(gl_context, "_MUJOCO_GL", None)
    except ImportError:
        chosen = None
    asked = os.environ.get("MUJOCO_GL", "")
    chosen_name = chosen or "glfw"
    if chosen is not None and chosen != asked.lower().strip():
        now = asked or "(unset)"
        return (
            f"MuJoCo chose MUJOCO_GL={chosen_name} when first imported; MUJOCO_GL={now} is set "
            "now: set it before importing mujoco"
        )
    return f"MUJOCO_GL={chosen_name}"


def _camera(model: mujoco.MjModel, name: str) -> int | mujoco.MjvCamera:
    """A named camera's id, the scene's default one (:func:`~hydromj.model.camera.default_camera`),
    or a free camera framing the model."""
    if name:
        index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        if index < 0:
            known = [
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(model.ncam)
            ]
            raise ParameterError(
                f"video camera {name!r}: the scene has no such camera "
                f"(its cameras: {', '.join(n or '?' for n in known) or 'none'})"
            )
        return index
    camera = default_camera(model)
    if camera >= 0:
        return camera
    free = mujoco.MjvCamera()
    mujoco.mjv_defaultFreeCamera(model, free)
    return free


class FrameClock:
    """Picks, chunk by chunk of recorded rows, the rows whose poses make the frames: for
    each frame time the last row at or before it (the first row for any before it)."""

    def __init__(self, fps: float) -> None:
        self.fps = fps
        self.next_frame = 0

    def rows(self, times_s: np.ndarray) -> Iterator[int]:
        """The rows of this chunk (times ``times_s``, rising) that show the frames due."""
        if len(times_s) == 0:
            return
        while self.next_frame / self.fps <= times_s[-1] + 1e-9:
            due = self.next_frame / self.fps
            yield max(int(np.searchsorted(times_s, due + 1e-9, side="right")) - 1, 0)
            self.next_frame += 1


class H264Encoder:
    """Frames in, H.264 samples out (Annex B, no B-frames: one sample per frame, in
    order), for Rerun's ``VideoStream``; each sample with its frame's time [s]."""

    def __init__(self, settings: VideoSettings) -> None:
        import av

        codec = av.CodecContext.create("libx264", "w")
        codec.width, codec.height = int(settings.width_px), int(settings.height_px)
        codec.pix_fmt = "yuv420p"
        rate = _rate(settings)
        codec.framerate = rate
        codec.time_base = 1 / rate
        codec.options = {"tune": "zerolatency", "preset": "veryfast", "bf": "0"}
        self._codec = codec
        self._count = 0

    def encode(self, image: np.ndarray | None) -> list[tuple[float, bytes, bool]]:
        """The samples ready after ``image`` (None: flush the encoder)."""
        import av

        frame = None
        if image is not None:
            frame = av.VideoFrame.from_ndarray(image, format="rgb24").reformat(format="yuv420p")
            frame.pts = self._count
            self._count += 1
        return [
            (float(packet.pts * self._codec.time_base), bytes(packet), bool(packet.is_keyframe))
            for packet in self._codec.encode(frame)
        ]


class Mp4Writer:
    """Frames into an ``.mp4`` file (H.264), one frame per call."""

    def __init__(self, path: Path, settings: VideoSettings) -> None:
        import av

        self.path = path
        self._container = av.open(str(path), "w")
        stream = self._container.add_stream("libx264", rate=_rate(settings))
        stream.width, stream.height = int(settings.width_px), int(settings.height_px)
        stream.pix_fmt = "yuv420p"
        self._stream = stream

    def write(self, image: np.ndarray) -> None:
        import av

        frame = av.VideoFrame.from_ndarray(image, format="rgb24")
        self._container.mux(self._stream.encode(frame))

    def close(self) -> None:
        container, self._container = getattr(self, "_container", None), None
        if container is not None:
            container.mux(self._stream.encode(None))
            container.close()


class RunFrames:
    """A run's frames from its rows as they arrive: the poses of the rows
    :class:`FrameClock` picks, rendered (:class:`FrameRenderer`); ``names`` are the run's
    trace names, which must hold every ``qpos_k``."""

    def __init__(self, model: mujoco.MjModel, settings: VideoSettings, names) -> None:
        self.qpos_names = [f"{QPOS_PREFIX}{k}" for k in range(model.nq)]
        missing = sorted(set(self.qpos_names) - set(names))
        if missing:
            raise ValueError(f"a video needs every qpos_k among the run's traces: no {missing}")
        self._renderer = FrameRenderer(model, settings)
        self._clock = FrameClock(settings.fps)

    def frames(self, chunk: dict[str, np.ndarray]) -> Iterator[np.ndarray]:
        """The frames due in this chunk of rows, in order."""
        qpos = np.column_stack([chunk[n] for n in self.qpos_names])
        for row in self._clock.rows(chunk["time_s"]):
            yield self._renderer.render(qpos[row])

    def close(self) -> None:
        self._renderer.close()


def _rate(settings: VideoSettings) -> Fraction:
    return Fraction(settings.fps).limit_denominator(1000)


class Mp4Sink:
    """A run's video into an ``.mp4`` (H.264): a sink beside the recording's, rendering
    the frames from the rows' poses as they arrive; a run that fails keeps its frames."""

    def __init__(self, path: Path | str, model: mujoco.MjModel, settings: VideoSettings) -> None:
        from hydromj.logging.paths import check_writable

        self.path = check_writable(Path(path))
        self.model = model
        self.settings = settings
        self._frames: RunFrames | None = None
        self._writer: Mp4Writer | None = None

    def open(self, names, metadata) -> None:
        self._frames = RunFrames(self.model, self.settings, names)
        self._writer = Mp4Writer(self.path, self.settings)

    def write(self, chunk) -> None:
        if self._frames is None or self._writer is None:
            return
        for image in self._frames.frames(chunk):
            self._writer.write(image)

    def close(self, result) -> None:
        if self._writer is not None:
            self._writer.close()
        if self._frames is not None:
            self._frames.close()
        self._frames = self._writer = None
