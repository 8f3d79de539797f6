"""Logging sinks for the recorder: ``.npz`` files and Rerun (only this layer imports rerun)."""

from hydromj.logging.npz_sink import NpzSink, read_traces
from hydromj.logging.paths import check_writable
from hydromj.logging.rerun_sink import RerunRecording, RerunSink, log_result

__all__ = [
    "NpzSink",
    "RerunRecording",
    "RerunSink",
    "check_writable",
    "log_result",
    "read_traces",
]
