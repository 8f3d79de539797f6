"""A simulation: a scene's MuJoCo plant, a fixed-rate controller, and the one loop."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import mujoco

from hydromj.control.base import Controller, Measurement
from hydromj.control.impedance_controller import ImpedanceController
from hydromj.control.trajectories import TRAJECTORIES
from hydromj.display import shown
from hydromj.errors import ParameterError, SceneError
from hydromj.params import HydraulicParams
from hydromj.sim.compiled_loop import COMPILED, compiled_ticks, refusal
from hydromj.sim.loop import recorded_names, run_loop
from hydromj.sim.machine_traces import joint_aliases
from hydromj.sim.mujoco_plant import MujocoPlant
from hydromj.sim.recorder import Result, Sink
from hydromj.sim.run_config import RunConfig
from hydromj.sim.scene import Scene, load_scene
from hydromj.sim.summary import RunReport, RunSummary
from hydromj.versions import versions

TRAJECTORY_NAMES = {cls: name for name, cls in TRAJECTORIES.items()}
"""Each built-in trajectory class's kind (``cycloid``, ...), as the run description names it."""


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
        try:
            recorded_names(self.plant, controller)  # a signal named as another trace: refused
        except ParameterError:
            self.plant.close()
            raise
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

    # What the commands above a run ask of every machine's -------------------------------
    recording_views = "elbow"
    """The recording's views (:data:`hydromj.logging.blueprint.VIEWS`): the paper's figures."""

    def markers(self) -> dict[str, Any]:
        """Points the recording's 3D view draws beside the model: none."""
        return {}

    def control_words(self) -> str:
        """What drives the valve, in words (the viewer's)."""
        impedance = isinstance(self.controller, ImpedanceController)
        return "impedance control" if impedance else "PD servo control"

    def report(self) -> RunReport:
        """What ``hydromj run`` says of this run: the scene, controller and path, the final
        angle, the largest tracking error (θ − θ_I, or θ − θ_d under the PD servo), the
        current and its saturation, the peak contact torque."""
        impedance = isinstance(self.controller, ImpedanceController)
        reference = "theta_imp_rad" if impedance else "theta_des_rad"
        label = "impedance" if impedance else "PD servo"
        limit = getattr(getattr(self.controller, "gains", None), "current_limit_a", math.inf)
        trajectory = type(self.controller.trajectory)
        kind = TRAJECTORY_NAMES.get(trajectory, trajectory.__name__)
        path = "compiled" if self.config.fast_path else "plain-Python"
        symbol = "θ_I" if impedance else "θ_d"
        scene, period_s = self.scene, self.plant.period_s

        def describe(s: RunSummary, wall_s: float) -> list[str]:
            return [
                f"scene      {scene.name} ({scene.path.name}), {kind} trajectory, "
                f"{label} control, {path} hydraulics",
                f"simulated  {s.final_time_s + period_s:.3f} s in {wall_s:.2f} s",
                f"angle      final {shown('angle', s.final_angle_rad, '.4f')}, max |θ − {symbol}| "
                f"{shown('angle error', s.max_tracking_error_rad, '.2f')}",
                f"current    max |i| {s.max_current_a:.3f} A, saturated "
                f"{100 * s.saturated_fraction:.1f} %",
                f"contact    peak |τ_e| {shown('torque', s.peak_contact_torque_nm, '.3f')}",
            ]

        return RunReport(RunSummary(reference, limit, self.plant.joint_name), describe)

    def loop_refusal(self) -> str | None:
        """Why this run takes the Python tick loop (``run.compiled_loop`` false, a Python
        driver, a controller of the user's...), or None: the compiled one."""
        if not self.config.compiled_loop:
            return "run.compiled_loop = false"
        return refusal(self.plant, self.controller)

    def trace_aliases(self) -> dict[str, str]:
        """The other names of this run's traces, each to the name it is kept by
        (:attr:`Result.aliases`): the flat ones (``theta_rad`` for ``joint/elbow/actual_rad``),
        and a hinge's or slide's angle (``joint/NAME/actual_rad``) for its ``qpos_k`` where
        the run keeps none of its own."""
        kept, aliases = recorded_names(self.plant, self.controller)
        joints = {a: n for a, n in joint_aliases(self.model).items() if a not in kept}
        return {**joints, **aliases}

    def metadata(self) -> dict:
        """Static facts about the run, for the sinks."""
        return {
            **self.plant.metadata(),
            "controller": type(self.controller).__name__,
            "trace_aliases": self.trace_aliases(),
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
