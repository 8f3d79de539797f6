"""Unit conversions: the one place where the paper's imperial values become SI.

The paper (Bilodeau & Papadopoulos, SARCOS elbow) reports torques in lb-in, stiffness in
lb-in/rad and pressures in psi. Factors are exact by definition of the units
(NIST SP 811: 1 lbf = 4.4482216152605 N, 1 in = 0.0254 m, 1 psi = 1 lbf/in^2).
Industrial datasheets (valves, pumps, relief valves) give bar and L/min: converted here too.
"""

from __future__ import annotations

LBF_N = 4.4482216152605
"""One pound-force in [N]."""
INCH_M = 0.0254
"""One inch in [m]."""
LB_IN_NM = LBF_N * INCH_M
"""One lb-in in [N·m] (0.112985 N·m)."""
PSI_PA = LBF_N / INCH_M**2
"""One psi in [Pa] (6894.76 Pa)."""


def lb_in_to_nm(value_lb_in: float) -> float:
    """Torque (or torque per rad, per rad/s, ...) from lb-in to N·m."""
    return value_lb_in * LB_IN_NM


def psi_to_pa(value_psi: float) -> float:
    """Pressure from psi to [Pa]."""
    return value_psi * PSI_PA


def per_psi_to_per_pa(value_per_psi: float) -> float:
    """A gain per psi (e.g. A/psi) to the same gain per [Pa]."""
    return value_per_psi / PSI_PA


BAR_PA = 1e5
"""One bar in [Pa] (datasheets of industrial valves, pumps and relief valves)."""
LITRE_PER_MIN_M3_S = 1e-3 / 60.0
"""One L/min in [m^3/s] (datasheets' rated flows)."""


def bar_to_pa(value_bar: float) -> float:
    """Pressure from bar to [Pa]."""
    return value_bar * BAR_PA


def lpm_to_m3_s(value_l_min: float) -> float:
    """Flow from L/min to [m^3/s]."""
    return value_l_min * LITRE_PER_MIN_M3_S
