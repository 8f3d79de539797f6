"""Where each trace goes in a Rerun recording: entity paths that mirror the physics, and the
series label (with its unit) shown in the viewer."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from hydromj.display import label, scale


class Series(NamedTuple):
    """One trace's entity path (below the run's prefix), its label with the unit it is
    plotted in, and the factor from the trace's SI unit to that one (the units every output
    shows, :mod:`hydromj.display`: pressures in bar, flows in L/min, energies in kJ; the
    traces and the ``.npz`` keep SI)."""

    entity: str
    label: str
    scale: float = 1.0


BAR = scale("pressure")
"""Pa to bar, for the plots."""
SUFFIXES = {"_pa": "pressure", "_m3_s": "flow", "_j": "energy"}
"""A traced name's SI suffix and the quantity whose display unit its plot takes."""


LABELS: dict[str, tuple[str, float]] = {
    "theta_rad": ("θ actual [rad]", 1.0),
    "theta_imp_rad": ("θ_I impedance [rad]", 1.0),
    "theta_des_rad": ("θ_d desired [rad]", 1.0),
    "omega_rad_s": ("θ̇ actual [rad/s]", 1.0),
    "omega_imp_rad_s": ("θ̇_I impedance [rad/s]", 1.0),
    "omega_des_rad_s": ("θ̇_d desired [rad/s]", 1.0),
    "current_a": ("i applied [A]", 1.0),
    "current_ff_a": ("i_ff feed-forward [A]", 1.0),
    "current_fb_a": ("i_fb feedback [A]", 1.0),
    "current_unsaturated_a": ("i before saturation [A]", 1.0),
    "valve_tip_m": ("jet-pipe tip x_v [m]", 1.0),
    "p1_pa": (f"P1 chamber 1 {label('pressure')}", BAR),
    "p2_pa": (f"P2 chamber 2 {label('pressure')}", BAR),
    "load_pressure_pa": (f"P_L = P1 − P2 {label('pressure')}", BAR),
    "load_pressure_ref_pa": (f"P_LI reference {label('pressure')}", BAR),
    "vane_angle_rad": ("vane angle [rad]", 1.0),
    "vane_speed_rad_s": ("vane speed [rad/s]", 1.0),
    "contact_torque_nm": ("τ_e on the link [N·m]", 1.0),
    "environment_angle_rad": ("the environment's face θ [rad]", 1.0),
    "environment_broken": ("the environment gave way [0/1]", 1.0),
}
"""The paper's label and plotting scale of each trace the elbow's loop writes, by its flat
name (the recording names it in the one vocabulary: :mod:`hydromj.sim.machine_traces`)."""

TRACKING_LABEL = "θ − reference [rad]"
"""Derived series, one per controlled joint: θ − θ_I under an impedance controller, θ − θ_d
under a servo (:func:`tracking_pairs`)."""

QPOS_PREFIX = "qpos_"
"""Traces of MuJoCo's generalised coordinates: they drive the 3D view, not a plot."""


def series_for(name: str, flat: str | None = None) -> Series:
    """The entity, label and plotting scale of a trace ``name`` (its flat name ``flat``, if it
    has one: the paper's label); a name that is a path (``pressure/boom/cap_pa``) is its own
    entity, labelled by what follows its group (a pressure in bar, a flow in L/min, an energy
    in kJ)."""
    if flat in LABELS:
        text, factor = LABELS[flat]
        return Series(name, text, factor)
    if "/" in name:
        text = name.split("/", 1)[1].replace("/", " ")
        for suffix, quantity in SUFFIXES.items():
            if name.endswith(suffix):
                return Series(
                    name, f"{text.removesuffix(suffix)} {label(quantity)}", scale(quantity)
                )
        return Series(name, text)
    return Series(f"controller/{name}", name)


def tracking_pairs(names: Sequence[str]) -> dict[str, tuple[str, str]]:
    """``tracking/JOINT/error_rad`` → (θ, its reference) for every joint among ``names`` with
    an actual angle and an impedance (else a desired) one: ``joint/JOINT/actual_rad`` less
    ``joint/JOINT/impedance_rad`` (or ``desired_rad``)."""
    present = set(names)
    pairs = {}
    for name in names:
        if not (name.startswith("joint/") and name.endswith("/actual_rad")):
            continue
        joint = name.removeprefix("joint/").removesuffix("/actual_rad")
        for which in ("impedance", "desired"):
            if f"joint/{joint}/{which}_rad" in present:
                pairs[f"tracking/{joint}/error_rad"] = (name, f"joint/{joint}/{which}_rad")
                break
    return pairs


def join(prefix: str, path: str) -> str:
    """``prefix/path`` without a stray slash when the prefix is empty."""
    return f"{prefix.strip('/')}/{path}" if prefix.strip("/") else path
