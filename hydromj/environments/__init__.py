"""Environments the link meets, from physical parameters in SI units: stationary or moving,
rigid or flexible. Each is a frozen, validated parameter dataclass whose MJCF the scene
builder (:mod:`hydromj.environments.builder`) writes around a model, with its MuJoCo contact
parameters computed for the actual pair of bodies (:mod:`hydromj.environments.contact`)."""

from hydromj.environments.base import Driver, Environment, Tip, find_tip
from hydromj.environments.brittle_roof import BrittleRoof
from hydromj.environments.contact import (
    ContactParameters,
    contact_inverse_weight,
    contact_parameters,
    torsional_contact_parameters,
)
from hydromj.environments.free_space import FreeSpace
from hydromj.environments.registry import ENVIRONMENTS, environment_from
from hydromj.environments.spring_paddle import SpringPaddle
from hydromj.environments.swaying_pole import SwayingPole
from hydromj.environments.wall import Wall

__all__ = [
    "ENVIRONMENTS",
    "BrittleRoof",
    "ContactParameters",
    "Driver",
    "Environment",
    "FreeSpace",
    "SpringPaddle",
    "SwayingPole",
    "Tip",
    "Wall",
    "contact_inverse_weight",
    "contact_parameters",
    "environment_from",
    "find_tip",
    "torsional_contact_parameters",
]
