"""The environment kinds by name, as scenes and run descriptions name them."""

from __future__ import annotations

from collections.abc import Mapping

import mujoco

from hydromj.environments.base import Environment
from hydromj.environments.brittle_roof import BrittleRoof
from hydromj.environments.free_space import FreeSpace
from hydromj.environments.spring_paddle import SpringPaddle
from hydromj.environments.swaying_pole import SwayingPole
from hydromj.environments.wall import Wall
from hydromj.errors import ParameterError, SceneError
from hydromj.model.mjcf import custom_numbers, custom_text
from hydromj.params import replace_checked

ENVIRONMENTS: dict[str, type] = {
    cls.kind: cls for cls in (FreeSpace, Wall, SpringPaddle, SwayingPole, BrittleRoof)
}
"""Every environment kind."""


def environment_from(kind: str, values: Mapping[str, float]) -> Environment:
    """The environment ``kind`` with ``values`` for some of its fields (the rest default);
    a clear error names an unknown kind, field or value."""
    cls = ENVIRONMENTS.get(kind)
    if cls is None:
        raise ParameterError(
            f"unknown environment kind {kind!r}; known: {', '.join(sorted(ENVIRONMENTS))}"
        )
    return replace_checked(cls(), dict(values))


def declared_environment(model: mujoco.MjModel, name: str) -> Environment | None:
    """The environment a scene says it was built from (``hydromj:environment``), or None
    for a hand-made one."""
    kind = custom_text(model, "hydromj:environment")
    if kind is None:
        return None
    try:
        return environment_from(kind, custom_numbers(model, "hydromj:environment:"))
    except ParameterError as exc:
        raise SceneError(f"scene {name}: environment: {exc}") from None
