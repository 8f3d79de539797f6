"""Parameter sets of a hydraulic *circuit*: one supply shared by spool valves and cylinders.

Frozen dataclasses in SI units, validated on creation, each field with its unit, range and
source (:func:`~hydromj.params.param`), as the elbow's :class:`~hydromj.params.HydraulicParams`.
Datasheet units (bar, L/min) are converted in :mod:`hydromj.units`. Pressures are absolute.
The defaults are a small-excavator class estimate, each source saying why of the default;
the presets that differ say why in :mod:`hydromj.presets`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

from hydromj.errors import ParameterError
from hydromj.params import (
    HydraulicParams,
    flag,
    line_inertance,
    line_resistance,
    param,
    validate,
)
from hydromj.units import bar_to_pa, lpm_to_m3_s, psi_to_pa


@dataclasses.dataclass(frozen=True)
class SupplyParams:
    """The supply every valve of a model draws from, and the oil: an ideal constant pressure
    (the paper's choice), or a pump with a relief valve, an accumulator and the supply line.

    The pump delivers ``Q_p - C_p (P_s - P_R)``; a pressure-compensated pump (a compensator
    setting given) destrokes linearly from full flow at the setting to none one band above.
    The relief valve passes ``(P_s - P_crack) Q_rated / override`` above its cracking
    pressure. The accumulator's gas, pre-charged to ``P_0`` at the shell volume, follows
    ``P V^n = P_0 V_0^n``; below ``P_0`` it holds no oil. The return side is a tank at
    ``return_pressure_pa``."""

    ideal: bool = flag(True, "the paper's choice: a supply that never sags")
    supply_pressure_pa: float = param(
        bar_to_pa(210.0), "Pa", 1e5, 1e8, "ideal: held; pumped: where a run starts"
    )
    return_pressure_pa: float = param(
        bar_to_pa(2.0), "Pa", 0.0, 1e7, "estimate: tank plus the return line's drop"
    )
    bulk_modulus_pa: float = param(
        1.2e9, "Pa", 1e7, 1e11, "estimate: mineral oil 1.5 GPa softened by hoses"
    )
    entrained_air_fraction: float = param(
        0.002, "1", 0.0, 0.2, "estimate: free air volume fraction at atmospheric pressure"
    )
    oil_density_kg_m3: float = param(860.0, "kg/m^3", 500.0, 2000.0, "ISO VG 32 mineral oil")
    laminar_transition_pa: float = param(
        bar_to_pa(0.1), "Pa", 1.0, 1e6, "regularisation: orifice law turns linear below this"
    )
    pump_flow_m3_s: float = param(
        lpm_to_m3_s(40.0), "m^3/s", 0.0, 1.0, "estimate: 20 cm^3/rev at 2000 rpm (40 L/min)"
    )
    pump_leakage_m3_s_pa: float = param(
        1.6e-12, "m^3/(s·Pa)", 0.0, 1e-8, "estimate: 95 % volumetric efficiency at 200 bar"
    )
    compensator_pressure_pa: float | None = param(
        None, "Pa", 1e5, 1e8, "none: fixed displacement; else where the pump destrokes", True
    )
    compensator_band_pa: float = param(
        bar_to_pa(10.0), "Pa", 1e3, 1e7, "estimate: full flow to none over 10 bar"
    )
    relief_cracking_pressure_pa: float = param(
        bar_to_pa(230.0), "Pa", 1e5, 1e8, "estimate: 10 % above the working pressure"
    )
    relief_rated_flow_m3_s: float = param(
        lpm_to_m3_s(40.0), "m^3/s", 1e-7, 1.0, "the pump's full flow (datasheet point)"
    )
    relief_override_pa: float = param(
        bar_to_pa(10.0), "Pa", 1e3, 1e7, "estimate: pressure rise at the rated flow"
    )
    accumulator_volume_m3: float = param(
        1e-3, "m^3", 0.0, 1.0, "estimate: a 1 L bladder accumulator; 0: none"
    )
    accumulator_precharge_pa: float = param(
        bar_to_pa(140.0), "Pa", 1e5, 1e8, "estimate: 2/3 of the working pressure"
    )
    polytropic_exponent: float = param(
        1.4, "1", 1.0, 1.67, "nitrogen: 1.4 adiabatic (fast), 1.0 isothermal (slow)"
    )
    line_volume_m3: float = param(
        4e-4, "m^3", 1e-7, 1.0, "estimate: pump outlet and 2 m of 16 mm hose"
    )

    proof_pressure_pa: float = param(
        bar_to_pa(345.0),
        "Pa",
        1e5,
        1e9,
        "estimate: 1.5 x the 230 bar relief setting (proof-test margin)",
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.return_pressure_pa >= self.supply_pressure_pa:
            raise ParameterError(
                "SupplyParams.return_pressure_pa must be below supply_pressure_pa "
                f"({self.return_pressure_pa:g} >= {self.supply_pressure_pa:g} Pa)"
            )
        if self.proof_pressure_pa <= self.supply_pressure_pa:
            raise ParameterError(
                "SupplyParams.proof_pressure_pa must be above supply_pressure_pa "
                f"({self.proof_pressure_pa:g} <= {self.supply_pressure_pa:g} Pa)"
            )
        if self.relief_cracking_pressure_pa <= self.return_pressure_pa:
            raise ParameterError(
                "SupplyParams.relief_cracking_pressure_pa must be above return_pressure_pa "
                f"({self.relief_cracking_pressure_pa:g} <= {self.return_pressure_pa:g} Pa)"
            )

    @property
    def relief_gain_m3_s_pa(self) -> float:
        """The relief valve's flow per pressure above cracking [m^3/(s·Pa)]."""
        return self.relief_rated_flow_m3_s / self.relief_override_pa


@dataclasses.dataclass(frozen=True)
class SpoolValveParams:
    """A 4-way (P, T, A, B) spool valve from datasheet numbers, as industrial proportional
    and servo valves are specified: the rated flow at a rated pressure drop per land with the
    full command, the spool's second-order response (natural frequency and damping), the lap
    as a share of the full stroke (positive overlap, negative underlap) and the internal
    leakage at null. Each land passes ``K x sqrt(dp)`` with ``K`` chosen so the full command
    meets the datasheet point whatever the lap, plus a laminar leakage through its clearance.
    The command is a current; the full stroke at ``rated_current_a``."""

    rated_flow_m3_s: float = param(
        lpm_to_m3_s(60.0),
        "m^3/s",
        1e-7,
        1.0,
        "datasheet: the flow at full command and the rated drop",
    )
    rated_drop_pa: float = param(
        bar_to_pa(35.0), "Pa", 1e4, 1e7, "per land: 70 bar over P-A-B-T, as servo valves rate"
    )
    natural_frequency_rad_s: float = param(
        2.0 * math.pi * 40.0, "rad/s", 1.0, 1e5, "estimate: 40 Hz (servo-proportional class)"
    )
    damping_ratio: float = param(0.8, "1", 0.05, 10.0, "estimate (datasheet Bode plots)")
    lap_fraction: float = param(
        0.0, "1", -0.2, 0.5, "critically lapped; > 0 overlap, < 0 underlap [share of stroke]"
    )
    leakage_flow_m3_s: float = param(
        lpm_to_m3_s(0.3), "m^3/s", 0.0, 1e-2, "estimate: P to T at null, ports blocked"
    )
    leakage_test_pressure_pa: float = param(
        bar_to_pa(100.0), "Pa", 1e5, 1e8, "the pressure the leakage is given at"
    )
    rated_current_a: float = param(
        0.01, "A", 1e-4, 100.0, "±10 mA input: the full stroke (onboard electronics class)"
    )

    proof_pressure_pa: float = param(
        bar_to_pa(472.5),
        "Pa",
        1e5,
        1e9,
        "estimate: 1.5 x a 315 bar class valve's port rating (proof-test margin)",
    )

    kind: ClassVar[str] = "spool"

    def __post_init__(self) -> None:
        validate(self)

    @property
    def flow_gain(self) -> float:
        """``K``: a land's flow per unit opening per sqrt(Pa) [m^3/(s·Pa^0.5)]."""
        return self.rated_flow_m3_s / ((1.0 - self.lap_fraction) * math.sqrt(self.rated_drop_pa))

    @property
    def land_leakage_m3_s_pa(self) -> float:
        """One land's laminar leakage conductance [m^3/(s·Pa)]: with the ports blocked at
        null, P reaches T through two paths of two lands in series, ``G dp`` in all."""
        return self.leakage_flow_m3_s / self.leakage_test_pressure_pa


def _elbow_field(name: str) -> Any:
    """The elbow's :class:`~hydromj.params.HydraulicParams` field ``name``: its default,
    unit, range and source, declared once there."""
    elbow = {f.name: f for f in dataclasses.fields(HydraulicParams)}[name]
    return dataclasses.field(default=elbow.default, metadata=elbow.metadata)


@dataclasses.dataclass(frozen=True)
class JetPipeValveParams:
    """The elbow's jet-pipe servovalve as a circuit's valve: its torque motor, jet pipe,
    receivers and the lines to the actuator (:func:`~hydromj.hydraulics.truth_model.
    valve_line_rhs`), drawing from the circuit's supply. Every field, default and source is
    the elbow's (:class:`~hydromj.params.HydraulicParams`); the oil (its density, bulk
    modulus and air), the tank and the laminar transition are the supply's."""

    oil_viscosity_pa_s: float = _elbow_field("oil_viscosity_pa_s")
    discharge_coefficient: float = _elbow_field("discharge_coefficient")
    rated_current_a: float = _elbow_field("rated_current_a")
    hysteresis_half_width_a: float = _elbow_field("hysteresis_half_width_a")
    torque_motor_lag_s: float = _elbow_field("torque_motor_lag_s")
    valve_natural_frequency_rad_s: float = _elbow_field("valve_natural_frequency_rad_s")
    valve_damping_ratio: float = _elbow_field("valve_damping_ratio")
    tip_gain_m_per_a: float = _elbow_field("tip_gain_m_per_a")
    flow_force_m_per_pa: float = _elbow_field("flow_force_m_per_pa")
    jet_radius_m: float = _elbow_field("jet_radius_m")
    receiver_offset_m: float = _elbow_field("receiver_offset_m")
    spill_ratio: float = _elbow_field("spill_ratio")
    clearance_area_m2: float = _elbow_field("clearance_area_m2")
    port_volume_m3: float = _elbow_field("port_volume_m3")
    line_length_m: float = _elbow_field("line_length_m")
    line_diameter_m: float = _elbow_field("line_diameter_m")
    proof_pressure_pa: float = _elbow_field("proof_pressure_pa")

    kind: ClassVar[str] = "jet_pipe"

    def __post_init__(self) -> None:
        validate(self)

    @classmethod
    def from_hydraulic(cls, params: HydraulicParams) -> JetPipeValveParams:
        """The valve of the elbow's ``params`` (its supply and chambers left out)."""
        return cls(**{f.name: getattr(params, f.name) for f in dataclasses.fields(cls)})

    def line_resistance_pa_s_m3(self) -> float:
        """Each line's laminar resistance [Pa·s/m^3] (:func:`~hydromj.params.line_resistance`)."""
        return line_resistance(self.oil_viscosity_pa_s, self.line_length_m, self.line_diameter_m)

    def line_inertance_kg_m4(self, supply: SupplyParams) -> float:
        """Each line's inertance [kg/m^4] in ``supply``'s oil
        (:func:`~hydromj.params.line_inertance`)."""
        return line_inertance(supply.oil_density_kg_m3, self.line_length_m, self.line_diameter_m)

    def hydraulic_params(
        self, supply: SupplyParams, vane: VaneParams | None = None
    ) -> HydraulicParams:
        """The elbow's parameter set of this valve on ``vane`` at ``supply``'s setting: what
        the elbow's steady-state functions (the reduced model's flow gain, leakage and bulk
        modulus, :mod:`hydromj.hydraulics.steady_state`) take. The proof pressure is the
        lower of the valve's and the vane's. Without a vane (the valve's own numbers, as its
        no-load flow), the elbow's vane."""
        vane = vane or VaneParams()
        return HydraulicParams(
            supply_pressure_pa=supply.supply_pressure_pa,
            return_pressure_pa=supply.return_pressure_pa,
            bulk_modulus_pa=supply.bulk_modulus_pa,
            entrained_air_fraction=supply.entrained_air_fraction,
            laminar_transition_pa=supply.laminar_transition_pa,
            oil_density_kg_m3=supply.oil_density_kg_m3,
            chamber_volume_m3=vane.chamber_volume_m3,
            displacement_m3_per_rad=vane.displacement_m3_per_rad,
            leakage_m3_per_s_pa=vane.leakage_m3_per_s_pa,
            **{
                f.name: min(getattr(self, f.name), vane.proof_pressure_pa)
                if f.name == "proof_pressure_pa"
                else getattr(self, f.name)
                for f in dataclasses.fields(self)
            },
        )


@dataclasses.dataclass(frozen=True)
class CylinderParams:
    """A double-acting, single-rod cylinder: cap side (1, bore area) and rod side (2,
    annulus), each with its dead volume (hoses and end clearance), the piston seal's leakage
    and friction, and stiff end stops (cushions) beyond the stroke. Extension ``x`` runs
    from 0 (retracted) to the stroke; the force pushes it out. In a model, ``x`` is MuJoCo's
    actuator length less ``retracted_length_m`` (a slide joint's position, or the distance
    between two sites along a spatial tendon)."""

    bore_m: float = param(
        0.07, "m", 1e-3, 2.0, "piston diameter: A1 = pi D^2 / 4 (presets: small excavators)"
    )
    rod_m: float = param(0.04, "m", 1e-3, 2.0, "rod diameter: A2 = pi (D^2 - d^2) / 4")
    stroke_m: float = param(0.5, "m", 1e-3, 20.0, "full travel from retracted")
    cap_dead_volume_m3: float = param(
        2e-4, "m^3", 1e-8, 1.0, "estimate: 1.5 m of 12 mm hose and the end clearance"
    )
    rod_dead_volume_m3: float = param(
        2e-4, "m^3", 1e-8, 1.0, "estimate: 1.5 m of 12 mm hose and the end clearance"
    )
    piston_leakage_m3_s_pa: float = param(
        5e-14, "m^3/(s·Pa)", 0.0, 1e-9, "estimate: 0.06 L/min across the piston at 200 bar"
    )
    coulomb_friction_n: float = param(
        400.0, "N", 0.0, 1e7, "estimate: about 0.5 % of the force at 200 bar"
    )
    viscous_friction_n_s_m: float = param(2000.0, "N·s/m", 0.0, 1e9, "estimate: 400 N at 0.2 m/s")
    friction_velocity_m_s: float = param(
        0.005, "m/s", 1e-6, 1.0, "regularisation: Coulomb friction as tanh(v / this)"
    )
    end_stop_stiffness_n_m: float = param(
        1e7, "N/m", 1e3, 1e11, "estimate: cushion, 1 mm under 10 kN"
    )
    end_stop_damping_n_s_m: float = param(
        1e5, "N·s/m", 0.0, 1e9, "estimate: cushion damping, while pressed in"
    )
    retracted_length_m: float = param(
        0.0, "m", -100.0, 100.0, "the mounting: the transmission's length fully retracted"
    )

    proof_pressure_pa: float = param(
        bar_to_pa(375.0),
        "Pa",
        1e5,
        1e9,
        "estimate: 1.5 x a 250 bar class mill-type cylinder (proof-test margin)",
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.rod_m >= self.bore_m:
            raise ParameterError(
                f"CylinderParams.rod_m must be below bore_m ({self.rod_m:g} >= {self.bore_m:g} m)"
            )

    kind: ClassVar[str] = "cylinder"

    def branch_values(self) -> dict[str, float]:
        """Its numbers in a circuit branch's terms (:func:`~hydromj.hydraulics.circuit_layout.
        pack_circuit`)."""
        return {
            "cap_area": self.cap_area_m2,
            "rod_area": self.rod_area_m2,
            "stroke": self.stroke_m,
            "cap_dead": self.cap_dead_volume_m3,
            "rod_dead": self.rod_dead_volume_m3,
            "piston_leak": self.piston_leakage_m3_s_pa,
            "coulomb": self.coulomb_friction_n,
            "viscous": self.viscous_friction_n_s_m,
            "friction_velocity": self.friction_velocity_m_s,
            "stop_stiffness": self.end_stop_stiffness_n_m,
            "stop_damping": self.end_stop_damping_n_s_m,
            "retracted_length": self.retracted_length_m,
        }

    @property
    def cap_area_m2(self) -> float:
        """A1: the bore's area [m^2]."""
        return math.pi * self.bore_m**2 / 4.0

    @property
    def rod_area_m2(self) -> float:
        """A2: the annulus around the rod [m^2]."""
        return math.pi * (self.bore_m**2 - self.rod_m**2) / 4.0


@dataclasses.dataclass(frozen=True)
class VaneParams:
    """A rotary vane actuator on a hinge, fed by a circuit's spool valve: chambers of
    ``V_0 ± D_v (θ - θ_mid)`` (the elbow's eqs. 2-3), cross-port leakage, seal friction and
    stiff end stops beyond its travel. Its shaft torque ``D_v (P1 - P2)`` turns the hinge it
    drives (positive: towards larger angles, chamber 1 growing). The SARCOS elbow's values
    (``models/sarcos_elbow/README.md``) are the defaults."""

    displacement_m3_per_rad: float = param(
        5e-6, "m^3/rad", 1e-9, 1e-2, "D_v: about 100 N·m stall torque at 20.7 MPa"
    )
    travel_rad: float = param(2.4, "rad", 1e-3, 6.2, "the vane's full sweep between its end stops")
    chamber_volume_m3: float = param(
        1e-5, "m^3", 1e-8, 1.0, "V_0: each side with its passages at mid-travel"
    )
    leakage_m3_per_s_pa: float = param(
        2e-13, "m^3/(s·Pa)", 0.0, 1e-9, "R_v: cross-port leakage (range 1e-13 to 5e-13)"
    )
    coulomb_friction_nm: float = param(
        2.0, "N·m", 0.0, 1e6, "estimate: the vane's seals (1 to 5 N·m)"
    )
    viscous_friction_nm_s_rad: float = param(
        1.0, "N·m·s/rad", 0.0, 1e6, "estimate: the vane's seals (0.5 to 5)"
    )
    friction_speed_rad_s: float = param(
        0.05,
        "rad/s",
        1e-6,
        10.0,
        "regularisation: tanh(ω / this); 0.05 keeps it within MuJoCo's step on light links",
    )
    end_stop_stiffness_nm_rad: float = param(
        1e4, "N·m/rad", 1.0, 1e9, "estimate: the stop pressed 0.01 rad under 100 N·m"
    )
    end_stop_damping_nm_s_rad: float = param(
        20.0, "N·m·s/rad", 0.0, 1e6, "estimate: cushion damping, while pressed in"
    )
    mid_angle_rad: float = param(
        0.0, "rad", -10.0, 10.0, "the mounting: the hinge's angle at mid-travel"
    )

    proof_pressure_pa: float = param(
        psi_to_pa(4500.0),
        "Pa",
        1e5,
        1e9,
        "estimate: 1.5 x a 3000 psi vane's rating, as the elbow's",
    )

    def __post_init__(self) -> None:
        validate(self)
        swept = self.displacement_m3_per_rad * self.travel_rad / 2.0
        if swept >= self.chamber_volume_m3:
            raise ParameterError(
                "VaneParams.chamber_volume_m3 must exceed what half the travel sweeps "
                f"({self.chamber_volume_m3:g} <= {swept:g} m^3): a chamber would empty"
            )

    kind: ClassVar[str] = "vane"

    def branch_values(self) -> dict[str, float]:
        """Its numbers in a circuit branch's terms (:func:`~hydromj.hydraulics.circuit_layout.
        pack_circuit`): both areas the displacement, the stroke its travel, the dead volumes
        what is left at either end, retracted at one end of the travel."""
        swept = self.displacement_m3_per_rad * self.travel_rad / 2.0
        return {
            "cap_area": self.displacement_m3_per_rad,
            "rod_area": self.displacement_m3_per_rad,
            "stroke": self.travel_rad,
            "cap_dead": self.chamber_volume_m3 - swept,
            "rod_dead": self.chamber_volume_m3 - swept,
            "piston_leak": self.leakage_m3_per_s_pa,
            "coulomb": self.coulomb_friction_nm,
            "viscous": self.viscous_friction_nm_s_rad,
            "friction_velocity": self.friction_speed_rad_s,
            "stop_stiffness": self.end_stop_stiffness_nm_rad,
            "stop_damping": self.end_stop_damping_nm_s_rad,
            "retracted_length": self.mid_angle_rad - self.travel_rad / 2.0,
        }
