"""Write a run's traces to a NumPy ``.npz`` file when the run ends (or fails)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hydromj.errors import OutputError
from hydromj.logging.paths import check_writable
from hydromj.sim.recorder import Result


class NpzSink:
    """Traces as arrays named like the :class:`Result` keys, plus ``metadata_json`` and
    ``completed`` (False with an ``error`` string when the run failed)."""

    def __init__(self, path: Path | str) -> None:
        self.path = check_writable(Path(path))

    def open(self, names: Sequence[str], metadata: dict[str, Any]) -> None:
        """Nothing to do before the end."""

    def write(self, chunk: dict[str, np.ndarray]) -> None:
        """The recorder keeps the rows; the file is written once, at close."""

    def close(self, result: Result) -> None:
        extra = {"metadata_json": np.array(json.dumps(result.metadata, default=str))}
        extra["completed"] = np.array(result.completed)
        if result.error is not None:
            extra["error"] = np.array(result.error)
        try:
            with open(self.path, "wb") as handle:
                np.savez(handle, **result.traces, **extra)
        except OSError as exc:
            raise OutputError(f"cannot write {self.path}: {exc.strerror}") from None
