"""hydromj: hydraulic actuators and model-based impedance control in MuJoCo.

The user's nouns are here (imported on first use, so ``import hydromj`` stays light)::

    import hydromj

    spec = hydromj.RunSpec(scene="torsional_wall").with_changes({"impedance.torque_gain": 20})
    with spec.build() as sim:
        result = sim.run()

    boom = hydromj.describe("boom_ground")  # any scene's description: a circuit's here
    results = hydromj.run_batch([spec, boom])
"""

from __future__ import annotations

import importlib
import os
import sys
from typing import TYPE_CHECKING, Any

if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
    # MuJoCo reads its GL backend once, at its first import: without a display, offscreen
    # rendering (a run's video) needs EGL unless the user asked for another backend.
    os.environ.setdefault("MUJOCO_GL", "egl")

from hydromj.versions import __version__

_EXPORTS = {
    "RunSpec": "hydromj.spec",
    "MachineSpec": "hydromj.machine_spec",
    "ArmSpec": "hydromj.arm_spec",
    "describe": "hydromj.descriptions",
    "run_batch": "hydromj.batch",
    "load_scene": "hydromj.sim",
    "Simulation": "hydromj.sim",
    "Result": "hydromj.sim",
    "RunConfig": "hydromj.sim",
    "ImpedanceController": "hydromj.control",
    "ImpedanceParams": "hydromj.control",
    "FeedbackGains": "hydromj.control",
    "PDServo": "hydromj.control",
    "PDGains": "hydromj.control",
    "ReducedModel": "hydromj.control",
    "design_contact": "hydromj.control",
    "nominal_reduced_model": "hydromj.sim.mechanics",
    "HydraulicParams": "hydromj.params",
    "RerunRecording": "hydromj.logging",
    "RerunSink": "hydromj.logging",
    "NpzSink": "hydromj.logging",
    "read_traces": "hydromj.logging",
    "HydromjError": "hydromj.errors",
}

__all__ = [
    "ArmSpec",
    "FeedbackGains",
    "HydraulicParams",
    "HydromjError",
    "ImpedanceController",
    "ImpedanceParams",
    "MachineSpec",
    "NpzSink",
    "PDGains",
    "PDServo",
    "ReducedModel",
    "RerunRecording",
    "RerunSink",
    "Result",
    "RunConfig",
    "RunSpec",
    "Simulation",
    "__version__",
    "describe",
    "design_contact",
    "load_scene",
    "nominal_reduced_model",
    "read_traces",
    "run_batch",
]

if TYPE_CHECKING:  # for type checkers and editors; at run time __getattr__ imports lazily
    from hydromj.arm_spec import ArmSpec
    from hydromj.batch import run_batch
    from hydromj.control import (
        FeedbackGains,
        ImpedanceController,
        ImpedanceParams,
        PDGains,
        PDServo,
        ReducedModel,
        design_contact,
    )
    from hydromj.descriptions import describe
    from hydromj.errors import HydromjError
    from hydromj.logging import NpzSink, RerunRecording, RerunSink, read_traces
    from hydromj.machine_spec import MachineSpec
    from hydromj.params import HydraulicParams
    from hydromj.sim import Result, RunConfig, Simulation, load_scene
    from hydromj.sim.mechanics import nominal_reduced_model
    from hydromj.spec import RunSpec


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'hydromj' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
