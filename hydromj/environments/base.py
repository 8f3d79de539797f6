"""What every environment shares: the link's tip it is met by, the face it offers, and the
small interface the scene builder and the simulation loop use."""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar, NamedTuple, Protocol

import mujoco
import numpy as np

from hydromj.control.base import Measurement
from hydromj.errors import SceneError
from hydromj.params import param

TIP_GEOM = "tip"
"""The link's geom that meets environments (a sphere), named in the model."""
FACE_GEOM = "face"
"""The environment's geom the tip meets, named so by every builder."""
LINK_BODY_JOINT = "elbow"
FACE_HALF_SIZE_M = 0.3
STANDARD_GRAVITY_M_S2 = 9.81
"""The gravity a scene's felt stiffness is stated for [m/s²] (MuJoCo's default, 9.81)."""
"""Half-size of a face's slab [m]: deep, wide and tall enough that a tip pushed 0.5 rad into
it stays nearer the front face than any other (else the contact normal turns)."""


class Tip(NamedTuple):
    """Where the link meets environments: the elbow axis point in the world, the tip
    sphere's lever from the axis and its radius [m]."""

    axis_point: tuple[float, float, float]
    lever_m: float
    radius_m: float
    body: int  # body id of the link in the compiled model


def find_tip(model: mujoco.MjModel) -> Tip:
    """The tip sphere of a compiled model (geom ``tip`` on the body of joint ``elbow``,
    hanging along −z at θ = 0, elbow axis +y)."""
    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TIP_GEOM)
    joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, LINK_BODY_JOINT)
    if geom < 0 or model.geom_type[geom] != mujoco.mjtGeom.mjGEOM_SPHERE:
        raise SceneError(f"the environment builders need a sphere geom named {TIP_GEOM!r}")
    body = int(model.geom_bodyid[geom])
    if (
        joint < 0
        or model.jnt_bodyid[joint] != body
        or not np.allclose(model.jnt_axis[joint], (0, 1, 0))
    ):
        raise SceneError(
            f"the environment builders need the {TIP_GEOM!r} geom on the body of the hinge "
            f"{LINK_BODY_JOINT!r}, turning about +y"
        )
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    offset = model.geom_pos[geom]
    if abs(offset[0]) > 1e-12 or abs(offset[1]) > 1e-12 or offset[2] >= 0:
        raise SceneError(
            f"the environment builders need the {TIP_GEOM!r} geom straight below the axis"
        )
    point = tuple(float(v) for v in data.xpos[body])
    return Tip(point, float(-offset[2]), float(model.geom_size[geom, 0]), body)  # type: ignore[arg-type]


def number(value: float) -> str:
    """A float as MJCF text that reads back exactly."""
    return repr(float(value))


def vector(*values: float) -> str:
    return " ".join(number(v) for v in values)


def face_geom(
    tip: Tip, angle_rad: float, solref: tuple[float, float], solimp: tuple, rgba: str
) -> str:
    """A slab whose front face touches the tip sphere exactly when the link is at
    ``angle_rad``, in a frame at the elbow axis point (turned about +y by the angle)."""
    h = FACE_HALF_SIZE_M
    x, z = -(tip.radius_m + h), -tip.lever_m
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    pos = (x * c + z * s, 0.0, -x * s + z * c)
    return (
        f'<geom name="{FACE_GEOM}" type="box" priority="1" size="{vector(h, h, h)}" '
        f'pos="{vector(*pos)}" euler="{vector(0.0, angle_rad, 0.0)}" condim="1" '
        f'solref="{vector(*solref)}" solimp="{vector(*solimp)}" rgba="{rgba}"/>'
    )


class Driver(Protocol):
    """The moving part of an environment, run by the MuJoCo plant: ``tick`` after each
    measurement, ``step`` before each MuJoCo step (when ``per_step``)."""

    per_step: bool
    signal_names: tuple[str, ...]

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None: ...

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None: ...

    def tick(self, model: mujoco.MjModel, data: mujoco.MjData, meas: Measurement) -> None: ...

    def signals(self) -> tuple[float, ...]: ...


class Environment:
    """Mixin of the environment parameter dataclasses (frozen, validated by ``param()``).

    ``kind`` names it in scenes and run descriptions; ``face_body`` is the body whose geom
    :data:`FACE_GEOM` meets the tip (None: nothing to meet). Subclasses with a face give its
    angle, stiffness and damping, the MJCF of their bodies and, if they move on their own, a
    :class:`Driver`.
    """

    kind: ClassVar[str]
    face_body: ClassVar[str | None] = None

    @property
    def contact_angle_rad(self) -> float:
        """θ at which the tip first meets the face (with everything else at rest); NaN for
        nothing to meet."""
        return math.nan

    def face_stiffness_nm_rad(self) -> float:
        """The torsional stiffness of the contact itself (the face), about the elbow axis."""
        return 0.0

    def face_damping_nm_s_rad(self) -> float:
        """The torsional damping of the contact itself."""
        return 0.0

    def describe(self) -> str:
        """One line for ``hydromj scenes``."""
        raise NotImplementedError

    def bodies(self, tip: Tip, solref: tuple[float, float], solimp: tuple) -> str:
        """MJCF of the environment's bodies, for ``<worldbody>``."""
        raise NotImplementedError

    def stiffness_felt_nm_rad(self, gravity_m_s2: float = STANDARD_GRAVITY_M_S2) -> float:
        """The static torsional stiffness the link feels in contact (for references)."""
        return self.face_stiffness_nm_rad()

    def contact_changes(
        self, stiffness_nm_rad: float, angle_rad: float, damping_nm_s_rad: float
    ) -> dict[str, float] | None:
        """The changes of this environment's own fields under which the link meets a contact
        of felt stiffness [N·m/rad] at ``angle_rad`` with face damping [N·m·s/rad] (the
        design rule judges a K_e range in the scene so), or None where its fields cannot
        give that contact. None here: an environment with no contact to move."""
        return None

    def driver(self, model: mujoco.MjModel) -> Driver | None:
        """The runtime part, if the environment moves or changes on its own."""
        return None

    def fields(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}  # type: ignore[arg-type]


def angle_param(default: float, source: str) -> Any:
    """θ_e: where the face stands ahead of the link's home pose (θ = 0)."""
    return param(default, "rad", 1e-3, 1.5, source)
