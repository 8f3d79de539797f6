"""One row of traces per controller tick, kept in memory and fed to sinks in chunks."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np


class Sink(Protocol):
    """Receives traces in chunks while a run goes on; ``close`` is called exactly once."""

    def open(self, names: Sequence[str], metadata: dict[str, Any]) -> None: ...

    def write(self, chunk: dict[str, np.ndarray]) -> None: ...

    def close(self, result: Result) -> None: ...


@dataclasses.dataclass
class Result:
    """The traces of a run, one row per controller tick, SI units (names carry the unit).

    ``error`` is None for a completed run, else the message of what stopped it; the traces
    then hold every tick computed before the failure.
    """

    scene: str
    traces: dict[str, np.ndarray]
    metadata: dict[str, Any]
    error: str | None = None

    @property
    def completed(self) -> bool:
        return self.error is None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.traces[name]

    def __len__(self) -> int:
        return len(self.traces["time_s"])


class Recorder:
    """Preallocated trace buffer; hands every ``chunk_ticks`` new rows to the sinks."""

    def __init__(
        self,
        names: Sequence[str],
        capacity: int,
        sinks: Sequence[Sink],
        metadata: dict[str, Any],
        chunk_ticks: int = 100,
    ) -> None:
        self.names = tuple(names)
        self._data = np.full((capacity, len(self.names)), np.nan)
        self._rows = 0
        self._flushed = 0
        self._sinks = list(sinks)
        self._chunk_ticks = max(1, chunk_ticks)
        self.metadata = metadata
        for sink in self._sinks:
            sink.open(self.names, metadata)

    def append(self, row: Sequence[float]) -> None:
        """Store one tick's values, in the order of ``names``."""
        self._data[self._rows] = row
        self._rows += 1
        if self._rows - self._flushed >= self._chunk_ticks:
            self.flush()

    def flush(self) -> None:
        """Send the rows not yet sent to every sink."""
        if self._rows == self._flushed:
            return
        block = self._data[self._flushed : self._rows]
        chunk = {name: block[:, j].copy() for j, name in enumerate(self.names)}
        self._flushed = self._rows
        for sink in self._sinks:
            sink.write(chunk)

    def result(self, scene: str, error: str | None = None) -> Result:
        """The rows recorded so far as a :class:`Result`."""
        block = self._data[: self._rows]
        traces = {name: block[:, j].copy() for j, name in enumerate(self.names)}
        return Result(scene=scene, traces=traces, metadata=self.metadata, error=error)

    def close(self, result: Result) -> None:
        """Flush and close every sink (each sink is closed even if another fails)."""
        self.flush()
        first_error: BaseException | None = None
        for sink in self._sinks:
            try:
                sink.close(result)
            except Exception as exc:  # close every sink, then re-raise the first error
                first_error = first_error or exc
        if first_error is not None:
            raise first_error
