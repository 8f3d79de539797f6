"""A simulation: a scene's MuJoCo plant, a fixed-rate controller, and the one loop."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import mujoco

from hydromj.control.base import Controller, Measurement
from hydromj.errors import SceneError
from hydromj.params import HydraulicParams
from hydromj.sim.compiled_loop import COMPILED, compiled_ticks, refusal
from hydromj.sim.loop import run_loop
from hydromj.sim.mujoco_plant import MujocoPlant
from hydromj.sim.recorder import Result, Sink
from hydromj.sim.run_config import RunConfig
from hydromj.sim.scene import Scene, load_scene
from hydromj.versions import versions


class Simulation:
    """One scene with its own MuJoCo model and data; safe to interleave with others.

    ``hydraulics`` overrides the parameters the scene's actuator names; ``description`` is
    the run's complete description (a :class:`~hydromj.RunSpec` as a dict), kept in the
    metadata so a recording says how to run it again. Use as a context manager, or call
    :meth:`close`, to stop being served by the callback hub at once.
    """

    def __init__(
        self,
        scene: Scene | str | Path,
        controller: Controller,
        config: RunConfig | None = None,
        hydraulics: HydraulicParams | None = None,
        description: Mapping[str, Any] | None = None,
    ) -> None:
        self.scene = scene if isinstance(scene, Scene) else load_scene(scene)
        self.controller = controller
        config = config or RunConfig()
        if config.timestep_s is None and not self.scene.timestep_declared:
            raise SceneError(
                f"scene {self.scene.path.name} declares no <option timestep> (MuJoCo would run "
                "at its 2 ms default, too coarse for the shaft): declare one, or set "
                "run.timestep_s"
            )
        self.config = config.for_timestep(self.scene.model.opt.timestep)
        self.params = hydraulics or self.scene.actuator.params
        self.description = dict(description) if description is not None else None
        self.plant = MujocoPlant(self.scene, self.config, self.params)
        self.controller.reset(self.plant.period_s)

    # The plant's parts, for users who step by hand ---------------------------------------
    @property
    def model(self) -> mujoco.MjModel:
        return self.plant.model

    @property
    def data(self) -> mujoco.MjData:
        return self.plant.data

    @property
    def actuator(self):
        return self.plant.actuator

    @property
    def qpos_names(self) -> tuple[str, ...]:
        """Trace names of MuJoCo's generalised coordinates, ``qpos_<k>`` (rad for hinges, m
        and quaternion parts for free and slide joints): the poses of every body follow."""
        return self.plant.pose_names

    def measure(self) -> Measurement:
        """The sensor readings of the current state."""
        return self.plant.measure()

    # Life cycle --------------------------------------------------------------------------
    def reset(self) -> None:
        """Plant and controller back to the start (``run`` does this itself by default)."""
        self.plant.reset()
        self.controller.reset(self.plant.period_s)

    def close(self) -> None:
        """Unregister from the callback hub now (idempotent); the simulation is then spent."""
        self.plant.close()

    def __enter__(self) -> Simulation:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def run(
        self,
        sinks: Sequence[Sink] = (),
        chunk_ticks: int = 100,
        *,
        keep_traces: bool = True,
        resume: bool = False,
    ) -> Result:
        """Run for ``config.duration_s`` from the reset state (``resume``: from where the
        last run stopped, the controller's state kept); return the traces. ``keep_traces``
        False keeps none in memory (the sinks get them; memory stays bounded). On failure
        the sinks still get every tick computed, and the error carries the partial result
        as ``.result``."""
        why_not = self.loop_refusal()
        if not resume:  # the compiled loop reads the controller's rows, made by reset
            self.reset()
        else:  # a state the plant never reaches (mj_resetData's zeros) is not run on
            self.plant.check(self.data.time, "cannot resume")
        compiled = compiled_ticks(self.plant, self.controller) if why_not is None else None
        return run_loop(
            self.plant,
            self.controller,
            self.config.ticks,
            sinks,
            self.metadata(),
            chunk_ticks,
            keep_traces,
            reset=False,
            compiled=compiled,
        )

    def loop_refusal(self) -> str | None:
        """Why this run takes the Python tick loop (``run.compiled_loop`` false, a Python
        driver, a controller of the user's...), or None: the compiled one."""
        if not self.config.compiled_loop:
            return "run.compiled_loop = false"
        return refusal(self.plant, self.controller)

    def metadata(self) -> dict:
        """Static facts about the run, for the sinks."""
        return {
            **self.plant.metadata(),
            "controller": type(self.controller).__name__,
            "loop": COMPILED if (why := self.loop_refusal()) is None else f"python: {why}",
            "controller_settings": _settings(self.controller),
            "run": dataclasses.asdict(self.config),
            "hydraulics": dataclasses.asdict(self.params),
            "spec": self.description,
            "versions": versions(),
        }


def _settings(controller: Controller) -> dict:
    """The controller's parameter sets (its dataclass attributes), for the metadata."""
    return {
        name: dataclasses.asdict(value)
        for name, value in vars(controller).items()
        if dataclasses.is_dataclass(value) and not isinstance(value, type)
    }
