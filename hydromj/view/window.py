"""MuJoCo's passive viewer as the session's :class:`~hydromj.view.session.Screen`."""

from __future__ import annotations

import math
import os
import threading
import warnings
from collections.abc import Callable

import mujoco
import numpy as np

from hydromj.errors import ViewerError
from hydromj.model.camera import camera_view, default_camera
from hydromj.view.overlay import keys_text

KEYS = keys_text()

CLOSE_WAIT_S = 5.0
"""How long closing waits for the viewer's thread to let go of the window [s]."""
ZOOM_OUT = 1.3
"""The viewer's camera stands this much farther than the scene camera's framing: the overlay
takes the 3D view's corners."""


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
    it): the same direction, turning about the point of its line of sight nearest the
    model's centre (:func:`~hydromj.model.camera.camera_view`), from :data:`ZOOM_OUT` times as
    far."""
    eye, target, _ = camera_view(model, data, camera)
    sight = target - eye
    distance = float(np.linalg.norm(sight))
    forward = sight / distance
    free.type = mujoco.mjtCamera.mjCAMERA_FREE
    free.lookat[:] = target
    free.distance = ZOOM_OUT * distance
    free.azimuth = math.degrees(math.atan2(forward[1], forward[0]))
    free.elevation = math.degrees(math.asin(max(-1.0, min(1.0, float(forward[2])))))


class ViewerWindow:
    """MuJoCo's passive viewer on ``model`` and ``data``, its camera aimed as the scene's
    default camera looks; keys go to ``on_key`` (GLFW codes, from the viewer's thread).
    :meth:`close` waits until the viewer's thread has let go of the window."""

    def __init__(
        self, model: mujoco.MjModel, data: mujoco.MjData, on_key: Callable[[int], None]
    ) -> None:
        check_display()
        import mujoco.viewer

        before = set(threading.enumerate())
        # MuJoCo's panels start hidden, the scene and the overlay then have the window (Tab
        # and Shift+Tab show them).
        self.handle = mujoco.viewer.launch_passive(
            model, data, key_callback=on_key, show_left_ui=False, show_right_ui=False
        )
        self._threads = [t for t in threading.enumerate() if t not in before]
        self._aim = default_camera(model)  # once the viewer has set up its own camera
        self._model, self._data = model, data

    def is_running(self) -> bool:
        return self.handle.is_running()

    def sync(self) -> None:
        self.handle.sync()
        if self._aim >= 0 and self.handle.is_running():
            with self.handle.lock():
                aim_like(self.handle.cam, self._model, self._data, self._aim)
            self._aim = -1

    def push(self) -> None:
        """MuJoCo's drag spring for the state now (``mjv_applyPerturbForce``, as the viewer's
        own sync does once a frame), every other body's applied force cleared."""
        d = self._data
        with self.handle.lock():
            d.xfrc_applied[:] = 0.0
            perturb = self.handle.perturb
            if perturb.active and perturb.select > 0:
                mujoco.mjv_applyPerturbForce(self._model, d, perturb)

    def show(self, labels: str, values: str) -> None:
        font = mujoco.mjtFontScale.mjFONTSCALE_100
        grid = mujoco.mjtGridPos
        self.handle.set_texts(
            [(font, grid.mjGRID_BOTTOMLEFT, labels, values), (font, grid.mjGRID_TOPLEFT, *KEYS)]
        )

    def close(self) -> None:
        self.handle.close()
        for thread in self._threads:
            thread.join(CLOSE_WAIT_S)
