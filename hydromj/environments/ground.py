"""The ground a machine's tool presses, as the spring-damper it is under the tool's edge,
from the ground's physical parameters.

A surface footing's vertical response on a soil: a Winkler spring and a radiation dashpot
over the bearing area ``A``,

    K = k_s · A                 [N/m]      k_s: the modulus of subgrade reaction [N/m³]
    B = ρ · V_La · A            [N·s/m]    V_La = 3.4 V_s / (π (1 − ν)),

the dashpot Gazetas's for a surface foundation at low frequency (Gazetas 1991, "Formulas and
charts for impedances of surface and embedded foundations", J. Geotech. Eng. 117(9), table
1: ``C_z = ρ V_La A_b``, with Lysmer's analog wave speed ``V_La``), the spring the subgrade
modulus a plate-load test measures (Bowles, *Foundation Analysis and Design*, 5th ed.,
table 9-1, for its ranges). A concrete slab on its bed is the same footing: its subgrade
modulus the slab's felt one, its dashpot the slab's own material's.

    GROUNDS["compacted_soil"].surface()   # SurfaceParams(stiffness_n_m=2e6, damping ...)
"""

from __future__ import annotations

import dataclasses
import math

from hydromj.arm_params import SurfaceParams
from hydromj.params import param, validate


@dataclasses.dataclass(frozen=True)
class Ground:
    """A soil or slab under a tool's edge (SI); :meth:`surface` is the contact it gives."""

    subgrade_modulus_n_m3: float = param(
        8e7, "N/m^3", 1e5, 1e11, "k_s: compacted soil; Bowles table 9-1 (dense sand 64-128 MN/m³)"
    )
    density_kg_m3: float = param(1900.0, "kg/m^3", 100.0, 1e4, "ρ: compacted soil")
    shear_wave_speed_m_s: float = param(
        200.0, "m/s", 10.0, 5000.0, "V_s: compacted soil (dense sand 200-400 m/s)"
    )
    poisson_ratio: float = param(0.3, "1", 0.0, 0.49, "ν: sand")
    bearing_area_m2: float = param(
        0.025, "m^2", 1e-5, 10.0, "A: 0.5 m of a bucket's edge, 5 cm deep in the ground"
    )

    def __post_init__(self) -> None:
        validate(self)

    def analog_wave_speed_m_s(self) -> float:
        """Lysmer's analog wave speed ``V_La = 3.4 V_s / (π (1 − ν))`` [m/s]."""
        return 3.4 * self.shear_wave_speed_m_s / (math.pi * (1.0 - self.poisson_ratio))

    def stiffness_n_m(self) -> float:
        """``K = k_s A`` [N/m]."""
        return self.subgrade_modulus_n_m3 * self.bearing_area_m2

    def damping_n_s_m(self) -> float:
        """``B = ρ V_La A`` [N·s/m]."""
        return self.density_kg_m3 * self.analog_wave_speed_m_s() * self.bearing_area_m2

    def surface(self) -> SurfaceParams:
        """The contact's ``K pen + B pen_rate`` this ground gives the tool."""
        return SurfaceParams(stiffness_n_m=self.stiffness_n_m(), damping_n_s_m=self.damping_n_s_m())

    def describe(self) -> str:
        return (
            f"k_s {self.subgrade_modulus_n_m3:.3g} N/m³, ρ {self.density_kg_m3:.4g} kg/m³, "
            f"V_s {self.shear_wave_speed_m_s:.4g} m/s, ν {self.poisson_ratio:.3g} over "
            f"{self.bearing_area_m2:.3g} m²: K {self.stiffness_n_m():.3g} N/m, "
            f"B {self.damping_n_s_m():.3g} N·s/m"
        )


GROUNDS: dict[str, Ground] = {
    "loose_soil": Ground(
        subgrade_modulus_n_m3=1e7, density_kg_m3=1600.0, shear_wave_speed_m_s=100.0
    ),
    "compacted_soil": Ground(),
    "concrete_slab": Ground(
        subgrade_modulus_n_m3=4e9,
        density_kg_m3=2400.0,
        shear_wave_speed_m_s=2500.0,
        poisson_ratio=0.2,
    ),
}
"""The grounds the boom's scenes name (``hydromj:ground``): loose soil (loose sand, Bowles's
4.8-16 MN/m³, V_s about 100 m/s), compacted soil (the defaults) and a concrete slab on its
bed (its felt modulus 4 GN/m³, concrete's 2400 kg/m³ and V_s about 2500 m/s), each under
the defaults' 0.025 m² of edge."""
