"""A live session: a scene's controller and hydraulics ticking at the wall clock's pace (or a
chosen multiple of it) while a :class:`Screen` shows them and the mouse pushes.

The push is MuJoCo's own perturbation: its spring between the mouse and the body dragged is
evaluated every tick (:meth:`Screen.push`; a spring held over a slow frame flings the body),
written into ``xfrc_applied``, and MuJoCo applies it as a real external force. The plant's
sensors read it as they would a hand: the elbow's torque reading
(:func:`~hydromj.sim.measure.applied_torque`) as a torque on the joint, an arm's wrist
sensor as a wrench on its tool, and the impedance controller yields to it as to a contact.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from typing import Protocol

from hydromj.params import param, validate
from hydromj.sim.recorder import Recorder, Result, Sink
from hydromj.view.live_runs import LiveRun, Push
from hydromj.view.overlay import columns, session_lines

# GLFW's key codes, as MuJoCo's viewer hands them to the key callback.
KEY_SPACE = 32
KEY_RIGHT = 262
KEY_BACKSPACE = 259

TICKING_WALL_S = 0.1
"""At most this much wall-clock time goes to ticking between two frames [s]: a frame that
drew slowly (software rendering) is caught up in the next ticks, but a scene that cannot
tick at the asked rate runs as fast as it can (the overlay says how fast) instead of
falling ever further behind and then racing."""


@dataclasses.dataclass(frozen=True)
class ViewSettings:
    """How a live session runs: its pace, its length, its frame rate."""

    rate: float = param(1.0, "1", 0.01, 100.0, "simulated seconds per wall-clock second")
    duration_s: float = param(
        None, "s", 1e-3, 1e6, "simulated time after which the session ends", optional=True
    )
    frame_rate_hz: float = param(60.0, "1/s", 1.0, 240.0, "frames drawn per wall-clock second")

    def __post_init__(self) -> None:
        validate(self)


class Screen(Protocol):
    """What the session draws on: MuJoCo's viewer (:mod:`hydromj.view.window`) or a test's."""

    def is_running(self) -> bool:
        """False once the user closed it."""

    def sync(self) -> None:
        """Show the data's state now (and apply a reset asked in the viewer's own panel, as
        MuJoCo's viewer does)."""

    def push(self) -> None:
        """Write the mouse's push for the data's state now into its ``xfrc_applied`` (zero
        where none): called every tick, so the drag's spring is evaluated at the plant's
        rate, not held over a frame."""

    def show(self, labels: str, values: str) -> None:
        """The overlay's two columns, a line per quantity."""

    def close(self) -> None: ...


@dataclasses.dataclass(frozen=True)
class SessionReport:
    """What a session did: its recording's result, its ticks in all, the resets asked, its
    peak push by unit (``{"N·m on the joint": ...}`` on the elbow, ``{"N": ..., "N·m": ...}``
    on a machine), the simulated time at its end [s] (from the last reset), its wall-clock
    time [s], whether ``duration_s`` ended it, and where the recording stopped at a reset
    [s] (None: it holds the whole session)."""

    result: Result
    ticks: int
    resets: int
    peak_push: dict[str, float]
    simulated_s: float
    wall_s: float
    timed_out: bool
    recording_stopped_at_s: float | None


class LiveSession:
    """Runs ``live`` (:mod:`hydromj.view.live_runs`) on ``screen``. Keys (:meth:`press`, from
    any thread): space pauses and resumes, → runs one tick while paused, backspace resets
    plant and controller (so does the viewer's own reset, seen as its change of the data).
    ``sinks`` record the ticks up to the first reset (a reset starts the time again at 0)."""

    def __init__(
        self,
        live: LiveRun,
        screen: Screen,
        settings: ViewSettings | None = None,
        sinks: Sequence[Sink] = (),
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.live = live
        self.screen = screen
        self.settings = settings or ViewSettings()
        self.clock = clock
        self.sleep = sleep
        self.paused = False
        self._keys: deque[int] = deque()
        self._lock = threading.Lock()
        self._recorder: Recorder | None = Recorder(live.names, sinks, live.metadata(), keep=False)
        self.row: Sequence[float] = ()  # the last tick's
        self.ticks = 0
        self.resets = 0
        self.recording_stopped_at_s: float | None = None

    def press(self, key: int) -> None:
        """A key pressed in the viewer (its GLFW code): handled before the next frame."""
        with self._lock:
            self._keys.append(key)

    def _record(self, values: Sequence[float]) -> None:
        if self._recorder is not None:
            self._recorder.append(values)

    def tick(self) -> None:
        """One controller tick: the push for the state now, then the run's tick (its row
        recorded)."""
        self.screen.push()
        self.row = self.live.tick(self._record)
        self.ticks += 1

    def reset(self) -> None:
        """Plant and controller back to the start; the recording, if any, ends here."""
        if self._recorder is not None:
            self.recording_stopped_at_s = self.live.data.time
            self._recorder.close(self._recorder.result(self.live.name))
            self._recorder = None
        self.live.reset()
        self.resets += 1
        self.row = ()

    def _show(self, rate: float) -> Push:
        """The overlay for the last tick; the push now."""
        push = self.live.push()
        status = "paused" if self.paused else "running"
        lines = session_lines(self.live.data.time, status, rate)
        if self.row:
            lines += self.live.lines(dict(zip(self.live.names, self.row, strict=True)), push)
        self.screen.show(*columns(lines))
        return push

    def run(self) -> SessionReport:
        """Until the screen closes or ``duration_s`` of simulated time has run; a failure
        (a diverging plant) closes the recording with every tick so far and re-raises,
        carrying it as ``exc.result``."""
        live, screen, settings = self.live, self.screen, self.settings
        d = live.data
        period = live.period_s
        frame = 1.0 / settings.frame_rate_hz
        live.reset()
        peak_push = {unit: 0.0 for unit, _ in live.push()}
        timed_out = False
        error: BaseException | None = None
        first_wall = wall0 = self.clock()
        sim0 = d.time
        paces: deque[tuple[float, float]] = deque(maxlen=max(2, round(settings.frame_rate_hz)))
        try:
            while screen.is_running():
                started = self.clock()
                with self._lock:
                    keys, self._keys = list(self._keys), deque()
                stepped = False
                for key in keys:
                    if key == KEY_SPACE:
                        self.paused = not self.paused
                    elif key == KEY_RIGHT and self.paused:
                        stepped = True
                if KEY_BACKSPACE in keys:
                    self.reset()
                    paces.clear()
                if self.paused or KEY_BACKSPACE in keys:
                    wall0, sim0 = started, d.time  # the pace starts again from here
                    if stepped:
                        self.tick()
                else:
                    target = sim0 + settings.rate * (started - wall0)
                    due = max(0, math.floor((target - d.time) / period + 0.5))
                    if settings.duration_s is not None:  # end on its last tick exactly
                        left = round((settings.duration_s - d.time) / period)
                        due = min(due, max(0, left))
                    ran = 0
                    while ran < due and self.clock() - started < TICKING_WALL_S:
                        self.tick()
                        ran += 1
                    if ran < due:  # behind the asked pace: run on from here
                        wall0, sim0 = self.clock(), d.time
                paces.append((started, d.time))
                duration = settings.duration_s
                if duration is not None and d.time >= duration - 0.5 * period:
                    timed_out = True
                    break
                (w0, t0), (w1, t1) = paces[0], paces[-1]
                rate = (t1 - t0) / (w1 - w0) if w1 > w0 and not self.paused else 0.0
                for unit, value in self._show(rate):
                    peak_push[unit] = max(peak_push[unit], abs(value))
                before_time, before_act = d.time, d.act.copy()
                screen.sync()
                if d.time != before_time or not (d.act == before_act).all():
                    self.reset()  # the viewer reset the data itself: the whole plant follows
                    paces.clear()
                    wall0, sim0 = self.clock(), d.time
                self.sleep(max(0.0, frame - (self.clock() - started)))
        except BaseException as exc:
            error = exc
            raise
        finally:
            result = Result(live.name, {}, live.metadata(), ticks=self.ticks)
            if self._recorder is not None:
                message = None if error is None else (str(error) or type(error).__name__)
                result = self._recorder.result(live.name, message)
                self._recorder.close(result)
                self._recorder = None
            if error is not None:
                error.result = result  # type: ignore[attr-defined]
            screen.close()
        return SessionReport(
            result=result,
            ticks=self.ticks,
            resets=self.resets,
            peak_push=peak_push,
            simulated_s=d.time,
            wall_s=self.clock() - first_wall,
            timed_out=timed_out,
            recording_stopped_at_s=self.recording_stopped_at_s,
        )
