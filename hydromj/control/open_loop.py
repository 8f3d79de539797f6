"""No feedback at all: a prescribed valve current, for identification and for checks of the
plant against a reference integrator."""

from __future__ import annotations

from collections.abc import Callable

from hydromj.control.base import ControlOutput, Measurement


class OpenLoop:
    """Applies ``current_a(t)`` [A] at each tick, whatever the plant does (no signals)."""

    signal_names: tuple[str, ...] = ()

    def __init__(self, current_a: Callable[[float], float]) -> None:
        self.current_a = current_a

    def reset(self, period_s: float) -> None:
        """Stateless: nothing to reset."""

    def update(self, measurement: Measurement) -> ControlOutput:
        return ControlOutput(float(self.current_a(measurement.time_s)), ())
