"""Simulation: scenes, the MuJoCo actuator bridge, the fixed-rate loop and its results."""

from hydromj.bridge import HUB, ActuatorSpec, CallbackHub, HydraulicActuator
from hydromj.model.catalog import SceneInfo, builtin_scenes
from hydromj.sim.loop import PLANT_TRACES, Plant, run_loop
from hydromj.sim.mujoco_plant import MujocoPlant
from hydromj.sim.recorder import Recorder, Result, Sink
from hydromj.sim.run_config import RunConfig
from hydromj.sim.scene import DEFAULT_SCENE, Scene, load_scene
from hydromj.sim.simulation import Simulation

__all__ = [
    "DEFAULT_SCENE",
    "HUB",
    "PLANT_TRACES",
    "ActuatorSpec",
    "CallbackHub",
    "HydraulicActuator",
    "MujocoPlant",
    "Plant",
    "Recorder",
    "Result",
    "RunConfig",
    "Scene",
    "SceneInfo",
    "Simulation",
    "Sink",
    "builtin_scenes",
    "load_scene",
    "run_loop",
]
