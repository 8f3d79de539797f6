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
    """A free-space scene of the tendon elbow (the rotor a MuJoCo body, the shaft a tendon)
    stepped by explicit Euler at ``timestep_s`` [s]: the vane-shaft mode (3.5 krad/s) is
    unstable beyond 5.7e-4 s, so its runs diverge (the discrete integrator is stable at any
    step, and the shipped elbow carries its shaft in the actuator). Written into
    ``folder``; its path."""
    from hydromj.resources import MODELS_DIR

    path = folder / "explicit_free_space.xml"
    path.write_text(
        '<mujoco><compiler angle="radian"/>'
        f'<include file="{MODELS_DIR / "sarcos_elbow" / "elbow_tendon.xml"}"/>'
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


def random_hydraulic_state(rng, params, scale, out) -> None:
    """Fill ``out[:9]`` with a random hydraulic state over the whole envelope: currents
    beyond the rated one, the jet over both receivers and past them, pressures from near
    zero to supply, any line flow (``scale``: the states' scale)."""
    out[0] = rng.uniform(-1.0, 1.0)
    out[1] = rng.uniform(-2.5, 2.5) * params.jet_radius_m
    out[2] = rng.normal() * 0.1 * scale[2]
    out[3:5] = rng.uniform(0.3e6, 20e6, 2)
    out[5:7] = rng.normal(size=2) * 0.3 * scale[5]
    out[7:9] = rng.uniform(0.05e6, 20.5e6, 2)
