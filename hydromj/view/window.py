"""MuJoCo's passive viewer as the session's :class:`~hydromj.view.session.Screen`."""

from __future__ import annotations

import math
import os
import threading
import warnings
from collections.abc import Callable

import mujoco

from hydromj.errors import ViewerError

CLOSE_WAIT_S = 5.0
"""How long closing waits for the viewer's thread to let go of the window [s]."""


def check_display() -> None:
    """Refuse early, in one line, where no window can open: no ``DISPLAY`` (nor Wayland's),
    or one GLFW cannot open."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise ViewerError(
            "no display to open MuJoCo's viewer on (DISPLAY is unset): run it on a desktop, "
            "under a virtual one (xvfb-run -s '+extension GLX' hydromj view ...), or record "
            "the run instead (hydromj run --video)"
        )
    import glfw

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        opened = glfw.init()
    if not opened:
        why = str(caught[-1].message).strip() if caught else "glfw.init() failed"
        raise ViewerError(f"MuJoCo's viewer cannot open a window ({why}): check DISPLAY")
    glfw.terminate()


def aim_like(
    free: mujoco.MjvCamera, model: mujoco.MjModel, data: mujoco.MjData, camera: int
) -> None:
    """Point the viewer's free camera as the scene's ``camera`` looks (the mouse still turns
    it): the same eye and direction, turning about the point of that line of sight nearest
    the model's centre."""
    eye = data.cam_xpos[camera]
    forward = -data.cam_xmat[camera].reshape(3, 3)[:, 2]  # a camera looks along its -z
    distance = max(float(forward @ (model.stat.center - eye)), 1e-3)
    free.type = mujoco.mjtCamera.mjCAMERA_FREE
    free.lookat[:] = eye + distance * forward
    free.distance = distance
    free.azimuth = math.degrees(math.atan2(forward[1], forward[0]))
    free.elevation = math.degrees(math.asin(max(-1.0, min(1.0, float(forward[2])))))


class ViewerWindow:
    """MuJoCo's passive viewer on ``model`` and ``data``, its camera aimed as the scene's
    first camera looks; keys go to ``on_key`` (GLFW codes, from the viewer's thread).
    :meth:`close` waits until the viewer's thread has let go of the window."""

    def __init__(
        self, model: mujoco.MjModel, data: mujoco.MjData, on_key: Callable[[int], None]
    ) -> None:
        check_display()
        import mujoco.viewer

        before = set(threading.enumerate())
        self.handle = mujoco.viewer.launch_passive(model, data, key_callback=on_key)
        self._threads = [t for t in threading.enumerate() if t not in before]
        if model.ncam:
            with self.handle.lock():
                aim_like(self.handle.cam, model, data, 0)

    def is_running(self) -> bool:
        return self.handle.is_running()

    def sync(self) -> None:
        self.handle.sync()

    def show(self, labels: str, values: str) -> None:
        where = mujoco.mjtGridPos.mjGRID_BOTTOMLEFT  # the link stays in sight above it
        self.handle.set_texts((mujoco.mjtFontScale.mjFONTSCALE_150, where, labels, values))

    def close(self) -> None:
        self.handle.close()
        for thread in self._threads:
            thread.join(CLOSE_WAIT_S)
