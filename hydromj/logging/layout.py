"""Where each trace goes in a Rerun recording: entity paths that mirror the physics, and the
series label (with its unit) shown in the viewer."""

from __future__ import annotations

from typing import NamedTuple


class Series(NamedTuple):
    """One trace's entity path (below the run's prefix), its label with the unit it is
    plotted in, and the factor from the trace's SI unit to that one (pressures are plotted
    in MPa: the traces and the ``.npz`` keep Pa)."""

    entity: str
    label: str
    scale: float = 1.0


MPA = 1e-6
"""Pa to MPa, for the plots."""


SERIES: dict[str, Series] = {
    "theta_rad": Series("joint/angle/actual", "θ actual [rad]"),
    "theta_imp_rad": Series("joint/angle/impedance", "θ_I impedance [rad]"),
    "theta_des_rad": Series("joint/angle/desired", "θ_d desired [rad]"),
    "omega_rad_s": Series("joint/velocity/actual", "θ̇ actual [rad/s]"),
    "omega_imp_rad_s": Series("joint/velocity/impedance", "θ̇_I impedance [rad/s]"),
    "omega_des_rad_s": Series("joint/velocity/desired", "θ̇_d desired [rad/s]"),
    "current_a": Series("valve/current/total", "i applied [A]"),
    "current_ff_a": Series("valve/current/feedforward", "i_ff feed-forward [A]"),
    "current_fb_a": Series("valve/current/feedback", "i_fb feedback [A]"),
    "current_unsaturated_a": Series("valve/current/unsaturated", "i before saturation [A]"),
    "valve_tip_m": Series("valve/tip_position", "jet-pipe tip x_v [m]"),
    "p1_pa": Series("actuator/pressure/p1", "P1 chamber 1 [MPa]", MPA),
    "p2_pa": Series("actuator/pressure/p2", "P2 chamber 2 [MPa]", MPA),
    "load_pressure_pa": Series("actuator/pressure/load", "P_L = P1 − P2 [MPa]", MPA),
    "load_pressure_ref_pa": Series("actuator/pressure/load_ref", "P_LI reference [MPa]", MPA),
    "vane_angle_rad": Series("actuator/vane/angle", "vane angle [rad]"),
    "vane_speed_rad_s": Series("actuator/vane/speed", "vane speed [rad/s]"),
    "contact_torque_nm": Series("environment/contact_torque", "τ_e on the link [N·m]"),
    "environment_angle_rad": Series("environment/angle", "the environment's face θ [rad]"),
    "environment_broken": Series("environment/broken", "the environment gave way [0/1]"),
}
"""The known traces. Others (a user controller's signals) go to ``controller/<name>``."""

TRACKING_ERROR = Series("joint/tracking_error", "θ − reference [rad]")
"""Derived series: θ − θ_I for the impedance controller, θ − θ_d otherwise."""

QPOS_PREFIX = "qpos_"
"""Traces of MuJoCo's generalised coordinates: they drive the 3D view, not a plot."""


def series_for(name: str) -> Series:
    """The entity, label and plotting scale of a trace name; a name that is a path (a
    circuit's: ``pressure/boom/cap_pa``) is its own entity, labelled by what follows its
    group (a pressure in MPa)."""
    if name in SERIES:
        return SERIES[name]
    if "/" in name:
        label = name.split("/", 1)[1].replace("/", " ")
        if name.endswith("_pa"):  # a circuit's pressure: plotted in MPa
            return Series(name, f"{label.removesuffix('_pa')} [MPa]", MPA)
        return Series(name, label)
    return Series(f"controller/{name}", name)


def join(prefix: str, path: str) -> str:
    """``prefix/path`` without a stray slash when the prefix is empty."""
    return f"{prefix.strip('/')}/{path}" if prefix.strip("/") else path
