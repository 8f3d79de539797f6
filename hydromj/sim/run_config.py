"""How long and how fast a run goes."""

from __future__ import annotations

import dataclasses
import math

from hydromj.errors import ParameterError
from hydromj.hydraulics.integrator import MAX_SUBSTEPS_PER_TICK
from hydromj.params import flag, param, validate


@dataclasses.dataclass(frozen=True)
class RunConfig:
    """Duration, controller rate and MuJoCo step of a run. ``timestep_s`` None takes the
    scene's own ``<option timestep>`` (see :meth:`for_timestep`)."""

    duration_s: float = param(3.0, "s", 1e-6, 1e5, "paper §5.2: 1 s cycloid then settling")
    control_rate_hz: float = param(1000.0, "Hz", 1.0, 1e6, "fixed controller rate, ZOH")
    timestep_s: float | None = param(
        None, "s", 1e-6, 1e-2, "MuJoCo step; default: the scene's <option timestep>", True
    )
    max_substep_s: float = param(
        5e-4,
        "s",
        1e-7,
        1e-2,
        "longest implicit hydraulic sub-step: one per 0.25 or 0.5 ms step, two per 1 ms "
        "(as accurate as 0.25 ms sub-steps there: README, Performance)",
    )
    fast_path: bool = flag(True, "compiled (numba) hydraulic step; false: plain Python, same")
    compiled_loop: bool = flag(
        True, "compiled tick loop where the run allows it; false: the Python loop, same rows"
    )

    def __post_init__(self) -> None:
        validate(self)
        ticks = self.duration_s * self.control_rate_hz
        if round(ticks) < 1 or abs(ticks - round(ticks)) > 1e-9 * max(1.0, ticks):
            below, above = math.floor(ticks), math.floor(ticks) + 1
            choices = " or ".join(
                f"{n / self.control_rate_hz:.9g} s" for n in (below, above) if n >= 1
            )
            raise ParameterError(
                f"RunConfig.duration_s = {self.duration_s!r} s is not a whole number of control "
                f"periods (1/{self.control_rate_hz:g} Hz): use {choices}"
            )
        if self.timestep_s is None:
            return
        steps = self.control_rate_hz**-1 / self.timestep_s
        if abs(steps - round(steps)) > 1e-6 * steps:
            raise ParameterError(
                f"RunConfig: the control period 1/{self.control_rate_hz:g} Hz must be a whole "
                f"number of MuJoCo steps of {self.timestep_s:g} s"
            )
        substeps = round(steps) * math.ceil(self.timestep_s / self.max_substep_s - 1e-9)
        if substeps > MAX_SUBSTEPS_PER_TICK:
            raise ParameterError(
                f"RunConfig: {substeps} hydraulic sub-steps per control period (1/"
                f"{self.control_rate_hz:g} Hz in steps of {self.timestep_s:g} s, sub-steps of at "
                f"most {self.max_substep_s:g} s) is more than {MAX_SUBSTEPS_PER_TICK}: raise "
                "max_substep_s or the control rate"
            )

    def for_timestep(self, scene_timestep_s: float) -> RunConfig:
        """This config with the scene's step where it names none (checked like any other)."""
        if self.timestep_s is not None:
            return self
        return dataclasses.replace(self, timestep_s=float(scene_timestep_s))

    @property
    def steps_per_tick(self) -> int:
        """MuJoCo steps per controller period (the timestep must be resolved)."""
        if self.timestep_s is None:
            raise ParameterError("RunConfig.timestep_s is not resolved: use for_timestep()")
        return round(self.control_rate_hz**-1 / self.timestep_s)

    @property
    def ticks(self) -> int:
        """Controller ticks of the run."""
        return round(self.duration_s * self.control_rate_hz)
