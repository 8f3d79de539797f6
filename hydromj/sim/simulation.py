"""The simulation loop: a scene, its hydraulic actuator, a fixed-rate controller, traces."""

from __future__ import annotations

import copy
import dataclasses
import math
import weakref
from collections.abc import Sequence

import mujoco
import numpy as np

from hydromj import __version__
from hydromj.bridge import HUB, HydraulicActuator
from hydromj.control.base import Controller, Measurement
from hydromj.errors import DivergenceError, ParameterError
from hydromj.hydraulics import N_STATES, STATE_NAMES
from hydromj.hydraulics.compiled import compiled_step_activation
from hydromj.hydraulics.integrator import step_activation
from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    CHAMBER2_PRESSURE,
    PRESSURE_STATES,
    TIP_POSITION,
)
from hydromj.hydraulics.steady_state import held_vane_state
from hydromj.params import HydraulicParams, param, validate
from hydromj.sim.measure import environment_torque
from hydromj.sim.recorder import Recorder, Result, Sink
from hydromj.sim.scene import Scene, load_scene

PLANT_TRACES = (
    "time_s",
    "theta_rad",
    "omega_rad_s",
    "vane_angle_rad",
    "vane_speed_rad_s",
    "current_a",
    "p1_pa",
    "p2_pa",
    "load_pressure_pa",
    "contact_torque_nm",
    "valve_tip_m",
)


@dataclasses.dataclass(frozen=True)
class RunConfig:
    """How long and how fast a run goes."""

    duration_s: float = param(3.0, "s", 1e-6, 1e5, "paper §5.2: 1 s cycloid then settling")
    control_rate_hz: float = param(1000.0, "Hz", 1.0, 1e6, "fixed controller rate, ZOH")
    timestep_s: float = param(1e-4, "s", 1e-6, 1e-2, "MuJoCo step (mechanics)")
    max_substep_s: float = param(1e-4, "s", 1e-7, 1e-2, "longest implicit hydraulic sub-step")
    fast_path: bool = dataclasses.field(default=True)
    """Compiled (numba) hydraulic step; False: the plain-Python one, same equations."""

    def __post_init__(self) -> None:
        validate(self)
        steps = self.control_rate_hz**-1 / self.timestep_s
        if abs(steps - round(steps)) > 1e-6 * steps:
            raise ParameterError(
                f"RunConfig: the control period 1/{self.control_rate_hz:g} Hz must be a whole "
                f"number of MuJoCo steps of {self.timestep_s:g} s"
            )

    @property
    def steps_per_tick(self) -> int:
        return round(self.control_rate_hz**-1 / self.timestep_s)

    @property
    def ticks(self) -> int:
        return max(1, round(self.duration_s * self.control_rate_hz))


class Simulation:
    """One scene with its own MuJoCo model and data; safe to interleave with others.

    ``hydraulics`` overrides the parameters the scene's actuator names.
    """

    def __init__(
        self,
        scene: Scene | str,
        controller: Controller,
        config: RunConfig | None = None,
        hydraulics: HydraulicParams | None = None,
    ) -> None:
        self.scene = load_scene(scene) if isinstance(scene, str) else scene
        self.controller = controller
        self.config = config or RunConfig()
        # A private copy: the scene's compiled model stays untouched.
        self.model = copy.copy(self.scene.model)
        self.model.opt.timestep = self.config.timestep_s
        self.data = mujoco.MjData(self.model)
        spec = self.scene.actuator
        self.params = hydraulics or spec.params
        step = compiled_step_activation() if self.config.fast_path else step_activation
        self.actuator = HydraulicActuator(spec, self.params, self.config.max_substep_s, step)
        HUB.register(self.model, [self.actuator], self.data if self.config.fast_path else None)
        weakref.finalize(self, HUB.unregister, self.model)
        self._reset()

    @property
    def qpos_names(self) -> tuple[str, ...]:
        """Trace names of MuJoCo's generalised coordinates, ``qpos_<k>`` (rad for hinges, m
        and quaternion parts for free and slide joints): the poses of every body follow."""
        return tuple(f"qpos_{k}" for k in range(self.model.nq))

    # State -------------------------------------------------------------------------------
    def _reset(self) -> None:
        m, d = self.model, self.data
        home = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home")
        if home >= 0:
            mujoco.mj_resetDataKeyframe(m, d, home)
        else:
            mujoco.mj_resetData(m, d)
        a = self.actuator
        # At rest with no current: the null-point pressures of the orifice and leakage laws.
        d.act[a.act_adr : a.act_adr + N_STATES] = held_vane_state(self.params, 0.0)
        self.controller.reset(1.0 / self.config.control_rate_hz)
        HUB.require_installed()
        mujoco.mj_forward(m, d)
        # Live views into MjData (its buffers never move) for the per-tick check; reading
        # the warning counters one struct at a time cost ~80 µs.
        self._warning_numbers = d.warning.number
        self._warnings_at_start = self._warning_numbers.tobytes()
        self._qpos, self._qvel = d.qpos, d.qvel
        adr = self.actuator.act_adr
        self._hydraulic = d.act[adr : adr + N_STATES]

    def measure(self) -> Measurement:
        """The sensor readings of the current state."""
        d = self.data
        adr = self.actuator.act_adr
        return Measurement(
            time_s=d.time,
            angle_rad=float(d.qpos[self.scene.elbow_qpos_adr]),
            velocity_rad_s=float(d.qvel[self.scene.elbow_dof_adr]),
            p1_pa=float(d.act[adr + CHAMBER1_PRESSURE]),
            p2_pa=float(d.act[adr + CHAMBER2_PRESSURE]),
            contact_torque_nm=environment_torque(self.model, d, self.scene.elbow_dof_adr),
        )

    # Loop --------------------------------------------------------------------------------
    def run(self, sinks: Sequence[Sink] = (), chunk_ticks: int = 100) -> Result:
        """Run for ``config.duration_s``; return the traces. On failure the sinks still get
        every tick computed, and the error carries the partial result as ``.result``."""
        cfg = self.config
        names = PLANT_TRACES + tuple(self.controller.signal_names) + self.qpos_names
        recorder = Recorder(names, cfg.ticks, sinks, self.metadata(), chunk_ticks)
        m, d = self.model, self.data
        a = self.actuator
        error: BaseException | None = None
        try:
            for _ in range(cfg.ticks):
                meas = self.measure()
                out = self.controller.update(meas)
                d.ctrl[a.actuator_id] = out.current_a
                recorder.append(self._row(meas, out.current_a) + tuple(out.signals) + tuple(d.qpos))
                HUB.require_installed()
                mujoco.mj_step(m, d, cfg.steps_per_tick)
                # The tick's end time, not d.time: MuJoCo answers a bad acceleration by
                # resetting the data, time too (the failure is then placed within a tick).
                self._check(meas.time_s + cfg.steps_per_tick * cfg.timestep_s)
        except BaseException as exc:
            error = exc
            raise
        finally:
            message = None if error is None else (str(error) or type(error).__name__)
            result = recorder.result(self.scene.name, message)
            recorder.close(result)
            if error is not None:
                error.result = result  # type: ignore[attr-defined]
        return result

    def _row(self, meas: Measurement, current_a: float) -> tuple[float, ...]:
        d = self.data
        a = self.actuator
        return (
            meas.time_s,
            meas.angle_rad,
            meas.velocity_rad_s,
            float(d.qpos[a.qpos_adr]),
            float(d.qvel[a.dof_adr]),
            current_a,
            meas.p1_pa,
            meas.p2_pa,
            meas.p1_pa - meas.p2_pa,
            meas.contact_torque_nm,
            float(d.act[a.act_adr + TIP_POSITION]),
        )

    def _check(self, time_s: float) -> None:
        """Stop loudly on a non-finite or non-physical state or a MuJoCo warning.

        Once a tick: a sum over the state (finite exactly when every entry is, short of an
        overflow that only a runaway state reaches) and the warning counters first; only a
        failing state is looked at entry by entry, to name the culprit.
        """
        d = self.data
        a = self.actuator
        # Python floats and a byte compare: numpy's reductions cost ~2 µs each on arrays
        # this small, and this runs every tick.
        hydraulic = self._hydraulic.tolist()
        total = sum(self._qpos.tolist()) + sum(self._qvel.tolist()) + sum(hydraulic)
        if (
            math.isfinite(total)
            and min(hydraulic[k] for k in PRESSURE_STATES) >= 0
            and self._warning_numbers.tobytes() == self._warnings_at_start
            and a.failure is None
        ):
            return
        hydraulic = d.act[a.act_adr : a.act_adr + N_STATES]
        if a.failure is not None:
            raise DivergenceError(f"simulation diverged at t = {time_s:.6g} s: {a.failure}", time_s)
        for label, values in (("qpos", d.qpos), ("qvel", d.qvel)):
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise DivergenceError(
                    f"simulation diverged at t = {time_s:.6g} s: {label}[{bad[0]}] is not finite",
                    time_s,
                )
        for k in range(N_STATES):
            value = hydraulic[k]
            if not math.isfinite(value) or (k in PRESSURE_STATES and value < 0):
                raise DivergenceError(
                    f"simulation diverged at t = {time_s:.6g} s: hydraulic state "
                    f"{STATE_NAMES[k]} = {value:.6g}",
                    time_s,
                )
        if self._warning_numbers.tobytes() != self._warnings_at_start:
            names = [
                mujoco.mjtWarning(i).name for i in range(len(d.warning)) if d.warning[i].number
            ]
            raise DivergenceError(
                f"simulation diverged at t = {time_s:.6g} s: MuJoCo warning {', '.join(names)}",
                time_s,
            )

    def metadata(self) -> dict:
        """Static facts about the run, for the sinks."""
        return {
            "scene": self.scene.name,
            "scene_path": self.scene.path.name,
            "controller": type(self.controller).__name__,
            "controller_settings": _settings(self.controller),
            "run": dataclasses.asdict(self.config),
            "hydraulics": dataclasses.asdict(self.params),
            "versions": {"hydromj": __version__, "mujoco": mujoco.__version__},
        }


def _settings(controller: Controller) -> dict:
    """The controller's parameter sets (its dataclass attributes), for the metadata."""
    return {
        name: dataclasses.asdict(value)
        for name, value in vars(controller).items()
        if dataclasses.is_dataclass(value) and not isinstance(value, type)
    }
