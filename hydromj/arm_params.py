"""Parameter sets of an arm's run beyond its hydraulics: the surface it meets, a payload its
controller does not know of, and how the controller's nominal rigid-body model departs from
the plant. Frozen dataclasses in SI units with unit, range and source (:func:`param`)."""

from __future__ import annotations

import dataclasses

from hydromj.params import param, validate


@dataclasses.dataclass(frozen=True)
class SurfaceParams:
    """The surface's contact with the tool's tip: a normal force ``K pen + B pen_rate``
    (MuJoCo's soft contact set in physical units, :mod:`hydromj.environments.contact`)."""

    stiffness_n_m: float = param(1e4, "N/m", 1.0, 1e9, "K_e: a padded wall or table")
    damping_n_s_m: float = param(0.0, "N·s/m", 0.0, 1e6, "B_e: undamped, as the paper's wall")

    def __post_init__(self) -> None:
        validate(self)


@dataclasses.dataclass(frozen=True)
class PayloadParams:
    """A point mass held at the tool's centre of mass: in the plant only (the wrist sensor
    reads its weight as a force from outside, as it would on the arm)."""

    mass_kg: float = param(0.0, "kg", 0.0, 100.0, "none")

    def __post_init__(self) -> None:
        validate(self)


@dataclasses.dataclass(frozen=True)
class NominalModelParams:
    """The controller's belief about the arm against the plant's: its rigid-body model's
    masses and inertias, and the vanes' seal friction, scaled."""

    mass_scale: float = param(1.0, "1", 0.01, 10.0, "every body's mass and inertia; 1: exact")
    friction_scale: float = param(1.0, "1", 0.0, 10.0, "every vane's Coulomb and viscous friction")

    def __post_init__(self) -> None:
        validate(self)
