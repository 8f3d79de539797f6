"""A moving environment: a rigid pole whose face sways about the elbow axis with a set
amplitude and frequency (a prescribed motion: a mocap body turned before every MuJoCo step),
as a pole does in the wind in live-line work; the controller must keep pressing on it."""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import mujoco

from hydromj.control.base import Measurement
from hydromj.environments.base import Tip, vector
from hydromj.environments.wall import RigidFace
from hydromj.errors import SceneError
from hydromj.params import param, validate


def quat_about_y(angle_rad: float) -> tuple[float, float, float, float]:
    """MuJoCo's (w, x, y, z) quaternion of a turn about +y."""
    return (math.cos(0.5 * angle_rad), 0.0, math.sin(0.5 * angle_rad), 0.0)


@dataclasses.dataclass(frozen=True)
class SwayingPole(RigidFace):
    """The face stands at ``θ_e + A sin(2π f t)``; contact as the wall's (K_e, B_e)."""

    kind: ClassVar[str] = "swaying_pole"
    face_body: ClassVar[str | None] = "pole"

    sway_amplitude_rad: float = param(0.01, "rad", 0.0, 0.5, "A: amplitude of the sway")
    sway_frequency_hz: float = param(1.0, "Hz", 0.0, 50.0, "f: frequency of the sway")

    def __post_init__(self) -> None:
        validate(self)

    def describe(self) -> str:
        return (
            f"a swaying pole: {self._contact_text()}, swaying ±{self.sway_amplitude_rad:g} rad at "
            f"{self.sway_frequency_hz:g} Hz"
        )

    def sway_rad(self, time_s: float) -> float:
        """φ(t): how far the face stands ahead of θ_e [rad]."""
        return self.sway_amplitude_rad * math.sin(2 * math.pi * self.sway_frequency_hz * time_s)

    def bodies(self, tip: Tip, solref: tuple[float, float], solimp: tuple) -> str:
        face = self._face(tip, solref, solimp, "0.6 0.5 0.3 0.8")
        return f'<body name="pole" mocap="true" pos="{vector(*tip.axis_point)}">{face}</body>'

    def driver(self, model: mujoco.MjModel) -> SwayDriver:
        return SwayDriver(self, model)


class SwayDriver:
    """Turns the pole before every MuJoCo step to φ(t) at the step's start."""

    per_step = True
    signal_names = ("environment_angle_rad",)

    def __init__(self, pole: SwayingPole, model: mujoco.MjModel) -> None:
        self.pole = pole
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "pole")
        if body < 0 or model.body_mocapid[body] < 0:
            raise SceneError(
                "the swaying pole's driver moves the mocap body 'pole', which the model lacks"
            )
        self.mocap = int(model.body_mocapid[body])
        self._angle = 0.0

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.step(model, data)

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        data.mocap_quat[self.mocap] = quat_about_y(self.pole.sway_rad(data.time))

    def tick(self, model: mujoco.MjModel, data: mujoco.MjData, meas: Measurement) -> None:
        self._angle = self.pole.sway_rad(meas.time_s)

    def signals(self) -> tuple[float, ...]:
        return (self.pole.angle_rad + self._angle,)
