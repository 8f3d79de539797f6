"""A stationary, rigid wall: the paper's §5.2 environment, damped if asked."""

from __future__ import annotations

import dataclasses
from typing import ClassVar

from hydromj.environments.base import Environment, Tip, angle_param, face_geom, vector
from hydromj.params import param, validate
from hydromj.units import lb_in_to_nm


@dataclasses.dataclass(frozen=True)
class RigidFace(Environment):
    """The fields of a rigid face met at θ_e: its contact stiffness and damping."""

    stiffness_nm_rad: float = param(
        lb_in_to_nm(1000.0), "N·m/rad", 1e-3, 1e6, "K_e: paper §5.2, 1000 lb-in/rad"
    )
    angle_rad: float = angle_param(0.1, "θ_e: paper §5.2")
    damping_nm_s_rad: float = param(0.0, "N·m·s/rad", 0.0, 1e4, "B_e: the paper's wall is undamped")

    def __post_init__(self) -> None:
        validate(self)

    @property
    def contact_angle_rad(self) -> float:
        return self.angle_rad

    def face_stiffness_nm_rad(self) -> float:
        return self.stiffness_nm_rad

    def face_damping_nm_s_rad(self) -> float:
        return self.damping_nm_s_rad

    def contact_changes(
        self, stiffness_nm_rad: float, angle_rad: float, damping_nm_s_rad: float
    ) -> dict[str, float] | None:
        """The face's own stiffness, angle and damping."""
        return {
            "stiffness_nm_rad": stiffness_nm_rad,
            "angle_rad": angle_rad,
            "damping_nm_s_rad": damping_nm_s_rad,
        }

    def _face(self, tip: Tip, solref: tuple[float, float], solimp: tuple, rgba: str) -> str:
        return face_geom(tip, self.angle_rad, solref, solimp, rgba)

    def _contact_text(self) -> str:
        damped = f", B_e = {self.damping_nm_s_rad:g} N·m·s/rad" if self.damping_nm_s_rad else ""
        return (
            f"K_e = {self.stiffness_nm_rad:g} N·m/rad at theta_e = {self.angle_rad:g} rad{damped}"
        )


@dataclasses.dataclass(frozen=True)
class Wall(RigidFace):
    """A flat face fixed to the world at θ_e: torque ``−K_e δ − B_e δ̇`` for a penetration
    δ = θ − θ_e > 0 (``−(K_e/2) sin 2δ`` exactly: the face is flat, met at a lever)."""

    kind: ClassVar[str] = "wall"
    face_body: ClassVar[str | None] = "wall"

    def describe(self) -> str:
        return f"a wall: {self._contact_text()}"

    def bodies(self, tip: Tip, solref: tuple[float, float], solimp: tuple) -> str:
        face = self._face(tip, solref, solimp, "0.4 0.6 0.9 0.6")
        return f'<body name="wall" pos="{vector(*tip.axis_point)}">{face}</body>'
