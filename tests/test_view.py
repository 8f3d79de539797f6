"""Watching a scene live (hydromj.view): the mouse's push read as a torque on the joint and
yielded to as the impedance asks, the pace, pause, one tick and reset, a failing session's
recording kept, the refusals in one line, and MuJoCo's real viewer on a virtual display."""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import sys
import time

import mujoco
import numpy as np
import pytest

from hydromj import read_traces
from hydromj.arm_spec import ArmSpec
from hydromj.cli import main
from hydromj.errors import ParameterError
from hydromj.hydraulics.layout import CHAMBER1_PRESSURE
from hydromj.logging import NpzSink
from hydromj.machine_spec import MachineSpec
from hydromj.sim.arm_run import pose_trace, wrench_trace
from hydromj.sim.measure import applied_torque
from hydromj.spec import RunSpec
from hydromj.view import ElbowLive, LiveSession, MachineLive, ViewSettings
from hydromj.view.overlay import columns, elbow_lines, machine_lines, session_lines
from hydromj.view.session import KEY_BACKSPACE, KEY_RIGHT, KEY_SPACE, TICKING_WALL_S

FRAME_S = 1.0 / 60.0


class FakeClock:
    """Wall-clock time that passes only when the session sleeps (the pace is then exact), and
    by ``per_read`` [s] at each reading (a slow machine: the session reads it once a tick)."""

    def __init__(self, per_read: float = 0.0) -> None:
        self.now = 100.0
        self.per_read = per_read

    def __call__(self) -> float:
        self.now += self.per_read
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


class FakeScreen:
    """A screen of ``frames`` frames; ``actions[k]`` runs at the k-th sync (a key, the
    viewer's own reset), ``every`` at each sync, ``pusher`` at each tick (a push)."""

    def __init__(self, frames: int, actions=None, every=None) -> None:
        self.frames, self.actions, self.every = frames, dict(actions or {}), every
        self.pusher = None
        self.synced = 0
        self.shown: list[tuple[str, str]] = []
        self.closed = False
        self.times: list[float] = []

    def is_running(self) -> bool:
        return self.synced < self.frames

    def sync(self) -> None:
        if self.every is not None:
            self.every()
        if self.synced in self.actions:
            self.actions[self.synced]()
        self.synced += 1

    def push(self) -> None:
        if self.pusher is not None:
            self.pusher()

    def show(self, labels: str, values: str) -> None:
        self.shown.append((labels, values))

    def close(self) -> None:
        self.closed = True


def _session(scene: str, screen, settings=None, sinks=(), clock=None):
    clock = clock or FakeClock()
    sim = RunSpec(scene=scene).build()
    session = LiveSession(ElbowLive(sim), screen, settings, sinks, clock=clock, sleep=clock.sleep)
    return sim, session


def _horizontal_push(sim, force_n: float):
    link = sim.model.body("link").id

    def push() -> None:
        sim.data.xfrc_applied[link] = [force_n, 0.0, 0.0, 0.0, 0.0, 0.0]

    return push


def test_a_push_is_read_as_its_torque_about_the_hinge():
    """A force on the link's centre of mass reads as ``axis · (r × F)`` about the hinge, to
    rounding; a torque applied to the link, as its component on the axis."""
    sim = RunSpec(scene="free_space").build()
    with sim:
        m, d = sim.model, sim.data
        d.qpos[sim.scene.elbow_qpos_adr] = 0.4
        mujoco.mj_forward(m, d)
        link = m.body("link").id
        joint = m.dof_jntid[sim.scene.elbow_dof_adr]
        axis, anchor = d.xaxis[joint], d.xanchor[joint]
        force, torque = np.array([3.0, -1.0, 2.0]), np.array([0.5, 0.7, -0.2])
        d.xfrc_applied[link] = [*force, 0, 0, 0]
        expected = axis @ np.cross(d.xipos[link] - anchor, force)
        assert abs(expected) > 0.1
        assert applied_torque(m, d, sim.scene.elbow_dof_adr) == pytest.approx(expected, 1e-12)
        assert sim.measure().contact_torque_nm == pytest.approx(expected, 1e-12)
        d.xfrc_applied[link] = [0, 0, 0, *torque]
        assert applied_torque(m, d, sim.scene.elbow_dof_adr) == pytest.approx(axis @ torque, 1e-12)
        d.xfrc_applied[:] = 0.0
        assert applied_torque(m, d, sim.scene.elbow_dof_adr) == 0.0
        assert sim.loop_refusal() is None


def test_the_link_yields_to_a_push_as_its_impedance_asks(tmp_path):
    """A steady 20 N push across the link from 1 s on, as the viewer's drag applies it: the
    controller reads it as τ_e and the impedance filter settles at ``θ_I − θ_d = K_f τ_e /
    K_d`` (eq. 19 at rest; its slow pole is 7 1/s, so 3 s later it is settled to e⁻²¹).
    Bound 1e-4 relative: what is left is the link still creeping as the push's lever turns."""
    frames = round(4.0 / FRAME_S) + 10  # more than the duration needs: it ends the session
    out = tmp_path / "push.npz"
    screen = FakeScreen(frames)
    sim, session = _session("free_space", screen, ViewSettings(duration_s=4.0), [NpzSink(out)])
    push = _horizontal_push(sim, 20.0)
    screen.pusher = lambda: push() if sim.data.time >= 1.0 - 1e-9 else None
    with sim:
        report = session.run()
    assert report.timed_out and report.ticks == 4000 and report.resets == 0
    traces = read_traces(out)
    impedance = sim.controller.impedance
    tau = traces["contact_torque_nm"][-1]
    deflection = traces["theta_imp_rad"][-1] - traces["theta_des_rad"][-1]
    assert abs(tau) > 1.0
    assert deflection == pytest.approx(
        impedance.torque_gain * tau / impedance.stiffness_nm_rad, 1e-4
    )
    # The link holds within the valve's hysteresis dead band, i_h / K_p = 1.43 mrad, as it
    # does unpushed (measured 1.36 mrad pushed, 1.43 unpushed); bound 10 % over the band.
    band = sim.params.hysteresis_half_width_a / sim.controller.gains.kp_a_per_rad
    assert abs(traces["theta_rad"][-1] - traces["theta_imp_rad"][-1]) < 1.1 * band
    # the session's peak push, read at its frames, is the traces' (the push is all of τ_e)
    peak = report.peak_push["N·m on the joint"]
    assert peak == pytest.approx(np.abs(traces["contact_torque_nm"]).max(), 1e-3)
    before = traces["time_s"] < 1.0 - 1e-9
    assert np.abs(traces["contact_torque_nm"][before]).max() == 0.0


@pytest.mark.parametrize("rate", [1.0, 2.5])
def test_the_session_keeps_the_asked_pace(rate):
    """On a clock that passes only while the session sleeps, simulated time is ``rate`` times
    the wall clock's to one tick."""
    screen = FakeScreen(120)
    sim, session = _session("free_space", screen, ViewSettings(rate=rate))
    with sim:
        report = session.run()
    wall = report.wall_s
    assert wall == pytest.approx(120 * FRAME_S, 1e-9)
    assert abs(report.simulated_s - rate * (wall - FRAME_S)) <= 1.5e-3
    labels, values = screen.shown[-1]
    assert dict(zip(labels.split("\n"), values.split("\n"), strict=True))["speed"] == (
        f"{rate:.2f} x real time"
    )


def test_a_scene_too_slow_for_the_pace_runs_as_fast_as_it_can():
    """Ticks that cost 2 ms of wall time each (half real time at 1 kHz): the session runs at
    what it can, a frame's ticking held to TICKING_WALL_S, and does not race to catch up."""
    screen = FakeScreen(100)
    clock = FakeClock(per_read=2e-3)
    sim, session = _session("free_space", screen, clock=clock)
    screen.every = lambda: screen.times.append(sim.data.time)
    with sim:
        report = session.run()
    assert 0.4 < report.simulated_s / report.wall_s < 0.5
    most = (TICKING_WALL_S / 2e-3 + 1) * sim.plant.period_s  # a frame's ticks at most [s]
    assert np.diff(screen.times).max() <= most + 1e-9
    labels, values = screen.shown[-1]
    speed = dict(zip(labels.split("\n"), values.split("\n"), strict=True))["speed"]
    assert 0.4 < float(speed.split()[0]) < 0.5


@pytest.mark.parametrize("scene", ["boom_free_space", "arm_reach"])
def test_a_machines_reset_repeats_its_start(scene):
    """A circuit's servo run and an arm's impedance run, reset: the same rows to the bit as
    when built and started, then again after a second reset (plant, hold against gravity,
    filters, warm start)."""
    spec = ArmSpec(scene=scene) if scene.startswith("arm") else MachineSpec(scene=scene)
    run = spec.build()
    live = MachineLive(run)
    try:
        rows = []
        for reset in (False, True, True):
            live.reset() if reset else run.start()
            kept: list = []
            for _ in range(300):
                live.tick(kept.append)
            rows.append(np.array(kept))
    finally:
        run.plant.close()
    np.testing.assert_array_equal(rows[0], rows[1])
    np.testing.assert_array_equal(rows[1], rows[2])
    assert np.ptp(rows[0][:, 0]) > 0.29  # 0.3 s of ticks


def test_the_arm_reads_a_push_on_its_tool_and_yields_as_its_impedance_asks(tmp_path):
    """The arm going round its square in task space, its tool pushed by (-10, 0, 5) N from 1 s
    on, as the viewer's drag would: the wrist sensor's wrench from outside is the push (to
    1e-3 N; measured 2e-5: what is left of the tool's own inertia), and the impedance path
    settles at ``x_I − x_d = K_f F / K_d`` on both axes (to 1e-4 relative; measured 1e-6)."""
    out = tmp_path / "arm.npz"
    run = ArmSpec(scene="arm_reach").build()
    live = MachineLive(run)
    screen, clock = FakeScreen(round(3.0 / FRAME_S) + 10), FakeClock()
    tool, force = run.arm.tool_body, np.array([-10.0, 0.0, 5.0])

    def push() -> None:
        live.data.xfrc_applied[:] = 0.0
        if live.data.time >= 1.0 - 1e-9:
            live.data.xfrc_applied[tool, :3] = force

    screen.pusher = push
    settings = ViewSettings(duration_s=3.0)
    session = LiveSession(live, screen, settings, [NpzSink(out)], clock=clock, sleep=clock.sleep)
    try:
        report = session.run()
    finally:
        run.plant.close()
    assert report.timed_out
    assert report.peak_push == {"N": pytest.approx(np.linalg.norm(force), 1e-12), "N·m": 0.0}
    traces = np.load(out)
    pushed = traces["time_s"] > 1.05
    impedance = run.controller.task_impedance
    for axis, applied in (("x", force[0]), ("z", force[2])):
        wrench = traces[wrench_trace(axis)]
        assert np.abs(wrench[pushed] - applied).max() < 1e-3
        assert np.abs(wrench[traces["time_s"] < 1.0 - 1e-9]).max() < 1e-3
        settled = (
            traces[pose_trace(axis, "impedance")][-1] - traces[pose_trace(axis, "desired")][-1]
        )
        expected = impedance.force_gain * applied / impedance.stiffness_n_m
        assert settled == pytest.approx(expected, 1e-4)


def test_pause_one_tick_and_reset(tmp_path):
    """Space stops the time, → then runs exactly one tick, space runs again; backspace puts
    plant and controller back at the start, and the recording ends there."""
    out = tmp_path / "keys.npz"
    screen = FakeScreen(60)
    sim, session = _session("torsional_wall", screen, sinks=[NpzSink(out)])
    screen.actions = {
        10: lambda: session.press(KEY_SPACE),
        20: lambda: session.press(KEY_RIGHT),
        30: lambda: session.press(KEY_SPACE),
        40: lambda: session.press(KEY_BACKSPACE),
    }
    screen.every = lambda: screen.times.append(sim.data.time)
    with sim:
        report = session.run()
        times = screen.times
        period = sim.plant.period_s
        assert times[12] == times[20] and times[21] == pytest.approx(times[20] + period)
        assert times[21] == times[30] and times[32] > times[31] > times[30]
        assert times[42] < 3 * FRAME_S  # after the reset: a couple of frames of time again
        assert report.resets == 1 and report.recording_stopped_at_s == pytest.approx(times[40])
    traces = np.load(out)
    assert traces["time_s"][-1] == pytest.approx(times[40] - period)
    assert report.ticks == len(traces["time_s"]) + round(times[-1] / period)


def test_the_viewers_own_reset_resets_the_whole_plant():
    """MuJoCo's viewer resets the data itself (its Reset button): its activations then read
    zero pressure. The session notices and resets plant and controller properly: the
    activation right after is the start's, to the bit."""
    screen = FakeScreen(40)
    sim, session = _session("free_space", screen)
    screen.actions = {20: lambda: mujoco.mj_resetData(sim.model, sim.data)}
    after: list[np.ndarray] = []
    reset = session.live.reset

    def watched_reset() -> None:
        reset()
        after.append(sim.data.act.copy())

    session.live.reset = watched_reset
    with sim:
        report = session.run()
        assert report.resets == 1 and len(after) == 2  # the start's, and the one noticed
        assert sim.data.time < 20 * FRAME_S
    np.testing.assert_array_equal(after[1], after[0])
    assert after[0][sim.actuator.act_adr + CHAMBER1_PRESSURE] > 1e6  # not MuJoCo's zeros


def test_an_interrupted_session_keeps_its_recording(tmp_path):
    """Ctrl-C in the middle: the recording holds every tick so far, the error carries it."""
    out = tmp_path / "stopped.npz"
    screen = FakeScreen(100)
    sim, session = _session("free_space", screen, sinks=[NpzSink(out)])

    def interrupt() -> None:
        raise KeyboardInterrupt

    screen.actions = {30: interrupt}
    with sim, pytest.raises(KeyboardInterrupt) as info:
        session.run()
    traces = np.load(out)
    assert len(traces["time_s"]) == len(info.value.result) > 400
    assert screen.closed


def _shown(lines) -> dict[str, str]:
    labels, values = columns(lines)
    assert (labels + values).isascii()  # the viewer's font draws ASCII only
    return dict(zip(labels.split("\n"), values.split("\n"), strict=True))


def test_the_overlay_shows_the_numbers_in_its_units():
    row = {
        "time_s": 1.25,
        "theta_rad": 0.1,
        "theta_imp_rad": 0.12,
        "current_a": -0.25,
        "p1_pa": 12.5e6,
        "p2_pa": 8e6,
        "load_pressure_pa": 4.5e6,
        "contact_torque_nm": -3.0,
    }
    shown = _shown(session_lines(1.25, "paused", 0.0) + elbow_lines(row, 1.5))
    assert shown["P1 / P2"] == "125.0 / 80.0 bar"
    assert shown["load pressure"] == "+45.0 bar"
    assert shown["theta_I"] == "+0.1200 rad"
    assert shown["of it, the push"] == "+1.50 N m"
    assert shown["time"] == "1.250 s, paused"
    machine = [
        ("boom", "cylinder", 0.25, 0.2625, 12e6, 3.5e6, 0.4, -1.5e3),
        ("wrist", "vane", 0.5, 0.25, 10e6, 9e6, -0.1, 12.5),
    ]
    shown = _shown(machine_lines(machine, 20e6, (0.6, 0.8, -10.0, 2.5), 10.0, 0.5))
    assert shown["pushed from outside"] == "10.0 N, 0.50 N m"
    assert shown["boom"] == "250.0 mm (ref 262.5), -1500 N, +0.400 A"
    assert shown["wrist"] == "500.0 mrad (ref 250.0), +12.5 N m, -0.100 A"
    assert shown["supply"] == "200.0 bar"
    assert shown["wrench from outside"] == "F_x -10.00 N, F_z +2.50 N"


def test_bad_view_settings_are_named():
    with pytest.raises(ParameterError, match="rate"):
        ViewSettings(rate=0.0)
    with pytest.raises(ParameterError, match="duration_s"):
        ViewSettings(duration_s=-1.0)


def test_view_without_a_display_is_one_line(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", "free_space", "--duration", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "DISPLAY is unset" in err and "xvfb-run" in err


def test_view_refuses_a_bad_rate_and_a_circuits_controller_in_one_line(monkeypatch, capsys):
    monkeypatch.setenv("DISPLAY", ":12345")
    assert main(["view", "boom_ground", "--controller", "pd"]) == 2
    assert "hydraulic circuit" in capsys.readouterr().err
    assert main(["view", "free_space", "--rate", "1000"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ViewSettings.rate" in err


# MuJoCo's own viewer on a virtual display ---------------------------------------------------
def _tool(name: str) -> str | None:
    """The path of a program the viewer test needs; in CI (HYDROMJ_CI set by .ci/run) a
    missing one fails the test instead of skipping it."""
    path = shutil.which(name)
    if path is None:
        why = f"{name} is not installed (Debian: apt-get install xvfb x11-apps xdotool)"
        if os.environ.get("HYDROMJ_CI"):
            pytest.fail(f"CI must run the viewer test: {why}")
        pytest.skip(why)
    return path


def read_xwd(data: bytes) -> np.ndarray:
    """An ``xwd`` screen dump (ZPixmap, 24 or 32 bits a pixel) as RGB, height × width × 3."""
    header = struct.unpack(">25I", data[:100])
    header_size, width, height = header[0], header[4], header[5]
    byte_order, bits_per_pixel, bytes_per_line, colours = (
        header[7],
        header[11],
        header[12],
        header[19],
    )
    start = header_size + 12 * colours
    pixels = np.frombuffer(data[start : start + bytes_per_line * height], np.uint8)
    size = bits_per_pixel // 8
    pixels = pixels.reshape(height, bytes_per_line)[:, : width * size].reshape(height, width, size)
    return (
        pixels[..., [2, 1, 0]] if byte_order == 0 else pixels[..., [size - 3, size - 2, size - 1]]
    )


@pytest.fixture
def virtual_display():
    """An Xvfb display with GLX (Mesa's llvmpipe renders the viewer); its name."""
    xvfb = _tool("Xvfb")
    _tool("xwd")
    server, name = _start_xvfb(xvfb)
    try:
        yield name
    finally:
        server.terminate()
        server.wait(10)


def _start_xvfb(xvfb: str) -> tuple[subprocess.Popen, str]:
    """An Xvfb server on the first free display number of this pytest worker's own range
    (from :97, twenty a worker: two workers checking one free number at once would both take
    it, and one's server would fail after the other's socket made it look up) and its
    display's name; a number something else took first is passed over."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw")
    first = 97 + 20 * (int(worker) if worker.isdigit() else 0)
    for number in range(first, first + 20):
        if os.path.exists(f"/tmp/.X11-unix/X{number}"):
            continue
        name = f":{number}"
        server = subprocess.Popen(
            [xvfb, name, "-screen", "0", "1280x800x24", "+extension", "GLX", "-nolisten", "tcp"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        deadline = time.monotonic() + 10.0
        while server.poll() is None and not os.path.exists(f"/tmp/.X11-unix/X{number}"):
            if time.monotonic() > deadline:
                server.terminate()
                pytest.fail(f"Xvfb {name} did not start in 10 s")
            time.sleep(0.05)
        if server.poll() is None:
            return server, name
    pytest.fail(f"Xvfb found no free display from :{first} to :{first + 19}")


def _screenshot(display: str) -> np.ndarray | None:
    dump = subprocess.run(["xwd", "-root", "-silent", "-display", display], capture_output=True)
    return read_xwd(dump.stdout) if dump.returncode == 0 and dump.stdout else None


def _forearm(shot: np.ndarray) -> np.ndarray:
    """Where the forearm's blue-grey (rgba 0.7 0.7 0.75) is lit: red and green alike, blue
    5-25 above them, red over 110 (the floor's darker checker is alike in hue). The viewer's
    panels and text are neutral greys and reds (measured: about 1200 such pixels at
    1280x800, all on the link)."""
    rgb = shot.astype(int)
    red, green, blue = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (abs(red - green) <= 3) & (blue - red >= 5) & (blue - red <= 25) & (red > 110)


def _view(display: str, seconds: float, *more: str, scene: str = "free_space") -> subprocess.Popen:
    env = {**os.environ, "DISPLAY": display}
    env.pop("MUJOCO_GL", None)
    command = [sys.executable, "-m", "hydromj", "view", scene, "--duration", str(seconds)]
    command += more
    return subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def watched_view(
    display: str, seconds: float, scene: str = "free_space", more: tuple[str, ...] = ()
) -> list[np.ndarray]:
    """``hydromj view SCENE --duration SECONDS`` (and ``more`` arguments) on ``display``,
    screenshots taken while it runs (every 0.25 s, at most 80); it must exit 0 by its
    duration. The lit screenshots (more than 5 % of the pixels brighter than 60)."""
    view = _view(display, seconds, *more, scene=scene)
    shots = []
    while view.poll() is None and len(shots) < 80:
        time.sleep(0.25)
        shot = _screenshot(display)
        if shot is not None:
            shots.append(shot)
    out, err = view.communicate(timeout=120)
    assert view.returncode == 0, err.decode()
    assert "ended by its duration" in out.decode()
    lit = [s for s in shots if (s.max(axis=2) > 60).mean() > 0.05]
    assert lit, f"{len(shots)} screenshots, all blank"
    return lit


def test_view_in_mujocos_viewer_under_xvfb(virtual_display):
    """``hydromj view --duration 2`` on a virtual display: it exits 0 on its own, and a
    screenshot taken while it runs shows the link (not a blank screen)."""
    lit = watched_view(virtual_display, 2.0)
    assert _forearm(lit[-1]).sum() > 500


def test_a_mouse_drag_in_the_viewer_pushes_the_link(virtual_display):
    """The user's gesture, by xdotool: double-click the link where a screenshot shows it,
    then ctrl + right-drag 60 px. MuJoCo's viewer turns the drag into a force on the link,
    the session reads it as a torque on the joint: the report's peak push is not zero
    (measured 15-18 N·m). The run stays whole: with the drag's spring held over a frame, as
    MuJoCo's viewer applies it, the same gesture flung the link until the plant diverged."""
    xdotool = _tool("xdotool")
    view = _view(virtual_display, 8.0, "--set", "trajectory.amplitude_rad=0")  # held still
    deadline = time.monotonic() + 40.0
    where = last = None
    while view.poll() is None and where is None and time.monotonic() < deadline:
        shot = _screenshot(virtual_display)
        if shot is not None and _forearm(shot).sum() > 500:
            ys, xs = np.nonzero(_forearm(shot))
            now = int(np.median(xs)), int(np.median(ys))
            if last is not None and max(abs(now[0] - last[0]), abs(now[1] - last[1])) <= 2:
                where = now  # two screenshots agree: the viewer's camera is set, the link still
            last = now
        time.sleep(0.3)
    assert where is not None, "the link never showed still"
    x, y = where
    env = {**os.environ, "DISPLAY": virtual_display}
    gestures = [
        ["mousemove", str(x), str(y), "click", "1"],
        ["click", "--repeat", "2", "--delay", "80", "1"],
        ["keydown", "ctrl", "mousedown", "3"],
        ["mousemove", str(x + 30), str(y)],
        ["mousemove", str(x + 60), str(y)],
        ["mouseup", "3", "keyup", "ctrl"],
    ]
    for gesture in gestures:
        subprocess.run([xdotool, *gesture], env=env, check=True)
        time.sleep(0.4)
    out, err = view.communicate(timeout=60)
    assert view.returncode == 0, err.decode()
    peak = float(out.decode().split("push       peak ")[1].split()[0])
    assert peak > 1.0, out.decode()
