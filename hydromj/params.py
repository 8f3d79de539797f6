"""Parameter sets as frozen dataclasses in SI units, validated on creation.

Each field carries its unit, allowed range and a one-line source in its metadata, so the
CLI's parameter table, ``--set`` and the error messages all read from one place.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, NamedTuple, TypeVar

from hydromj.errors import ParameterError, did_you_mean
from hydromj.units import psi_to_pa

T = TypeVar("T")


def param(
    default: Any, unit: str, low: float, high: float, source: str, optional: bool = False
) -> Any:
    """A dataclass field with unit, closed allowed range ``[low, high]`` and source;
    ``default=dataclasses.MISSING`` makes the field required; ``optional`` lets it be None
    (meaning: taken from elsewhere, as the docstring of the field says)."""
    return dataclasses.field(
        default=default,
        metadata={"unit": unit, "range": (low, high), "source": source, "optional": optional},
    )


def flag(default: bool, source: str) -> Any:
    """A yes/no dataclass field with its source (validated as a bool)."""
    return dataclasses.field(default=default, metadata={"unit": "", "flag": True, "source": source})


def is_flag(cls: type, name: str) -> bool:
    """True when field ``name`` of ``cls`` is a :func:`flag`."""
    return any(f.name == name and f.metadata.get("flag") for f in dataclasses.fields(cls))


def _unit_suffix(unit: str) -> str:
    """`` [unit]`` after a range, nothing for a ratio (unit ``1``: no stray "1")."""
    return "" if unit in ("", "1") else f" {unit}"


def _check_number(owner: str, f: dataclasses.Field, value: Any) -> None:
    low, high = f.metadata["range"]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{owner}.{f.name} must be a number, got {value!r}")
    if not math.isfinite(value) or not low <= value <= high:
        raise ParameterError(
            f"{owner}.{f.name} = {value!r} is outside the allowed range "
            f"[{low:g}, {high:g}]{_unit_suffix(f.metadata['unit'])}"
        )


def validate(obj: Any) -> None:
    """Raise :class:`ParameterError` naming the first field that is not finite or in range."""
    owner = type(obj).__name__
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if f.metadata.get("flag"):
            if not isinstance(value, bool):
                raise ParameterError(f"{owner}.{f.name} must be true or false, got {value!r}")
        elif "range" in f.metadata and not (value is None and f.metadata.get("optional")):
            _check_number(owner, f, value)


def _settable(f: dataclasses.Field) -> bool:
    return "range" in f.metadata or bool(f.metadata.get("flag"))


def field_names(cls: type) -> list[str]:
    """Names of the validated fields (numbers and flags) of a parameter dataclass."""
    return [f.name for f in dataclasses.fields(cls) if _settable(f)]


def replace_checked(obj: T, changes: Mapping[str, float]) -> T:
    """``dataclasses.replace`` that names unknown fields and validates the result."""
    known = field_names(type(obj))
    for name in changes:
        if name not in known:
            raise ParameterError(
                f"unknown parameter {name!r} for {type(obj).__name__}; "
                f"{did_you_mean(name, known)}known: {', '.join(known)}"
            )
    return dataclasses.replace(obj, **changes)


class FieldInfo(NamedTuple):
    """What ``param()`` (or ``flag()``) says of a field: unit, allowed values, source."""

    unit: str
    allowed: str  # "[low, high]" or "true|false"
    source: str
    is_flag: bool


def param_range(cls: type, name: str) -> tuple[float, float]:
    """The allowed range ``[low, high]`` of field ``name`` of a parameter dataclass."""
    field = next(f for f in dataclasses.fields(cls) if f.name == name)
    low, high = field.metadata["range"]
    return float(low), float(high)


def field_info(cls: type) -> dict[str, FieldInfo]:
    """The :class:`FieldInfo` of every validated field of a parameter dataclass."""
    info = {}
    for f in dataclasses.fields(cls):
        if f.metadata.get("flag"):
            info[f.name] = FieldInfo("", "true|false", f.metadata["source"], True)
        elif "range" in f.metadata:
            low, high = f.metadata["range"]
            info[f.name] = FieldInfo(
                f.metadata["unit"], f"[{low:g}, {high:g}]", f.metadata["source"], False
            )
    return info


def describe(obj: Any) -> list[tuple[str, Any, FieldInfo]]:
    """Rows ``(name, value, info)`` of a parameter dataclass, for tables."""
    return [(name, getattr(obj, name), info) for name, info in field_info(type(obj)).items()]


def check_value(cls: type, name: str, value: Any) -> float:
    """One value for numeric field ``name`` of ``cls``, checked as :func:`validate` checks
    it: an unknown name, a non-number or a value out of range is a :class:`ParameterError`."""
    numeric = {f.name: f for f in dataclasses.fields(cls) if "range" in f.metadata}
    if name not in numeric:
        raise ParameterError(
            f"unknown parameter {name!r} for {cls.__name__}; {did_you_mean(name, numeric)}"
            f"known: {', '.join(numeric)}"
        )
    _check_number(cls.__name__, numeric[name], value)
    return float(value)


def line_resistance(viscosity_pa_s: float, length_m: float, diameter_m: float) -> float:
    """Laminar (Hagen-Poiseuille) resistance of a round line, ``128 mu l / (pi d^4)``
    [Pa·s/m^3]."""
    return 128 * viscosity_pa_s * length_m / (math.pi * diameter_m**4)


def line_inertance(density_kg_m3: float, length_m: float, diameter_m: float) -> float:
    """Fluid inertance ``rho l / A`` of a round line [kg/m^4]."""
    return density_kg_m3 * length_m / (math.pi * diameter_m**2 / 4)


@dataclasses.dataclass(frozen=True)
class HydraulicParams:
    """Jet-pipe servovalve, lines and rotary vane chambers of one hydraulic actuator.

    Defaults are the SARCOS elbow *estimate* documented in ``models/sarcos_elbow/README.md``;
    the paper's own identified values (its reference [1]) could not be recovered.
    Pressures are absolute.
    """

    # Supply and oil.
    supply_pressure_pa: float = param(
        psi_to_pa(3000.0), "Pa", 1e5, 1e8, "3000 psi: SARCOS-class arms, Moog mini servovalves"
    )
    return_pressure_pa: float = param(
        2e5, "Pa", 0.0, 1e7, "estimate: tank (atmospheric) plus return-line drop"
    )
    bulk_modulus_pa: float = param(
        1.0e9, "Pa", 1e7, 1e11, "estimate: mineral oil 1.5 GPa softened by hoses (0.7-1.2 GPa)"
    )
    entrained_air_fraction: float = param(
        0.002, "1", 0.0, 0.2, "estimate: free air volume fraction at atmospheric pressure"
    )
    oil_density_kg_m3: float = param(860.0, "kg/m^3", 500.0, 2000.0, "ISO VG 32 mineral oil")
    oil_viscosity_pa_s: float = param(
        0.0275, "Pa·s", 1e-4, 1.0, "ISO VG 32 at 40 °C: 32 mm^2/s times 860 kg/m^3"
    )
    discharge_coefficient: float = param(
        0.61, "1", 0.1, 1.0, "sharp-edged orifice, pi/(pi+2): Merritt (1967)"
    )
    laminar_transition_pa: float = param(
        1e4, "Pa", 1.0, 1e6, "regularisation: orifice law turns linear below this drop"
    )
    # Torque motor and jet pipe.
    rated_current_a: float = param(1.0, "A", 1e-3, 100.0, "paper §2.2: input limited to ±1 A")
    hysteresis_half_width_a: float = param(
        0.01, "A", 0.0, 1.0, "estimate: 2 % of rated current total width (catalogues: < 3 %)"
    )
    torque_motor_lag_s: float = param(
        3e-4, "s", 1e-6, 0.1, "estimate: eddy-current lag of the torque motor"
    )
    valve_natural_frequency_rad_s: float = param(
        2 * math.pi * 200.0, "rad/s", 10.0, 1e5, "estimate: 200 Hz (catalogues 100-250 Hz)"
    )
    valve_damping_ratio: float = param(0.7, "1", 0.01, 10.0, "estimate (catalogues 0.5-0.9)")
    tip_gain_m_per_a: float = param(
        3.6e-4, "m/A", 1e-6, 1e-2, "B/omega_n^2 of eq. 1; 1 A moves the jet 0.8 radius"
    )
    flow_force_m_per_pa: float = param(
        1.8e-13, "m/Pa", 0.0, 1e-10, "estimate: 1 % of stroke at full receiver pressure drop"
    )
    jet_radius_m: float = param(
        0.45e-3, "m", 1e-5, 1e-2, "estimate: sized for about 3 L/min no-load flow at 1 A"
    )
    receiver_offset_m: float = param(
        0.45e-3, "m", 0.0, 1e-2, "receivers touch at the null: centres one jet radius off"
    )
    spill_ratio: float = param(
        0.6, "1", 0.0, 1.0, "estimate: share of the uncovered receiver mouth open to return"
    )
    clearance_area_m2: float = param(
        2e-8, "m^2", 0.0, 1e-5, "estimate: tip-to-receiver gap, about 3 % of the mouth"
    )
    # Ports, lines and chambers.
    port_volume_m3: float = param(2e-7, "m^3", 1e-10, 1e-3, "estimate: receiver passages")
    line_length_m: float = param(0.05, "m", 1e-4, 10.0, "estimate: valve mounted on the joint")
    line_diameter_m: float = param(2.5e-3, "m", 1e-4, 0.1, "estimate: drilled passage")
    chamber_volume_m3: float = param(
        1e-5, "m^3", 1e-8, 1e-2, "V_c + V_p per side at theta = 0 (V_t = 2e-5 m^3)"
    )
    displacement_m3_per_rad: float = param(
        5e-6, "m^3/rad", 1e-9, 1e-2, "D_v: about 100 N·m stall torque at 20.7 MPa"
    )
    leakage_m3_per_s_pa: float = param(
        2e-13, "m^3/(s·Pa)", 0.0, 1e-9, "R_v: cross-port leakage (range 1e-13 to 5e-13)"
    )
    proof_pressure_pa: float = param(
        psi_to_pa(4500.0),
        "Pa",
        1e5,
        1e9,
        "estimate: 1.5 x the 3000 psi supply (a usual proof-test margin)",
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.return_pressure_pa >= self.supply_pressure_pa:
            raise ParameterError(
                "HydraulicParams.return_pressure_pa must be below supply_pressure_pa "
                f"({self.return_pressure_pa:g} >= {self.supply_pressure_pa:g} Pa)"
            )
        if self.proof_pressure_pa <= self.supply_pressure_pa:
            raise ParameterError(
                "HydraulicParams.proof_pressure_pa must be above supply_pressure_pa "
                f"({self.proof_pressure_pa:g} <= {self.supply_pressure_pa:g} Pa)"
            )

    # Derived quantities [SI].
    @property
    def line_resistance_pa_s_m3(self) -> float:
        """Laminar (Hagen-Poiseuille) line resistance [Pa·s/m^3] (:func:`line_resistance`)."""
        return line_resistance(self.oil_viscosity_pa_s, self.line_length_m, self.line_diameter_m)

    @property
    def line_inertance_kg_m4(self) -> float:
        """Fluid inertance of one line [kg/m^4] (:func:`line_inertance`)."""
        return line_inertance(self.oil_density_kg_m3, self.line_length_m, self.line_diameter_m)

    @property
    def total_volume_m3(self) -> float:
        """V_t: both chambers and lines at theta = 0 [m^3]."""
        return 2 * self.chamber_volume_m3

    @property
    def stall_torque_nm(self) -> float:
        """D_v (P_S - P_R): torque with one chamber at supply, the other at return [N·m]."""
        return self.displacement_m3_per_rad * (self.supply_pressure_pa - self.return_pressure_pa)

    def hydraulic_natural_frequency_rad_s(self, inertia_kg_m2: float) -> float:
        """omega_h = sqrt(4 beta D_v^2 / (V_t J)) for a rigid load of inertia J [rad/s]."""
        return math.sqrt(
            4
            * self.bulk_modulus_pa
            * self.displacement_m3_per_rad**2
            / (self.total_volume_m3 * inertia_kg_m2)
        )


@dataclasses.dataclass(frozen=True)
class RotorParams:
    """The vane rotor and the shaft that joins it to the link, integrated inside the
    actuator's implicit block with the hydraulics (a *folded* actuator): MuJoCo sees the link
    alone and the shaft torque ``K_s (θ_v − θ) + c_s (ω_v − ω)``, so the shaft's stiff mode
    (~3.5e3 rad/s on the elbow) no longer bounds MuJoCo's step. Declared in MJCF with
    ``<numeric name="hydromj:ACTUATOR:rotor:FIELD" data="..."/>``, every field: there are no
    defaults, so another actuator never borrows the elbow's. The SARCOS elbow's values are
    estimates in ``models/sarcos_elbow/README.md``."""

    inertia_kg_m2: float = param(
        dataclasses.MISSING, "kg·m^2", 1e-9, 1e3, "J_v: the vane rotor about its axis"
    )
    damping_nm_s_rad: float = param(
        dataclasses.MISSING, "N·m·s/rad", 0.0, 1e6, "viscous seal drag on the rotor"
    )
    shaft_stiffness_nm_rad: float = param(
        dataclasses.MISSING, "N·m/rad", 1e-3, 1e12, "K_s: torsional stiffness G J_p / L"
    )
    shaft_damping_nm_s_rad: float = param(
        dataclasses.MISSING, "N·m·s/rad", 0.0, 1e6, "c_s: structural damping of the shaft"
    )

    def __post_init__(self) -> None:
        validate(self)

    def shaft_mode_rad_s(self) -> float:
        """sqrt(K_s / J_v): the rotor's mode against a link held still [rad/s]."""
        return math.sqrt(self.shaft_stiffness_nm_rad / self.inertia_kg_m2)
