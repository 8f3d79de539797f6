"""No environment at all: the elbow in free space, gravity only."""

from __future__ import annotations

import dataclasses
from typing import ClassVar

from hydromj.environments.base import Environment, Tip


@dataclasses.dataclass(frozen=True)
class FreeSpace(Environment):
    """Nothing to touch."""

    kind: ClassVar[str] = "free_space"

    def describe(self) -> str:
        return "the SARCOS elbow in free space, gravity only"

    def bodies(self, tip: Tip, solref: tuple[float, float], solimp: tuple) -> str:
        return ""
