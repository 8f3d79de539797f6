"""Shared helpers for the tests."""

from __future__ import annotations

import dataclasses
import math

import mujoco

from hydromj.control.open_loop import OpenLoop  # noqa: F401 (the tests' open loop)
from hydromj.sim import Scene


def sine_current(amplitude_a: float = 0.3, frequency_hz: float = 1.0):
    return lambda t: amplitude_a * math.sin(2 * math.pi * frequency_hz * t)


def modified_scene(scene: Scene, edit) -> Scene:
    """A copy of ``scene`` whose compiled model ``edit(model)`` has changed."""
    import copy

    model = copy.copy(scene.model)
    edit(model)
    return dataclasses.replace(scene, model=model)


def no_friction(model: mujoco.MjModel) -> None:
    model.dof_frictionloss[:] = 0.0


def default_signals() -> None:
    """For ``subprocess.Popen(preexec_fn=...)``: SIGINT back to its default in the child, so
    that Python installs its KeyboardInterrupt handler there even when this test run was
    started with SIGINT ignored (a background job of a non-interactive shell, nohup)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def explicit_scene(folder, timestep_s: float = 1e-3):
    """A free-space scene stepped by explicit Euler at ``timestep_s`` [s]: the vane-shaft mode
    (3.5 krad/s) is unstable beyond 5.7e-4 s, so its runs diverge (the default discrete
    integrator is stable at any step). Written into ``folder``; its path."""
    from hydromj.resources import MODELS_DIR

    path = folder / "explicit_free_space.xml"
    path.write_text(
        '<mujoco><compiler angle="radian"/>'
        f'<include file="{MODELS_DIR / "sarcos_elbow" / "elbow.xml"}"/>'
        f'<option integrator="Euler" timestep="{timestep_s}"/></mujoco>'
    )
    return path


def json_numbers(data, path=""):
    """Every leaf (number, bool, text) of a JSON tree, by its ``/``-separated path."""
    if isinstance(data, dict):
        for key, value in data.items():
            yield from json_numbers(value, f"{path}/{key}")
    elif isinstance(data, list):
        for k, value in enumerate(data):
            yield from json_numbers(value, f"{path}/{k}")
    else:
        yield path, data
