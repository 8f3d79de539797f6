"""Stream a run's traces to a Rerun recording saved as ``.rrd``, chunk by chunk.

Each chunk goes out with one columnar ``send_columns`` per trace and is flushed to the file
at once, so a run that fails or is interrupted leaves a readable recording up to its last
chunk. Entities: ``traces/<trace name>`` (the unit is in the name), timeline ``sim_time``.
"""

from __future__ import annotations

import json
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr

from hydromj.errors import OutputError
from hydromj.logging.paths import check_writable
from hydromj.sim.recorder import Result

TIMELINE = "sim_time"
APPLICATION_ID = "hydromj"


class RerunSink:
    """Writes an ``.rrd`` file as the run goes."""

    def __init__(self, path: Path | str) -> None:
        self.path = check_writable(Path(path))
        self._stream: rr.RecordingStream | None = None

    def open(self, names: Sequence[str], metadata: dict[str, Any]) -> None:
        stream = rr.RecordingStream(APPLICATION_ID, recording_id=uuid.uuid4())
        try:
            stream.save(self.path)
        except RuntimeError as exc:
            raise OutputError(f"cannot write {self.path}: {exc}") from None
        stream.log(
            "run/metadata",
            rr.TextDocument(json.dumps(metadata, indent=2, default=str)),
            static=True,
        )
        self._names = [n for n in names if n != "time_s"]
        self._stream = stream

    def write(self, chunk: dict[str, np.ndarray]) -> None:
        stream = self._stream
        if stream is None:
            return
        times = rr.TimeColumn(TIMELINE, duration=chunk["time_s"])
        for name in self._names:
            stream.send_columns(
                f"traces/{name}", indexes=[times], columns=rr.Scalars.columns(scalars=chunk[name])
            )
        stream.flush()

    def close(self, result: Result) -> None:
        stream = self._stream
        if stream is None:
            return
        status = "completed" if result.completed else f"stopped: {result.error}"
        stream.log("run/status", rr.TextLog(status), static=True)
        stream.flush()
        stream.disconnect()
        self._stream = None
