"""Named parameter sets that an MJCF actuator (or a circuit's supply) can refer to.

- hydraulic (jet-pipe valve and vane): :data:`PRESETS`, :func:`preset`;
- circuits: :data:`SUPPLY_PRESETS`, :data:`VALVE_PRESETS`, :data:`CYLINDER_PRESETS`,
  :data:`VANE_PRESETS`, each read through :func:`circuit_preset`.
"""

from __future__ import annotations

import math
from typing import TypeVar

from hydromj.circuit_params import (
    CylinderParams,
    JetPipeValveParams,
    SpoolValveParams,
    SupplyParams,
    VaneParams,
)
from hydromj.errors import ParameterError
from hydromj.params import HydraulicParams
from hydromj.units import bar_to_pa, lpm_to_m3_s, psi_to_pa

T = TypeVar("T")

PRESETS: dict[str, HydraulicParams] = {
    "sarcos_elbow": HydraulicParams(),
}

SUPPLY_PRESETS: dict[str, SupplyParams] = {
    "ideal_210bar": SupplyParams(),
    "sarcos_3000psi": SupplyParams(supply_pressure_pa=psi_to_pa(3000.0)),
    "excavator_pump": SupplyParams(ideal=False),
    "compensated_pump": SupplyParams(ideal=False, compensator_pressure_pa=bar_to_pa(210.0)),
}
"""An ideal 210 bar supply; the SARCOS arm's ideal 3000 psi (the elbow's); a fixed pump
(40 L/min) with relief at 230 bar and a 1 L accumulator; the same pump pressure-compensated
at 210 bar."""

VALVE_PRESETS: dict[str, SpoolValveParams] = {
    "proportional_60lpm": SpoolValveParams(),
    "servo_40lpm": SpoolValveParams(
        rated_flow_m3_s=lpm_to_m3_s(40.0),
        natural_frequency_rad_s=2.0 * math.pi * 120.0,
        damping_ratio=0.7,
        leakage_flow_m3_s=lpm_to_m3_s(0.6),
    ),
    "servo_4lpm": SpoolValveParams(
        rated_flow_m3_s=lpm_to_m3_s(4.0),
        natural_frequency_rad_s=2.0 * math.pi * 200.0,
        damping_ratio=0.7,
        leakage_flow_m3_s=lpm_to_m3_s(0.1),
    ),
}
"""A 60 L/min servo-proportional valve (40 Hz, critically lapped); a 40 L/min servo valve
(120 Hz, more pilot leakage); a 4 L/min miniature servo valve (200 Hz: an arm joint's, as the
SARCOS elbow's jet-pipe valve passes a few L/min). Class estimates, not one maker's
datasheet."""

JET_PIPE_PRESETS: dict[str, JetPipeValveParams] = {
    "sarcos_jet_pipe": JetPipeValveParams(),
}
"""The SARCOS elbow's jet-pipe servovalve with its torque motor and lines (every value the
elbow's, :class:`~hydromj.params.HydraulicParams`) as a circuit's valve."""

CYLINDER_PRESETS: dict[str, CylinderParams] = {
    "boom_70_40": CylinderParams(),
    "stick_63_35": CylinderParams(bore_m=0.063, rod_m=0.035, stroke_m=0.45),
    "tool_50_30": CylinderParams(bore_m=0.05, rod_m=0.03, stroke_m=0.35, coulomb_friction_n=250.0),
}
"""Bore x rod in mm: a small excavator's boom, stick and bucket (tool) cylinders (class
estimates: 2-3 t machines have 60-80 mm boom bores)."""

VANE_PRESETS: dict[str, VaneParams] = {
    "sarcos_vane": VaneParams(),
}
"""The SARCOS elbow's vane (displacement, chambers, leakage of ``sarcos_elbow``) for a spool
valve's circuit, on any hinge."""

_CIRCUIT_PRESETS: dict[type, tuple[str, dict]] = {
    VaneParams: ("vane", VANE_PRESETS),
    SupplyParams: ("supply", SUPPLY_PRESETS),
    SpoolValveParams: ("valve", VALVE_PRESETS),
    JetPipeValveParams: ("jet-pipe valve", JET_PIPE_PRESETS),
    CylinderParams: ("cylinder", CYLINDER_PRESETS),
}


def valve_class(name: str) -> type[SpoolValveParams] | type[JetPipeValveParams]:
    """The valve kind whose preset is called ``name``: a jet pipe's, else a spool valve's
    (whose table then names what it lacks)."""
    return JetPipeValveParams if name in JET_PIPE_PRESETS else SpoolValveParams


def preset(name: str) -> HydraulicParams:
    """The preset called ``name``; a clear error lists the known ones."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ParameterError(
            f"unknown hydraulic preset {name!r}; known: {', '.join(sorted(PRESETS))}"
        ) from None


def circuit_preset(kind: type[T], name: str) -> T:
    """The ``kind`` (:class:`SupplyParams`, :class:`SpoolValveParams` or
    :class:`CylinderParams`) preset called ``name``; a clear error lists the known ones."""
    label, table = _CIRCUIT_PRESETS[kind]
    try:
        return table[name]
    except KeyError:
        raise ParameterError(
            f"unknown {label} preset {name!r}; known: {', '.join(sorted(table))}"
        ) from None
