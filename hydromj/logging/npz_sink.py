"""Write a run's traces to a NumPy ``.npz`` file, spooled to disk chunk by chunk.

Chunks go to one raw float64 file per trace in a hidden folder beside the output while the
run goes; at the end (or on failure) the ``.npz`` is assembled from them column by column,
so the sink's memory stays one block whatever the run's length.
"""

from __future__ import annotations

import json
import shutil
import tempfile
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

from hydromj.errors import OutputError
from hydromj.logging.paths import check_writable
from hydromj.sim.recorder import Result

_COPY_BYTES = 1 << 20
_EXTRA = ("metadata_json", "completed", "error")
"""What the file holds beside the traces."""


class NpzSink:
    """Traces as arrays named like the :class:`Result` keys, plus ``metadata_json``,
    ``completed`` and ``error`` (empty for a completed run, else what stopped it)."""

    def __init__(self, path: Path | str) -> None:
        self.path = check_writable(Path(path))
        self._spool: Path | None = None
        self._files: dict[str, IO[bytes]] = {}
        self._rows = 0

    def open(self, names: Sequence[str], metadata: dict[str, Any]) -> None:
        """Start the spool folder, one file per trace."""
        try:
            self._spool = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.", dir=self.path.parent))
            self._files = {
                name: open(self._spool / f"{k}.f8", "wb") for k, name in enumerate(names)
            }
        except OSError as exc:
            self._discard()
            raise OutputError(f"cannot spool traces for {self.path}: {exc.strerror}") from None

    def write(self, chunk: dict[str, np.ndarray]) -> None:
        try:
            for name, handle in self._files.items():
                handle.write(np.ascontiguousarray(chunk[name], dtype="<f8").tobytes())
        except OSError as exc:
            raise OutputError(f"cannot spool traces for {self.path}: {exc.strerror}") from None
        self._rows += len(next(iter(chunk.values()))) if chunk else 0

    def close(self, result: Result) -> None:
        extra = {
            "metadata_json": np.array(json.dumps(result.metadata, default=str)),
            "completed": np.array(result.completed),
            "error": np.array(result.error or ""),
        }
        try:
            for handle in self._files.values():
                handle.close()
            with zipfile.ZipFile(self.path, "w", zipfile.ZIP_STORED, allowZip64=True) as npz:
                for name, handle in self._files.items():
                    with npz.open(f"{name}.npy", "w", force_zip64=True) as out:
                        header = {"descr": "<f8", "fortran_order": False, "shape": (self._rows,)}
                        np.lib.format.write_array_header_1_0(out, header)
                        with open(handle.name, "rb") as column:
                            shutil.copyfileobj(column, out, _COPY_BYTES)
                for name, value in extra.items():
                    with npz.open(f"{name}.npy", "w") as out:
                        np.lib.format.write_array(out, value, allow_pickle=False)
        except OSError as exc:
            raise OutputError(f"cannot write {self.path}: {exc.strerror}") from None
        finally:
            self._discard()

    def _discard(self) -> None:
        for handle in self._files.values():
            handle.close()
        if self._spool is not None:
            shutil.rmtree(self._spool, ignore_errors=True)
            self._spool = None


def read_traces(path: Path | str) -> Result:
    """A ``.npz`` an :class:`NpzSink` wrote, read back as a :class:`Result`: each trace by the
    name the file keeps it under and by its aliases from the file's metadata (the elbow's
    ``theta_rad`` for ``joint/elbow/actual_rad``); ``error`` and the tick count as the run
    ended. A file of a release before the one vocabulary reads by its own (flat) names."""
    path = Path(path)
    try:
        with np.load(path) as stored:
            metadata = json.loads(str(stored["metadata_json"]))
            error = str(stored["error"]) or None
            traces = {k: stored[k] for k in stored.files if k not in _EXTRA}
    except (OSError, KeyError, ValueError) as exc:
        raise OutputError(f"cannot read {path} as a run's traces: {exc}") from None
    ticks = len(traces.get("time_s", ()))
    return Result(str(metadata.get("scene", path.stem)), traces, metadata, error, ticks)
