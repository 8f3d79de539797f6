"""The units a person reads: one per quantity wherever hydromj shows a value (a run's summary,
the viewer's overlay, a recording's plots, the design report), so a pressure is in bar in
all of them. Files, traces and every parameter a run takes stay SI (a pressure in Pa): this
module only turns an SI value into what is shown.

    shown("pressure", 2.1e7, ".1f")   # '210.0 bar'
"""

from __future__ import annotations

from typing import NamedTuple


class DisplayUnit(NamedTuple):
    """How one quantity is shown: its unit and the factor from the SI unit it is kept in."""

    unit: str
    per_si: float  # shown value = SI value × per_si
    si_unit: str


DISPLAY_UNITS: dict[str, DisplayUnit] = {
    "pressure": DisplayUnit("bar", 1e-5, "Pa"),
    "force": DisplayUnit("N", 1.0, "N"),
    "torque": DisplayUnit("N·m", 1.0, "N·m"),
    "position": DisplayUnit("m", 1.0, "m"),
    "angle": DisplayUnit("rad", 1.0, "rad"),
    "length error": DisplayUnit("mm", 1e3, "m"),
    "angle error": DisplayUnit("mrad", 1e3, "rad"),
    "flow": DisplayUnit("L/min", 6e4, "m^3/s"),
    "energy": DisplayUnit("kJ", 1e-3, "J"),
    "current": DisplayUnit("A", 1.0, "A"),
    "time": DisplayUnit("s", 1.0, "s"),
}
"""Each quantity's display unit (the guide's table, docs/guide/cli.md, is this one: a test
compares them): bar for pressure (Pa is unreadable at 200 bar, MPa is not what hydraulic
people say), L/min for flow, kJ for a run's energy; a tracking error in mm or mrad, a pose in
m or rad; the rest SI."""


def shown(quantity: str, value_si: float, spec: str = ".4g") -> str:
    """``value_si`` (in the quantity's SI unit) as shown, formatted by ``spec``, with its
    unit."""
    unit = DISPLAY_UNITS[quantity]
    return f"{value_si * unit.per_si:{spec}} {unit.unit}"


def label(quantity: str) -> str:
    """``[unit]`` for a plot's label."""
    return f"[{DISPLAY_UNITS[quantity].unit}]"


def scale(quantity: str) -> float:
    """The factor from the quantity's SI value to the shown one."""
    return DISPLAY_UNITS[quantity].per_si


UNIT_SUFFIXES = tuple(
    sorted(
        {
            "_nm_s_rad": "N·m·s/rad",
            "_nm_rad": "N·m/rad",
            "_n_s_m": "N·s/m",
            "_kg_m2": "kg·m²",
            "_kg_m3": "kg/m³",
            "_n_m3": "N/m³",
            "_m3_s_pa": "m³/(s·Pa)",
            "_m3_per_s_pa": "m³/(s·Pa)",
            "_m3_s_a_sqrt_pa": "m³/(s·A·Pa^0.5)",
            "_m3_per_rad": "m³/rad",
            "_m_per_a": "m/A",
            "_m_per_pa": "m/Pa",
            "_a_per_rad": "A/rad",
            "_a_per_m": "A/m",
            "_a_per_pa": "A/Pa",
            "_a_s_per_rad": "A·s/rad",
            "_a_s_per_m": "A·s/m",
            "_rad_s_pa": "rad/(s·Pa)",
            "_pa_s": "Pa·s",
            "_m3_s": "m³/s",
            "_m3": "m³",
            "_m2": "m²",
            "_m_s": "m/s",
            "_rad_s": "rad/s",
            "_n_m": "N/m",
            "_nm": "N·m",
            "_pa": "Pa",
            "_rad": "rad",
            "_hz": "Hz",
            "_kg": "kg",
            "_1_s": "1/s",
            "_s": "s",
            "_m": "m",
            "_n": "N",
            "_a": "A",
        }.items(),
        key=lambda item: -len(item[0]),
    )
)
"""A parameter name's SI suffix and its unit, longest first (``stiffness_nm_rad``: N·m/rad);
a name with none is a ratio or a gain [1]."""


def parameter_label(key: str) -> tuple[str, float]:
    """A run description's key (``environment.stiffness_nm_rad``) in words with the unit it
    is shown in (``environment stiffness [N·m/rad]``), and the factor from its SI value to
    the shown one (a pressure in bar)."""
    words, name = key.rsplit(".", 1) if "." in key else ("", key)
    for suffix, unit in UNIT_SUFFIXES:
        if name.endswith(suffix):
            stem = name.removesuffix(suffix)
            if unit == "Pa":
                return _words(words, stem) + f" {label('pressure')}", scale("pressure")
            return _words(words, stem) + f" [{unit}]", 1.0
    return _words(words, name) + " [1]", 1.0


def _words(group: str, stem: str) -> str:
    return " ".join(part for part in (group.replace(".", " "), stem.replace("_", " ")) if part)
