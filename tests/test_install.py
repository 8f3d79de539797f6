"""The package as a user gets it: a wheel installed into a fresh virtual environment runs
from an empty folder (scenes and models inside it), numba's first compile says what it is
doing, and an interrupt during that compile is honoured."""

import os
import signal
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from tests.utils import default_signals

ROOT = Path(__file__).resolve().parents[1]
NOTICE = "hydromj: compiling the fast path with numba"


def run(argv, cwd, timeout=600, **kwargs):
    return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=timeout, **kwargs)


def test_the_wheel_runs_from_an_empty_folder(tmp_path):
    built = run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(ROOT)],
        ROOT,
    )
    assert built.returncode == 0, built.stderr
    (wheel,) = tmp_path.glob("hydromj-*.whl")
    shipped = set(zipfile.ZipFile(wheel).namelist())
    for folder in ("scenes", "models"):
        for path in (ROOT / folder).rglob("*"):
            if path.is_file():
                assert f"hydromj/{path.relative_to(ROOT)}" in shipped, path
    assert any(name.startswith("hydromj/paper/specs/") for name in shipped)
    for source in (ROOT / "hydromj").rglob("*.py"):  # every module of every package
        assert f"{source.relative_to(ROOT).as_posix()}" in shipped, source
    venv = tmp_path / "venv"
    assert run([sys.executable, "-m", "venv", str(venv)], tmp_path).returncode == 0
    pip = run([str(venv / "bin" / "pip"), "install", "-q", str(wheel)], tmp_path)
    assert pip.returncode == 0, pip.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    tool = str(venv / "bin" / "hydromj")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")}
    scenes = run([tool, "scenes"], empty, env=env)
    assert scenes.returncode == 0 and "torsional_wall" in scenes.stdout, scenes.stderr
    first = run([tool, "run", "--duration", "0.2"], empty, env=env)
    assert first.returncode == 0, first.stderr
    assert "written    runs/torsional_wall.rrd" in first.stdout
    assert (empty / "runs" / "torsional_wall.rrd").stat().st_size > 0
    # A fresh install compiles once and says so in one line; the next run loads the cache.
    assert first.stderr.strip().splitlines() == [
        "hydromj: compiling the fast path with numba (once, about 10 s; then cached)"
    ]
    second = run([tool, "run", "--duration", "0.2", "--set", "feedback.kp_a_per_rad=6"], empty)
    assert second.returncode == 0 and second.stderr == "", second.stderr
    # The arm's compiled loop and path check compile on its first run: said once, then cached.
    arm = [tool, "run", "arm_reach", "--duration", "0.1"]
    first_arm = run(arm, empty, env=env)
    assert first_arm.returncode == 0 and "compiled loop" in first_arm.stdout, first_arm.stderr
    assert first_arm.stderr.strip().splitlines() == [
        "hydromj: compiling the fast path with numba (once, about 10 s; then cached)"
    ]
    second_arm = run(arm, empty, env=env)
    assert second_arm.returncode == 0 and second_arm.stderr == "", second_arm.stderr


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupt_during_the_first_compile_is_honoured(tmp_path, sig):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))  # a cold cache
    argv = [sys.executable, "-m", "hydromj.cli", "run", "--duration", "5"]
    argv += ["--out", str(tmp_path / "r.rrd")]
    proc = subprocess.Popen(
        argv,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=tmp_path,
        preexec_fn=default_signals,
    )
    first = proc.stderr.readline()  # the notice: the compile is under way
    assert first.startswith(NOTICE), first
    proc.send_signal(sig)
    rest = proc.stderr.read()
    assert proc.wait(timeout=300) == 130, rest
    assert rest.strip().splitlines() == ["hydromj: interrupted"], rest
