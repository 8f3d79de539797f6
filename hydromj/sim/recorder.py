"""One row of traces per controller tick, handed to sinks in chunks, kept only if asked."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from hydromj.signals import held_signals


class Sink(Protocol):
    """Receives traces in chunks while a run goes on; ``close`` is called exactly once."""

    def open(self, names: Sequence[str], metadata: dict[str, Any]) -> None: ...

    def write(self, chunk: dict[str, np.ndarray]) -> None: ...

    def close(self, result: Result) -> None: ...


class Traces(dict):
    """A run's traces (or a chunk of them), each by the name the run keeps it by (its keys)
    and, on lookup, by the run's aliases too (``trace_aliases``): ``traces["theta_rad"]``,
    ``"theta_rad" in traces`` and ``traces.get("theta_rad")`` find ``joint/elbow/actual_rad``.
    A sink's chunks and a :class:`Result`'s traces are one."""

    def __init__(self, columns: Any = (), aliases: dict[str, str] | None = None) -> None:
        super().__init__(columns)
        self.aliases = aliases if aliases is not None else {}

    def __missing__(self, name: str) -> np.ndarray:
        stored = self.aliases.get(name)
        if stored is None or not dict.__contains__(self, stored):
            raise KeyError(name)
        return self[stored]

    def __contains__(self, name: object) -> bool:
        if dict.__contains__(self, name):
            return True
        return isinstance(name, str) and dict.__contains__(self, self.aliases.get(name, ""))

    def get(self, name: str, default: Any = None) -> Any:  # type: ignore[override]
        return self[name] if name in self else default


@dataclasses.dataclass
class Result:
    """The traces of a run, one row per controller tick, SI units (names carry the unit).

    ``error`` is None for a completed run, else the message of what stopped it; the traces
    then hold every tick computed before the failure. ``ticks`` counts the rows, also when
    the run kept no traces in memory (``traces`` is then empty: the sinks have them).
    """

    scene: str
    traces: dict[str, np.ndarray]
    metadata: dict[str, Any]
    error: str | None = None
    ticks: int = 0

    @property
    def completed(self) -> bool:
        return self.error is None

    def __post_init__(self) -> None:
        self.traces = Traces(self.traces, self.metadata.get("trace_aliases", {}))

    @property
    def aliases(self) -> dict[str, str]:
        """The run's other names for its traces, each to the name it is kept by: the flat
        names of the elbow's (``theta_rad`` for ``joint/elbow/actual_rad``), a joint's angle
        for its ``qpos_k`` (:mod:`~hydromj.sim.machine_traces`); the metadata's
        ``trace_aliases``."""
        return self.traces.aliases

    def __getitem__(self, name: str) -> np.ndarray:
        """The trace ``name``, by the name it is kept by or by one of :attr:`aliases`."""
        return self.traces[name]

    def get(self, name: str, default: np.ndarray | None = None) -> np.ndarray | None:
        """The trace ``name`` (or an alias of it), else ``default``."""
        return self.traces.get(name, default)

    def __contains__(self, name: object) -> bool:
        return name in self.traces

    def __len__(self) -> int:
        return self.ticks


class Recorder:
    """Gathers rows into chunks of ``chunk_ticks``, hands each full chunk to the sinks, and
    keeps the chunks for the :class:`Result` only when ``keep`` (memory then grows with the
    run; without it, it stays one chunk)."""

    def __init__(
        self,
        names: Sequence[str],
        sinks: Sequence[Sink],
        metadata: dict[str, Any],
        chunk_ticks: int = 100,
        keep: bool = True,
    ) -> None:
        self.names = tuple(names)
        self.chunk_ticks = max(1, chunk_ticks)
        self._buffer = np.full((self.chunk_ticks, len(self.names)), np.nan)
        self._rows = 0
        self._ticks = 0
        self._kept: list[np.ndarray] = []
        self._keep = keep
        self._sinks = list(sinks)
        self.metadata = metadata
        self._aliases = dict(metadata.get("trace_aliases", {}))
        for sink in self._sinks:
            sink.open(self.names, metadata)

    def append(self, row: Sequence[float]) -> None:
        """Store one tick's values, in the order of ``names``."""
        self._buffer[self._rows] = row
        self._rows += 1
        self._ticks += 1
        if self._rows == self.chunk_ticks:
            self.flush()

    def extend(self, rows: np.ndarray) -> None:
        """Store a block of ticks' rows (one row per tick, columns in ``names`` order)."""
        start = 0
        while start < len(rows):
            take = min(self.chunk_ticks - self._rows, len(rows) - start)
            self._buffer[self._rows : self._rows + take] = rows[start : start + take]
            self._rows += take
            self._ticks += take
            start += take
            if self._rows == self.chunk_ticks:
                self.flush()

    def flush(self) -> None:
        """Send the rows not yet sent to every sink."""
        if self._rows == 0:
            return
        columns = self._buffer[: self._rows].T.copy()  # one contiguous row per trace
        self._rows = 0
        if self._keep:
            self._kept.append(columns)
        chunk = Traces(zip(self.names, columns, strict=True), self._aliases)
        with held_signals():  # every sink gets the whole chunk, or none does
            for sink in self._sinks:
                sink.write(chunk)

    def result(self, scene: str, error: str | None = None) -> Result:
        """Every row so far (sent to the sinks first) as a :class:`Result`."""
        self.flush()
        traces: dict[str, np.ndarray] = {}
        if self._keep:
            columns = (
                np.concatenate(self._kept, axis=1) if self._kept else np.empty((len(self.names), 0))
            )
            traces = dict(zip(self.names, columns, strict=True))
        return Result(scene, traces, self.metadata, error, self._ticks)

    def close(self, result: Result) -> None:
        """Close every sink (each sink is closed even if another fails; an interrupt waits
        until all are, so no file is left half-written)."""
        self.flush()
        first_error: BaseException | None = None
        with held_signals():
            for sink in self._sinks:
                try:
                    sink.close(result)
                except Exception as exc:  # close every sink, then re-raise the first error
                    first_error = first_error or exc
        if first_error is not None:
            raise first_error
