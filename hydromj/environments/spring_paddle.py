"""A flexible environment: a paddle on its own hinge, coaxial with the elbow, held by a
torsional spring and damper; its mass may sit off the axis."""

from __future__ import annotations

import dataclasses
from typing import ClassVar

from hydromj.environments.base import (
    STANDARD_GRAVITY_M_S2,
    Environment,
    Tip,
    angle_param,
    face_geom,
    number,
    vector,
)
from hydromj.params import param, param_range, validate


@dataclasses.dataclass(frozen=True)
class SpringPaddle(Environment):
    """Contact stiffness K_c in series with the paddle's spring K (plus the pendulum
    stiffness m g c of a mass hanging c below the axis): ``K_c K' / (K_c + K')``,
    ``K' = K + m g c``, felt statically."""

    kind: ClassVar[str] = "spring_paddle"
    face_body: ClassVar[str | None] = "paddle"

    stiffness_nm_rad: float = param(100.0, "N·m/rad", 1e-3, 1e6, "K: the paddle's spring")
    damping_nm_s_rad: float = param(1.0, "N·m·s/rad", 0.0, 1e4, "B: the paddle's damper")
    contact_stiffness_nm_rad: float = param(
        2000.0, "N·m/rad", 1e-3, 1e7, "K_c: the face itself, in series with the spring"
    )
    angle_rad: float = angle_param(0.1, "θ_e: where the face stands, paddle at rest")
    inertia_kg_m2: float = param(
        0.01, "kg·m^2", 1e-6, 1e3, "the paddle's inertia about its centre of mass (y axis)"
    )
    mass_kg: float = param(0.5, "kg", 1e-4, 1e3, "the paddle's mass")
    mass_offset_m: float = param(
        0.25, "m", 0.0, 2.0, "c: its centre of mass below the hinge axis at rest"
    )

    def __post_init__(self) -> None:
        validate(self)

    def stiffness_felt_nm_rad(self, gravity_m_s2: float = STANDARD_GRAVITY_M_S2) -> float:
        spring = self.stiffness_nm_rad + self._gravity_stiffness(gravity_m_s2)
        contact = self.contact_stiffness_nm_rad
        return contact * spring / (contact + spring)

    def _gravity_stiffness(self, gravity_m_s2: float) -> float:
        """The hanging mass's restoring stiffness m g c about the hinge [N·m/rad]."""
        return self.mass_kg * gravity_m_s2 * self.mass_offset_m

    def contact_changes(
        self, stiffness_nm_rad: float, angle_rad: float, damping_nm_s_rad: float
    ) -> dict[str, float] | None:
        """The paddle's spring K that puts a felt ``stiffness_nm_rad`` [N·m/rad] in series
        with its face (face, mass and damper kept), and its angle. None for a damped face
        (this face has no damping of its own), at or above the face's stiffness (no spring is
        that stiff), or where K leaves its range."""
        contact = self.contact_stiffness_nm_rad
        if damping_nm_s_rad != self.face_damping_nm_s_rad() or not 0 < stiffness_nm_rad < contact:
            return None
        gravity = self._gravity_stiffness(STANDARD_GRAVITY_M_S2)
        spring = contact * stiffness_nm_rad / (contact - stiffness_nm_rad) - gravity
        low, high = param_range(SpringPaddle, "stiffness_nm_rad")
        if not low <= spring <= high:
            return None
        return {"stiffness_nm_rad": spring, "angle_rad": angle_rad}

    @property
    def contact_angle_rad(self) -> float:
        return self.angle_rad

    def face_stiffness_nm_rad(self) -> float:
        return self.contact_stiffness_nm_rad  # the face undamped: B is the spring's

    def describe(self) -> str:
        return (
            f"a paddle on a spring: K = {self.stiffness_nm_rad:g} N·m/rad in series with a face "
            f"of {self.contact_stiffness_nm_rad:g} N·m/rad at theta_e = {self.angle_rad:g} rad, "
            f"{self.mass_kg:g} kg {self.mass_offset_m:g} m off the axis"
        )

    def bodies(self, tip: Tip, solref: tuple[float, float], solimp: tuple) -> str:
        face = face_geom(tip, self.angle_rad, solref, solimp, "0.5 0.8 0.4 0.6")
        i = number(self.inertia_kg_m2)
        return (
            f'<body name="paddle" pos="{vector(*tip.axis_point)}">'
            f'<joint name="paddle" type="hinge" axis="0 1 0" '
            f'stiffness="{number(self.stiffness_nm_rad)}" springref="0" '
            f'damping="{number(self.damping_nm_s_rad)}"/>'
            f'<inertial pos="{vector(0.0, 0.0, -self.mass_offset_m)}" '
            f'mass="{number(self.mass_kg)}" diaginertia="{i} {i} {i}"/>'
            f"{face}</body>"
        )
