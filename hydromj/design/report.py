"""What ``hydromj design`` says: eq. 18 and the full-loop rule over a K_e range, as one
report that prints as text or JSON (scripts and studies read the JSON)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from hydromj.control.design import (
    ContactDesign,
    contact_damping_ratio,
    design_contact,
    eq18_margin,
    predicted_contact,
)
from hydromj.control.impedance_filter import ImpedanceParams
from hydromj.design.full_loop import DAMPING_FLOOR, Contact, LoopVerdict
from hydromj.design.judge import RANGE_POINTS, FullLoopDesign, full_loop_design, range_wording
from hydromj.sim.scene import start_angle
from hydromj.units import LB_IN_NM

if TYPE_CHECKING:  # the spec imports the simulation: no import at run time
    from hydromj.spec import RunSpec


SHARED_VERDICT_KEYS = ("state", "stable", "spectral_radius", "frequency_hz", "damping_ratio")
"""The verdict's entries every machine's ``hydromj design --json`` gives under
``full_loop``."""


@dataclasses.dataclass(frozen=True)
class DesignReport:
    """Eq. 18 and the full-loop rule on one impedance over ``[k_lo, k_hi]`` [N·m/rad]."""

    impedance: ImpedanceParams
    k_lo: float
    k_hi: float
    where: str  # where the K_e comes from ("given", "scene torsional_wall, its wall")
    contact: Contact  # the low end's contact: its angle [rad] and damping [N·m·s/rad]
    control_rate_hz: float
    eq18: ContactDesign
    eq18_points: tuple[tuple[float, bool], ...]  # (K_e, eq. 18 holds)
    full: FullLoopDesign
    impact: dict[str, float]  # eq. 19 with perfect tracking into the low end's wall
    lb_in: bool = False  # the impedance was given in the paper's units (shown so too)

    @property
    def passes(self) -> bool:
        """Both rules hold over the whole range: eq. 18, and a full loop whose contact comes
        to rest (smooth, or quiet: held still by the play and the friction)."""
        return self.eq18.non_oscillatory and self.full.settles

    def lines(self) -> list[str]:
        """The text of ``hydromj design``."""
        p, full, w = self.impedance, self.full, self.full.worst
        unit = " (lb-in units converted)" if self.lb_in else ""
        eq18 = [(k, "non-oscillatory" if ok else "OSCILLATORY") for k, ok in self.eq18_points]
        hold = (
            f"{full.plant}, {self.control_rate_hz:g} Hz hold, "
            f"B_e {self.contact.damping_nm_s_rad:g} N·m·s/rad"
        )
        if w.infeasible:
            detail = f"infeasible: {w.infeasible}"
        else:
            detail = (
                f"least damped mode {w.frequency_hz:.1f} Hz, damping ratio "
                f"{w.damping_ratio:.3f} (smooth: >= {DAMPING_FLOOR:g}), spectral radius "
                f"{w.spectral_radius:.4f}"
            )
            if not math.isnan(w.rotor_frequency_hz):
                detail += (
                    f"; the rotor's own mode {w.rotor_frequency_hz:.0f} Hz as the tick sees it, "
                    f"damping ratio {w.rotor_damping_ratio:.3f} (its own: left out of the floor)"
                )
        low, high = full.damping_range_nm_s_rad
        minimum = self.eq18.min_damping_nm_s_rad
        edges = "" if full.edge_plant == full.plant else f"; plant {full.edge_plant}"
        gains = "" if full.gain_plant == full.plant else f" (plant {full.gain_plant})"
        settles = (
            f"settles to 2 % in {w.settling_time_s:.3g} s (its slowest pole)"
            if math.isfinite(w.settling_time_s)
            else "does not settle (a pole outside the unit circle)"
            if not math.isnan(w.settling_time_s)
            else "is not judged"
        )
        return [
            f"impedance  M_d {p.inertia_kg_m2:.6g} kg·m^2, B_d {p.damping_nm_s_rad:.6g} "
            f"N·m·s/rad, K_d {p.stiffness_nm_rad:.6g} N·m/rad, B_f {p.torque_rate_gain_s:g} "
            f"s, K_f {p.torque_gain:g}{unit}",
            f"contact    K_e in [{self.k_lo:.6g}, {self.k_hi:.6g}] N·m/rad ({self.where}): "
            f"damping ratio {contact_damping_ratio(p, self.k_lo):.3f} .. "
            f"{contact_damping_ratio(p, self.k_hi):.3f}",
            f"verdict    eq. 18: {range_wording(eq18)}; worst at K_e = "
            f"{self.eq18.worst_stiffness_nm_rad:.6g} N·m/rad (damping ratio "
            f"{self.eq18.worst_damping_ratio:.3f})",
            f"minimum    B_d >= {minimum:.6g} N·m·s/rad"
            + (f" = {minimum / LB_IN_NM:.6g} lb-in·s/rad" if self.lb_in else ""),
            f"full loop  {range_wording([(k, v.state) for k, v in full.judged])} ({hold}); "
            f"worst at K_e = {full.worst_stiffness_nm_rad:.6g} N·m/rad: {detail}",
            f"kicked     {kick_wording(w, full.worst_stiffness_nm_rad)}",
            f"K_e range  the linear loop smooth up to {_upto(full.smooth_up_to_nm_rad)} N·m/rad, "
            "stable up to "
            f"{_upto(full.stable_up_to_nm_rad)} N·m/rad (at θ_e = {self.contact.angle_rad:g} "
            f"rad{edges})",
            f"to be smooth at K_e = {self.k_hi:.6g} (linear loop): K_f <= "
            f"{_upto(full.largest_torque_gain)}; "
            "B_d in "
            + ("none" if math.isnan(low) else f"[{low:.4g}, {_upto(high)}] N·m·s/rad")
            + gains,
            f"impact     peak {self.impact['peak_torque_nm']:.4g} N·m at "
            f"{self.impact['peak_time_s']:.3g} s, settling to {self.impact['final_torque_nm']:.4g} "
            f"N·m (eq. 19 followed exactly into K_e = {self.k_lo:.6g}); the loop {settles}",
        ]

    def to_dict(self) -> dict[str, Any]:
        """Every verdict and number, JSON-ready (NaN and infinities as null and strings)."""
        full = self.full
        worst = verdict_dict(full.worst)
        return _plain(
            {
                "passes": self.passes,
                "impedance": dataclasses.asdict(self.impedance),
                "contact": {
                    "stiffness_nm_rad": [self.k_lo, self.k_hi],
                    "from": self.where,
                    "angle_rad": self.contact.angle_rad,
                    "damping_nm_s_rad": self.contact.damping_nm_s_rad,
                },
                "control_rate_hz": self.control_rate_hz,
                "eq18": {
                    "holds": self.eq18.non_oscillatory,
                    "min_damping_nm_s_rad": self.eq18.min_damping_nm_s_rad,
                    "worst_stiffness_nm_rad": self.eq18.worst_stiffness_nm_rad,
                    "worst_damping_ratio": self.eq18.worst_damping_ratio,
                    "points": [{"stiffness_nm_rad": k, "holds": ok} for k, ok in self.eq18_points],
                },
                "impact": self.impact,
                "full_loop": {
                    # The worst point's verdict at the top, where every machine's report has
                    # its verdict (hydromj design --json of a circuit or an arm).
                    **{key: worst[key] for key in SHARED_VERDICT_KEYS},
                    "plant": full.plant,
                    "edge_plant": full.edge_plant,
                    "gain_plant": full.gain_plant,
                    "smooth": full.smooth,
                    "settles": full.settles,
                    "worst_stiffness_nm_rad": full.worst_stiffness_nm_rad,
                    "worst": worst,
                    "points": [{"stiffness_nm_rad": k, **verdict_dict(v)} for k, v in full.judged],
                    "smooth_up_to_nm_rad": full.smooth_up_to_nm_rad,
                    "stable_up_to_nm_rad": full.stable_up_to_nm_rad,
                    "largest_torque_gain": full.largest_torque_gain,
                    "damping_range_nm_s_rad": list(full.damping_range_nm_s_rad),
                    "damping_floor": DAMPING_FLOOR,
                },
            }
        )


def kick_wording(v: LoopVerdict, stiffness_nm_rad: float) -> str:
    """What the kicked settled contact did, in words."""
    if v.infeasible:
        return "not kicked: the point cannot be held at rest"
    if not v.kicked:
        return "not kicked: no scene holds this contact (the hand-built plant is linear only)"
    where = (
        f"the settled contact at K_e = {stiffness_nm_rad:.6g} N·m/rad, kicked up to "
        f"{v.kicked_rad_s:.3g} rad/s in the scene (play, friction, current limit in place)"
    )
    if v.kick_error:
        return f"{where}: {v.kick_error}"
    if v.settles:
        share = v.ripple_nm / abs(v.contact_torque_nm)
        ripple = "under 0.01 %" if share < 1e-4 else f"{100 * share:.2g} %"
        held = "" if v.smooth else f", though its linear loop is {v.linear_state}"
        if not math.isnan(v.friction_margin):
            held += (
                f"; it needs {100 * v.friction_margin:.3g} % of the joints' Coulomb friction "
                "to hold still (a machine with less rings)"
            )
        return f"{where}: holds still (ripple {ripple} of its torque){held}"
    return (
        f"{where}: rings after a kick of {v.rings_from_rad_s:.3g} rad/s, ±{v.ripple_nm:.3g} N·m "
        f"at {v.ripple_frequency_hz:.4g} Hz, valve current ±{v.ripple_current_a:.3g} A"
    )


def verdict_dict(v: LoopVerdict) -> dict[str, Any]:
    """One verdict of the full-loop rule as plain data."""
    return {"state": v.state, "settles": v.settles, **dataclasses.asdict(v)}


def _upto(value: float) -> str:
    if math.isnan(value):
        return "none"
    return "beyond the search" if math.isinf(value) else f"{value:.4g}"


def _plain(value: Any) -> Any:
    """JSON-ready: NaN as None, ±inf as "inf"/"-inf", numpy scalars as Python ones."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        if math.isnan(value):
            return None
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
    return value


def design_report(
    spec: RunSpec,
    k_lo: float,
    k_hi: float,
    contact: Contact,
    where: str,
    progress: Callable[[str], None] | None = None,
    lb_in: bool = False,
) -> DesignReport:
    """Judge ``spec``'s impedance over K_e in ``[k_lo, k_hi]`` by eq. 18 and the full loop
    (``contact``: the angle and damping of the contact, its stiffness the low end)."""
    params = spec.impedance
    grid = [k_lo] if k_hi <= k_lo else [float(k) for k in np.geomspace(k_lo, k_hi, RANGE_POINTS)]
    return DesignReport(
        impedance=params,
        k_lo=k_lo,
        k_hi=k_hi,
        where=where,
        contact=contact,
        control_rate_hz=spec.run.control_rate_hz,
        eq18=design_contact(params, k_lo, k_hi),
        eq18_points=tuple((k, eq18_margin(params, k) >= 0) for k in grid),
        full=full_loop_design(spec, contact, k_hi, progress),
        impact=predicted_contact(
            params,
            k_lo,
            contact.angle_rad,
            spec.trajectory,
            spec.desired_torque,
            spec.run.duration_s,
            start_angle(spec.load_scene()),
        ),
        lb_in=lb_in,
    )
