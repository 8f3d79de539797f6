"""The names of a machine run's traces (``position/NAME/...``, ``force/NAME/...``, the supply's,
the energies, MuJoCo's sensors): what a run writes and its report, metrics and viewer read."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco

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


def sensor_traces(model: mujoco.MjModel) -> list[str]:
    """``sensor/NAME/k`` for every component ``k`` of every MuJoCo sensor, in ``sensordata``
    order (an unnamed sensor by its index)."""
    names = []
    for i in range(model.nsensor):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SENSOR, i) or f"sensor{i}"
        names += [f"sensor/{name}/{k}" for k in range(int(model.sensor_dim[i]))]
    return names
