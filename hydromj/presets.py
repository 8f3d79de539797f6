"""Named hydraulic parameter sets that an MJCF actuator can refer to."""

from __future__ import annotations

from hydromj.errors import ParameterError
from hydromj.params import HydraulicParams

PRESETS: dict[str, HydraulicParams] = {
    "sarcos_elbow": HydraulicParams(),
}


def preset(name: str) -> HydraulicParams:
    """The preset called ``name``; a clear error lists the known ones."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ParameterError(
            f"unknown hydraulic preset {name!r}; known: {', '.join(sorted(PRESETS))}"
        ) from None
