"""Stream runs to a Rerun recording saved as ``.rrd`` (and, if asked, to a live viewer).

Chunks of ticks go out as one columnar ``send_columns`` per entity at most 0.1 s of wall
time after they were computed, flushed at most every 0.25 s and always at the end, so a
viewer watches the run progress and a run that fails or is interrupted leaves a readable
recording up to its last tick (a run killed outright, SIGKILL, loses at most the last 0.25 s).
Layout (below an optional per-run prefix):
``joint/…``, ``valve/…``, ``actuator/…``, ``environment/…`` (see :mod:`layout`), the 3D
``world/<body>/<geom>`` of the compiled model with animated body poses, ``run/metadata``
(static) and ``run/status``; timeline ``sim_time``. The blueprint is stored in the file.
"""

from __future__ import annotations

import os
import socket
import sys
import time
import urllib.parse
import uuid
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import rerun as rr

from hydromj.errors import OutputError
from hydromj.logging.blueprint import PLOTS, VIDEO, blueprint, views
from hydromj.logging.geometry import WORLD, PoseLogger, camera_eye, log_geometry
from hydromj.logging.layout import QPOS_PREFIX, TRACKING_LABEL, join, series_for, tracking_pairs
from hydromj.logging.paths import check_writable
from hydromj.logging.run_panel import run_panel
from hydromj.logging.video import H264Encoder, RunFrames, VideoSettings
from hydromj.sim.machine_traces import flat_names
from hydromj.sim.recorder import Result

TIMELINE = "sim_time"
APPLICATION_ID = "hydromj"
DEFAULT_VIEWER_URL = "rerun+http://127.0.0.1:9876/proxy"
"""Where ``rerun`` (the viewer) listens by default."""
SEND_INTERVAL_S = 0.1
"""Longest wall time a chunk waits before it is sent (a live viewer updates at 10 Hz) [s]."""
FLUSH_INTERVAL_S = 0.25
"""Longest wall time between flushes while a run goes [s]; the end always flushes."""
RUN_SPACING_M = 0.8
"""3D offset between the runs of one recording along +y [m], so they stand side by side."""


def _require_listening(url: str, wait_s: float = 0.0, started: bool = False) -> None:
    """Fail early and clearly when nothing listens at a viewer's gRPC URL (Rerun itself
    would retry in the background and drop the stream at the end); ``wait_s`` gives a viewer
    just spawned time to come up."""
    parsed = urllib.parse.urlparse(url.replace("rerun+", "", 1))
    host, port = parsed.hostname, parsed.port
    if host is None or port is None:
        raise OutputError(f"--connect {url!r}: expected a URL like {DEFAULT_VIEWER_URL}")
    deadline = time.monotonic() + wait_s
    while True:
        try:
            socket.create_connection((host, port), timeout=2.0).close()
            return
        except OSError:
            if time.monotonic() >= deadline:
                break
            time.sleep(0.2)
    if started:
        raise OutputError(
            f"the spawned Rerun viewer is not listening at {url} after {wait_s:g} s "
            "(no display here? run headless and open the .rrd later)"
        )
    raise OutputError(
        f"no Rerun viewer listening at {url} (start one with `rerun`, or use --spawn)"
    )


def _require_display() -> None:
    """Fail in one line before spawning a viewer that cannot open a window (it would print
    its own log lines, then die)."""
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        raise OutputError(
            "cannot start a Rerun viewer: no display (neither DISPLAY nor WAYLAND_DISPLAY is "
            "set); run headless and open the .rrd later, or --connect to a viewer elsewhere"
        )


class RerunRecording:
    """One recording stream: an ``.rrd`` file, optionally a viewer too (``spawn`` starts
    one, ``connect`` is the gRPC URL of a running one). ``prefixes`` name the runs it will
    hold, for the stored blueprint; ``eye`` places its 3D view's camera (see
    :func:`~hydromj.logging.blueprint.blueprint`); each run logs through :meth:`sink`."""

    def __init__(
        self,
        path: Path | str,
        prefixes: Sequence[str] = ("",),
        spawn: bool = False,
        connect: str | None = None,
        plots: Sequence[tuple[str, str]] = PLOTS,
        video: bool = False,
        eye: tuple[Sequence[float], Sequence[float], Sequence[float]] | None = None,
    ) -> None:
        self.path = check_writable(Path(path))
        self.prefixes = tuple(prefixes)
        self.stream = rr.RecordingStream(APPLICATION_ID, recording_id=uuid.uuid4())
        sinks: list[Any] = [rr.FileSink(str(self.path))]
        if spawn:
            _require_display()
            try:
                self.stream.spawn(connect=False)
            except (RuntimeError, OSError) as exc:
                raise OutputError(f"cannot start a Rerun viewer: {exc}") from None
            connect = connect or DEFAULT_VIEWER_URL
            _require_listening(connect, wait_s=10.0, started=True)
        elif connect is not None:
            _require_listening(connect)
        if connect is not None:
            sinks.append(rr.GrpcSink(connect))
        try:
            views = blueprint(self.prefixes, plots, video, eye)
            self.stream.set_sinks(*sinks, default_blueprint=views)
        except (RuntimeError, OSError, ValueError) as exc:
            raise OutputError(f"cannot write the Rerun recording {self.path}: {exc}") from None
        self._runs = 0

    def sink(self, prefix: str = "", model: mujoco.MjModel | None = None) -> RerunSink:
        """A sink for one run under ``prefix``; ``model`` adds the 3D view of its scene."""
        return RerunSink(self, prefix, model)

    def next_offset(self) -> np.ndarray:
        offset = np.array([0.0, RUN_SPACING_M * self._runs, 0.0])
        self._runs += 1
        return offset

    def close(self) -> None:
        """Flush everything and close the file."""
        self.stream.flush()
        self.stream.disconnect()


DERIVED_VIEWS = {"tracking": "joint/"}
"""Views of series the sink derives (θ − reference) and the traces they come from."""


def views_with_data(
    plots: Sequence[tuple[str, str]], names: Sequence[str]
) -> list[tuple[str, str]]:
    """The views some trace of the run fills (an elbow pressing a fixed wall has no
    ``environment/`` to plot: no empty view)."""

    def filled(entity: str) -> bool:
        source = DERIVED_VIEWS.get(entity, f"{entity}/")
        return any(name.startswith(source) for name in names)

    return [(title, entity) for title, entity in plots if filled(entity)]


class RerunSink:
    """Writes one run into a recording: a path (a recording of its own, optionally also
    streamed to a viewer: ``spawn``, ``connect``) or a shared :class:`RerunRecording`
    (several runs, one file). ``model`` adds the 3D view of the run's scene; ``plots`` are
    its own recording's views, or their name (:data:`~hydromj.logging.blueprint.VIEWS`: a
    run's ``recording_views``). ``markers`` are points drawn in the 3D view beside the model, each
    ``name: ((x, y, z) trace names, RGB)`` in world coordinates [m] (a ``None`` trace: 0),
    e.g. an arm's task point and its references. ``video`` renders the run offscreen from
    its recorded poses into an H.264 stream beside the plots (:mod:`.video`; it needs
    ``model``)."""

    def __init__(
        self,
        target: Path | str | RerunRecording,
        prefix: str = "",
        model: mujoco.MjModel | None = None,
        spawn: bool = False,
        connect: str | None = None,
        plots: str | Sequence[tuple[str, str]] = PLOTS,
        markers: Mapping[str, tuple[tuple[str | None, str | None, str | None], tuple]] = (),
        video: VideoSettings | None = None,
    ) -> None:
        plots = views(plots)
        if video is not None and model is None:
            raise ValueError("RerunSink: a video needs the run's model")
        self.video = video
        self._frames: _VideoStream | None = None
        self.markers = dict(markers)
        self._own = not isinstance(target, RerunRecording)
        self._target = target
        self.path = (
            target.path if isinstance(target, RerunRecording) else check_writable(Path(target))
        )
        self.prefix = prefix
        self.model = model
        self._viewer = {"spawn": spawn, "connect": connect, "plots": plots, "video": bool(video)}
        self._recording: RerunRecording | None = None

    def open(self, names: Sequence[str], metadata: dict[str, Any]) -> None:
        target = self._target
        if self._own:
            eye = camera_eye(self.model) if self.model is not None else None
            shown = {**self._viewer, "plots": views_with_data(self._viewer["plots"], names)}
            recording = RerunRecording(self.path, (self.prefix,), **shown, eye=eye)
        else:
            recording = target
        assert isinstance(recording, RerunRecording)
        stream = recording.stream
        p = self.prefix
        stream.log(
            join(p, "run/metadata"),
            rr.TextDocument(run_panel(metadata), media_type=rr.MediaType.MARKDOWN),
            static=True,
        )
        self._series = {}
        flat = flat_names(metadata.get("trace_aliases", {}))
        for name in names:
            if name == "time_s" or name.startswith(QPOS_PREFIX):
                continue
            series = series_for(name, flat.get(name))
            self._series[name] = (join(p, series.entity), series.scale)
            stream.log(join(p, series.entity), rr.SeriesLines(names=series.label), static=True)
        self._tracking = tracking_pairs(names)
        for entity in self._tracking:
            stream.log(join(p, entity), rr.SeriesLines(names=TRACKING_LABEL), static=True)
        self._qpos = [n for n in names if n.startswith(QPOS_PREFIX)]
        self._poses = None
        if self.model is not None:
            stream.log(
                join(p, WORLD), rr.Transform3D(translation=recording.next_offset()), static=True
            )
            log_geometry(stream, self.model, p)
            if len(self._qpos) == self.model.nq:
                self._poses = PoseLogger(self.model, p)
                self._poses.send_fixed(stream)
        missing = [t for axes, _ in self.markers.values() for t in axes if t and t not in names]
        if missing:
            raise ValueError(f"RerunSink: marker traces {missing} are not among the run's")
        for name, (_, colour) in self.markers.items():
            entity = join(p, f"{WORLD}/markers/{name}")
            stream.log(entity, rr.Points3D.from_fields(radii=0.008, colors=[colour]), static=True)
        if self.video is not None:
            self._frames = _VideoStream(stream, join(p, VIDEO), self.model, self.video, names)
        self._flushed_at = self._sent_at = time.monotonic()
        self._pending: list[dict[str, np.ndarray]] = []
        self._recording = recording

    def write(self, chunk: dict[str, np.ndarray]) -> None:
        """Take a chunk; send what has gathered every SEND_INTERVAL_S of wall time (a fast
        run's chunks go out several at a time, which costs less per tick), flush every
        FLUSH_INTERVAL_S."""
        if self._recording is None:
            return
        self._pending.append(chunk)
        now = time.monotonic()
        if now - self._sent_at >= SEND_INTERVAL_S:
            self._send()
            self._sent_at = now
        if now - self._flushed_at >= FLUSH_INTERVAL_S:
            self._recording.stream.flush()
            self._flushed_at = now

    def _send(self) -> None:
        if not self._pending or self._recording is None:
            return
        chunk = {k: np.concatenate([c[k] for c in self._pending]) for k in self._pending[0]}
        self._pending = []
        stream = self._recording.stream
        times = rr.TimeColumn(TIMELINE, duration=chunk["time_s"])
        for name, (entity, scale) in self._series.items():
            values = chunk[name] if scale == 1.0 else chunk[name] * scale
            stream.send_columns(entity, indexes=[times], columns=rr.Scalars.columns(scalars=values))
        for entity, (actual, reference) in self._tracking.items():
            stream.send_columns(
                join(self.prefix, entity),
                indexes=[times],
                columns=rr.Scalars.columns(scalars=chunk[actual] - chunk[reference]),
            )
        if self._poses is not None:
            qpos = np.column_stack([chunk[n] for n in self._qpos])
            self._poses.send(stream, times, qpos)
        if self._frames is not None:
            self._frames.send(chunk)
        count = len(chunk["time_s"])
        for name, (axes, _) in self.markers.items():
            positions = np.column_stack([chunk[a] if a else np.zeros(count) for a in axes])
            stream.send_columns(
                join(self.prefix, f"{WORLD}/markers/{name}"),
                indexes=[times],
                columns=rr.Points3D.columns(positions=positions),
            )

    def close(self, result: Result) -> None:
        recording = self._recording
        if recording is None:
            return
        self._send()
        if self._frames is not None:
            self._frames.close()
            self._frames = None
        status = "completed" if result.completed else f"stopped: {result.error}"
        recording.stream.log(join(self.prefix, "run/status"), rr.TextLog(status), static=True)
        recording.stream.flush()
        if self._own:
            recording.close()
        self._recording = None


def log_result(recording: RerunRecording, prefix: str, result: Result, model=None) -> None:
    """Replay a finished :class:`Result` into a shared recording under ``prefix``."""
    sink = recording.sink(prefix, model)
    names = list(result.traces)
    sink.open(names, result.metadata)
    sink.write(result.traces)
    sink.close(result)


class _VideoStream:
    """A run's frames (:class:`~hydromj.logging.video.RunFrames`) encoded as they come and
    logged as H.264 samples on the run's timeline."""

    def __init__(self, stream, entity: str, model, settings: VideoSettings, names) -> None:
        self._frames = RunFrames(model, settings, names)
        self._encoder = H264Encoder(settings)
        self._stream, self._entity = stream, entity
        stream.log(entity, rr.VideoStream(codec=rr.VideoCodec.H264), static=True)

    def send(self, chunk: dict[str, np.ndarray]) -> None:
        for image in self._frames.frames(chunk):
            self._log(self._encoder.encode(image))

    def _log(self, samples) -> None:
        if not samples:
            return
        self._stream.send_columns(
            self._entity,
            indexes=[rr.TimeColumn(TIMELINE, duration=[t for t, _, _ in samples])],
            columns=rr.VideoStream.columns(
                sample=[s for _, s, _ in samples], is_keyframe=[k for _, _, k in samples]
            ),
        )

    def close(self) -> None:
        try:
            self._log(self._encoder.encode(None))
        finally:
            self._frames.close()
