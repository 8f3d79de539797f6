"""Simulation: scenes, the MuJoCo actuator bridge, the fixed-rate loop and its results."""

from hydromj.bridge import HUB, ActuatorSpec, CallbackHub, HydraulicActuator
from hydromj.sim.recorder import Recorder, Result, Sink
from hydromj.sim.scene import (
    DEFAULT_SCENE,
    Scene,
    SceneInfo,
    builtin_scenes,
    load_scene,
)
from hydromj.sim.simulation import PLANT_TRACES, RunConfig, Simulation

__all__ = [
    "DEFAULT_SCENE",
    "HUB",
    "PLANT_TRACES",
    "ActuatorSpec",
    "CallbackHub",
    "HydraulicActuator",
    "Recorder",
    "Result",
    "RunConfig",
    "Scene",
    "SceneInfo",
    "Simulation",
    "Sink",
    "builtin_scenes",
    "load_scene",
]
