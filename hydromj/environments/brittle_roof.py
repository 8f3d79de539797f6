"""An environment that gives way: a plate (a fire-damaged roof under a cutting tool) that
holds like a wall until the torque on it passes a threshold, then breaks: from the next tick
on it touches nothing and falls away."""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import mujoco

from hydromj.control.base import Measurement
from hydromj.environments.base import FACE_GEOM, Tip, vector
from hydromj.environments.swaying_pole import quat_about_y
from hydromj.environments.wall import RigidFace
from hydromj.errors import SceneError
from hydromj.params import param, validate

FALL_SPEED_RAD_S = 2.0
"""How fast the broken plate turns away, for the 3D view [rad/s] (it touches nothing)."""


@dataclasses.dataclass(frozen=True)
class BrittleRoof(RigidFace):
    """Holds as a wall (K_e, B_e at θ_e) while the torque on it stays below
    ``break_torque_nm``; checked every controller tick, so the break comes within one tick
    of the torque passing the threshold."""

    kind: ClassVar[str] = "brittle_roof"
    face_body: ClassVar[str | None] = "roof"

    break_torque_nm: float = param(
        1.5, "N·m", 1e-3, 1e4, "the torque on the plate at which it gives way"
    )

    def __post_init__(self) -> None:
        validate(self)

    def describe(self) -> str:
        return f"a brittle roof: {self._contact_text()}, gives way at {self.break_torque_nm:g} N·m"

    def bodies(self, tip: Tip, solref: tuple[float, float], solimp: tuple) -> str:
        face = self._face(tip, solref, solimp, "0.7 0.4 0.3 0.8")
        return f'<body name="roof" mocap="true" pos="{vector(*tip.axis_point)}">{face}</body>'

    def driver(self, model: mujoco.MjModel) -> BreakDriver:
        return BreakDriver(self, model)


class BreakDriver:
    """Breaks the plate at the first tick whose torque on it reaches the threshold: its
    contacts are switched off (on this simulation's own model copy) and it turns away."""

    per_step = False
    signal_names = ("environment_broken",)

    def __init__(self, roof: BrittleRoof, model: mujoco.MjModel) -> None:
        self.roof = roof
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "roof")
        if body < 0 or model.body_mocapid[body] < 0:
            raise SceneError(
                "the brittle roof's driver moves the mocap body 'roof', which the model lacks"
            )
        self.mocap = int(model.body_mocapid[body])
        self.geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FACE_GEOM)
        self._collides = (
            int(model.geom_contype[self.geom]),
            int(model.geom_conaffinity[self.geom]),
        )
        self.break_time_s: float | None = None

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        model.geom_contype[self.geom], model.geom_conaffinity[self.geom] = self._collides
        data.mocap_quat[self.mocap] = quat_about_y(0.0)
        self.break_time_s = None

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Nothing per step: the plate holds or is gone."""

    def tick(self, model: mujoco.MjModel, data: mujoco.MjData, meas: Measurement) -> None:
        if self.break_time_s is None:
            if -meas.contact_torque_nm >= self.roof.break_torque_nm:
                self.break_time_s = meas.time_s
                model.geom_contype[self.geom] = 0
                model.geom_conaffinity[self.geom] = 0
            return
        fallen = FALL_SPEED_RAD_S * (meas.time_s - self.break_time_s)
        data.mocap_quat[self.mocap] = quat_about_y(fallen)

    def signals(self) -> tuple[float, ...]:
        return (0.0 if self.break_time_s is None else 1.0,)
