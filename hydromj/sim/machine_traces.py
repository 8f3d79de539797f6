"""The one vocabulary of a run's traces: what a run writes and its report, metrics and viewer
read, for the elbow, a circuit and an arm alike.

- per actuator ``NAME`` (its MJCF name): ``position/NAME/...``, ``velocity/``, ``pressure/``,
  ``valve/``, ``force/``, ``flow/``;
- per joint ``JOINT`` a controller drives (its MJCF joint's name): ``joint/JOINT/actual_rad``,
  ``desired_rad``, ``impedance_rad``, their rates ``joint_rate/JOINT/..._rad_s``,
  ``load_pressure/JOINT/...``, ``current/JOINT/...``, ``torque/JOINT/environment_nm``
  (:data:`JOINT_SIGNALS`); the elbow's rotor and jet pipe, ``rotor/NAME/angle_rad``,
  ``valve/NAME/tip_m``; an environment's own signals under ``environment/``;
- the supply's under ``supply/``, the energies under ``energy/``, MuJoCo's sensors under
  ``sensor/``, MuJoCo's ``qpos_k``.

A run's other names for its traces (the elbow's flat ``theta_rad``, ...; a joint's angle for
its ``qpos_k``) are its metadata's ``trace_aliases``, which :class:`~hydromj.sim.recorder.Result`
reads by (:func:`elbow_names`, :func:`joint_aliases`)."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco

from hydromj.errors import ParameterError
from hydromj.hydraulics.circuit import POWER_NAMES

_SUFFIX = {"cylinder": ("m", "rod_n"), "vane": ("rad", "shaft_nm")}
"""Each actuator kind's position unit and force trace: a cylinder's extension [m] and rod
force [N], a vane's angle along its travel [rad] and shaft torque [N·m]."""


def position_trace(name: str, kind: str, which: str = "actual") -> str:
    """The trace of an actuator's position (``which``: actual or reference)."""
    return f"position/{name}/{which}_{_SUFFIX[kind][0]}"


def force_trace(name: str, kind: str) -> str:
    """The trace of an actuator's force (a cylinder's) or torque (a vane's)."""
    return f"force/{name}/{_SUFFIX[kind][1]}"


def trace_names(model: mujoco.MjModel, actuators: Sequence[tuple[str, str]]) -> list[str]:
    """The traces of a run, their entity paths in the recording: per actuator (its name and
    kind) under ``position/``, ``velocity/``, ``pressure/``, ``valve/``, ``force/``,
    ``flow/``; the supply under ``supply/``, the energies under ``energy/``, each of the
    model's MuJoCo sensors under ``sensor/`` (one trace per component, in its own units: a
    force sensor's [N]); MuJoCo's ``qpos_k`` for the 3D view."""
    names = ["time_s"] + [f"qpos_{k}" for k in range(model.nq)]
    for c, kind in actuators:
        unit = _SUFFIX[kind][0]
        names += [
            position_trace(c, kind),
            position_trace(c, kind, "reference"),
            f"velocity/{c}/actual_{unit}_s",
            f"velocity/{c}/reference_{unit}_s",
            f"pressure/{c}/cap_pa",
            f"pressure/{c}/rod_pa",
            f"valve/{c}/current_a",
            f"valve/{c}/spool",
            force_trace(c, kind),
            f"flow/{c}/cap_in_m3_s",
            f"flow/{c}/rod_in_m3_s",
        ]
    names += [
        "supply/pressure_pa",
        "supply/pump_flow_m3_s",
        "supply/relief_flow_m3_s",
        "supply/drawn_flow_m3_s",
    ]
    names += [f"energy/{n.removesuffix('_w')}_j" for n in POWER_NAMES]
    names += sensor_traces(model)
    return names


JOINT_SIGNALS: dict[str, str] = {
    "theta_rad": "joint/{}/actual_rad",
    "theta_des_rad": "joint/{}/desired_rad",
    "theta_imp_rad": "joint/{}/impedance_rad",
    "omega_rad_s": "joint_rate/{}/actual_rad_s",
    "omega_des_rad_s": "joint_rate/{}/desired_rad_s",
    "omega_imp_rad_s": "joint_rate/{}/impedance_rad_s",
    "load_pressure_pa": "load_pressure/{}/actual_pa",
    "load_pressure_ref_pa": "load_pressure/{}/reference_pa",
    "current_ff_a": "current/{}/feedforward_a",
    "current_fb_a": "current/{}/feedback_a",
    "current_unsaturated_a": "current/{}/unsaturated_a",
    "current_a": "current/{}/applied_a",
    "contact_torque_nm": "torque/{}/environment_nm",
}
"""A joint controller's signals (the elbow's flat names, the tick's ``SIGNAL_NAMES``) in the one
vocabulary, ``{}`` the joint's name: θ, θ_d, θ_I [rad]; θ̇, θ̇_d, θ̇_I [rad/s]; P_L, P_LI [Pa];
i_ff, i_fb, their sum before saturation, the applied current [A]; τ_e, the environment's
torque on the joint [N·m]."""

ELBOW_ACTUATOR_SIGNALS: dict[str, str] = {
    "p1_pa": "pressure/{}/cap_pa",
    "p2_pa": "pressure/{}/rod_pa",
    "valve_tip_m": "valve/{}/tip_m",
    "vane_angle_rad": "rotor/{}/angle_rad",
    "vane_speed_rad_s": "rotor/{}/speed_rad_s",
}
"""The elbow's flat names that are its actuator's traces, ``{}`` the actuator's name: chamber 1
(the cap's side: ``P_L = P1 - P2``) and chamber 2 [Pa], the jet pipe's tip [m], the vane
rotor's angle [rad] and speed [rad/s] (the hinge's coordinates: the rotor turns the link
through the shaft)."""

ENVIRONMENT_PREFIX = "environment_"
"""An environment's own signals (``environment_angle_rad``) go under ``environment/``."""


def environment_trace(signal: str) -> str:
    """The trace of an environment's own signal: ``environment_angle_rad`` →
    ``environment/angle_rad``."""
    return "environment/" + signal.removeprefix(ENVIRONMENT_PREFIX)


def joint_signal_trace(signal: str, joint: str) -> str:
    """The trace of a joint controller's ``signal`` (a key of :data:`JOINT_SIGNALS`)."""
    return JOINT_SIGNALS[signal].format(joint)


def one_name(flat: str, joint: str, actuator: str) -> str:
    """A flat trace name of the elbow's loop (:data:`~hydromj.sim.loop.PLANT_TRACES`, its
    controllers' and environments' signals) in the one vocabulary, ``joint`` the hinge's
    and ``actuator`` the actuator's MJCF name: ``theta_rad`` → ``joint/elbow/actual_rad``,
    ``p1_pa`` → ``pressure/valve/cap_pa``, ``environment_broken`` → ``environment/broken``.
    ``time_s``, ``qpos_k`` and a user controller's own signals keep theirs."""
    if flat in JOINT_SIGNALS:
        return JOINT_SIGNALS[flat].format(joint)
    if flat in ELBOW_ACTUATOR_SIGNALS:
        return ELBOW_ACTUATOR_SIGNALS[flat].format(actuator)
    if flat.startswith(ENVIRONMENT_PREFIX):
        return environment_trace(flat)
    return flat


def elbow_names(
    flat: Sequence[str], joint: str, actuator: str
) -> tuple[tuple[str, ...], dict[str, str]]:
    """The one vocabulary's names of the elbow loop's ``flat`` traces (:func:`one_name`), and
    the aliases they are also read by, each to its name: the flat name itself, and the
    valve's current (``valve/ACTUATOR/current_a``) for the current the controller applied."""
    names = tuple(one_name(f, joint, actuator) for f in flat)
    seen: dict[str, str] = {}
    for f, n in zip(flat, names, strict=True):
        if n in seen:  # a controller's signal named as the plant's trace: one would be lost
            raise ParameterError(
                f"trace {n!r} twice (from {seen[n]!r} and {f!r}): a controller's or an "
                "environment's signal has the name of another trace of the run; rename it"
            )
        seen[n] = f
    aliases = {f: n for f, n in zip(flat, names, strict=True) if f != n}
    if "current_a" in aliases:
        aliases[f"valve/{actuator}/current_a"] = aliases["current_a"]
    return names, aliases


def flat_names(aliases: dict[str, str]) -> dict[str, str]:
    """Each trace's flat name among ``aliases`` (a run's ``trace_aliases``), by the name it is
    kept by: what the paper's labels and digests know a trace by."""
    return {kept: alias for alias, kept in aliases.items() if "/" not in alias}


def joint_aliases(model: mujoco.MjModel) -> dict[str, str]:
    """``joint/JOINT/actual_rad`` (a hinge's) or ``actual_m`` (a slide's) → ``qpos_k`` for
    every named one-coordinate joint of ``model``."""
    units = {mujoco.mjtJoint.mjJNT_HINGE: "rad", mujoco.mjtJoint.mjJNT_SLIDE: "m"}
    aliases = {}
    for j in range(model.njnt):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        unit = units.get(mujoco.mjtJoint(int(model.jnt_type[j])))
        if name and unit:
            aliases[f"joint/{name}/actual_{unit}"] = f"qpos_{int(model.jnt_qposadr[j])}"
    return aliases


def joint_name(model: mujoco.MjModel, qpos_adr: int) -> str:
    """The name of the joint whose coordinate is ``qpos[qpos_adr]`` (``qpos_k`` unnamed)."""
    for j in range(model.njnt):
        if int(model.jnt_qposadr[j]) == qpos_adr:
            return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"qpos_{qpos_adr}"
    raise ValueError(f"no joint of the model has qpos[{qpos_adr}]")


def sensor_traces(model: mujoco.MjModel) -> list[str]:
    """``sensor/NAME/k`` for every component ``k`` of every MuJoCo sensor, in ``sensordata``
    order (an unnamed sensor by its index)."""
    names = []
    for i in range(model.nsensor):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SENSOR, i) or f"sensor{i}"
        names += [f"sensor/{name}/{k}" for k in range(int(model.sensor_dim[i]))]
    return names
