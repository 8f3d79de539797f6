"""A sink that keeps a run's headline numbers as the chunks pass, in constant memory."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from hydromj.sim.machine_traces import JOINT_SIGNALS, joint_signal_trace
from hydromj.sim.recorder import Result


class RunSummary:
    """Final angle, the largest tracking error ``|θ − reference|``, the largest current, the
    share of ticks whose unsaturated current passed ``limit_a``, the peak contact torque, of
    the elbow's ``joint`` (its traces' name); ``reference`` is the flat name of θ_I or θ_d."""

    def __init__(self, reference: str, limit_a: float, joint: str) -> None:
        self.reference = reference
        self.limit_a = limit_a
        self.ticks = 0
        self.final_angle_rad = math.nan
        self.final_time_s = math.nan
        self.max_tracking_error_rad = 0.0
        self.max_current_a = 0.0
        self.peak_contact_torque_nm = 0.0
        self._saturated_ticks = 0
        name = {s: joint_signal_trace(s, joint) for s in JOINT_SIGNALS}
        self._angle, self._reference = name["theta_rad"], name[reference]
        self._current, self._unsaturated = name["current_a"], name["current_unsaturated_a"]
        self._torque = name["contact_torque_nm"]

    @property
    def saturated_fraction(self) -> float:
        return self._saturated_ticks / self.ticks if self.ticks else 0.0

    def open(self, names: Sequence[str], metadata: dict[str, Any]) -> None:
        """Nothing to prepare."""

    def write(self, chunk: dict[str, np.ndarray]) -> None:
        theta = chunk[self._angle]
        self.ticks += len(theta)
        self.final_angle_rad = float(theta[-1])
        self.final_time_s = float(chunk["time_s"][-1])
        error = np.abs(theta - chunk[self._reference]).max()
        self.max_tracking_error_rad = max(self.max_tracking_error_rad, float(error))
        self.max_current_a = max(self.max_current_a, float(np.abs(chunk[self._current]).max()))
        torque = float(np.abs(chunk[self._torque]).max())
        self.peak_contact_torque_nm = max(self.peak_contact_torque_nm, torque)
        unsaturated = chunk[self._unsaturated]
        self._saturated_ticks += int((np.abs(unsaturated) > self.limit_a).sum())

    def close(self, result: Result) -> None:
        """Nothing to release."""


class TraceStats:
    """Every trace's lowest and highest value, largest magnitude and last value, and the
    largest ``|a − b|`` of named pairs of traces, as the chunks pass, in constant memory: a
    circuit's or an arm's headline numbers without holding its traces (a boom's run held
    320 MB at 5 s and 631 MB at 400 s)."""

    def __init__(self, pairs: dict[str, tuple[str, str]] | None = None) -> None:
        self.pairs = dict(pairs or {})
        self.low: dict[str, float] = {}
        self.high: dict[str, float] = {}
        self.largest: dict[str, float] = {}
        self.last: dict[str, float] = {}
        self.largest_difference = dict.fromkeys(self.pairs, 0.0)

    def open(self, names: Sequence[str], metadata: dict[str, Any]) -> None:
        """Nothing to prepare."""

    def write(self, chunk: dict[str, np.ndarray]) -> None:
        for name, values in chunk.items():
            if len(values) == 0:
                continue
            low, high = float(values.min()), float(values.max())
            self.low[name] = min(self.low.get(name, low), low)
            self.high[name] = max(self.high.get(name, high), high)
            self.largest[name] = max(self.largest.get(name, 0.0), abs(low), abs(high))
            self.last[name] = float(values[-1])
        for pair, (a, b) in self.pairs.items():
            if len(chunk[a]):
                difference = float(np.abs(chunk[a] - chunk[b]).max())
                self.largest_difference[pair] = max(self.largest_difference[pair], difference)

    def close(self, result: Result) -> None:
        """Nothing to release."""


class RunReport:
    """What ``hydromj run`` says of a run, any machine's: a sink gathering the run's
    headline numbers in ``stats`` (:class:`RunSummary`, :class:`TraceStats`) as the rows
    pass, and ``describe(stats, wall_s)``, the lines it prints of them after ``wall_s`` [s]
    of wall time. Each run makes its own (``report()``)."""

    def __init__(self, stats: Any, describe: Callable[[Any, float], list[str]]) -> None:
        self.stats = stats
        self._describe = describe

    def open(self, names: Sequence[str], metadata: dict[str, Any]) -> None:
        self.stats.open(names, metadata)

    def write(self, chunk: dict[str, np.ndarray]) -> None:
        self.stats.write(chunk)

    def close(self, result: Result) -> None:
        self.stats.close(result)

    def lines(self, wall_s: float) -> list[str]:
        """The report's lines, the run having taken ``wall_s`` [s]."""
        return self._describe(self.stats, wall_s)
