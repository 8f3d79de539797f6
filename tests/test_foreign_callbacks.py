"""MuJoCo's actuator callbacks are process-global: hydromj's must serve its own hydraulic
actuators and leave everyone else's as they were (chained to the callbacks installed before,
or MuJoCo's answer without any), and come back when something clears them. Each case runs in
a fresh process, where the callbacks start as the user left them."""

from __future__ import annotations

import os
import subprocess
import sys

PRELUDE = """
import ctypes, hashlib
import mujoco
from hydromj import RunSpec

FOREIGN = (
    '<mujoco><worldbody><body><joint name="a"/><geom size=".1" pos="0 0 -.3"/></body>'
    '</worldbody><actuator><general joint="a" dyntype="user" gaintype="user" '
    'biastype="user" actdim="{actdim}" dynprm="0.5 2"/></actuator></mujoco>'
)

TARGET = [0]  # the user's model: calls on it are counted (compiles call callbacks too)
KEPT = []  # every user model stays alive, so no other model takes its address

def trajectory(actdim):
    m = mujoco.MjModel.from_xml_string(FOREIGN.format(actdim=actdim))
    TARGET[0] = m._address
    KEPT.append(m)
    d = mujoco.MjData(m)
    d.qpos[0] = 0.3
    d.ctrl[0] = 0.7
    rows = []
    for _ in range(50):
        mujoco.mj_step(m, d)
        rows.append(d.qpos.tobytes() + d.qvel.tobytes() + d.act.tobytes())
    warned = d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
    return hashlib.sha256(b"".join(rows)).hexdigest(), warned

def our_run():
    result = RunSpec().with_changes({"run.duration_s": 0.05}).build().run()
    return result.completed, result.error, float(result["theta_rad"][-1])
"""

NO_CALLBACKS = (
    PRELUDE
    + """
before = [trajectory(1), trajectory(3)]
ours = our_run()
after = [trajectory(1), trajectory(3)]
print("same", before == after, "warned", [w for _, w in after], "ours", ours[:2])
"""
)

USER_CALLBACKS = (
    PRELUDE
    + """
CB = ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int)
calls = {"dyn": 0, "gain": 0, "bias": 0}
def count(name, value):
    def callback(m, d, i):
        calls[name] += m == TARGET[0]
        return value
    return CB(callback)
dyn, gain, bias = count("dyn", 0.25), count("gain", 2.0), count("bias", -0.5)
mujoco.set_mjcb_act_dyn(dyn); mujoco.set_mjcb_act_gain(gain); mujoco.set_mjcb_act_bias(bias)
before = trajectory(1)
counted = dict(calls)
alone = our_run()
after = trajectory(1)
print("same", before == after, "called", [calls[k] == 2 * counted[k] > 0 for k in calls])
print("ours", alone[:2])
"""
)

PYTHON_CALLBACK = (
    PRELUDE
    + """
mujoco.set_mjcb_act_dyn(lambda m, d, i: 0.0)
try:
    our_run()
except Exception as exc:
    print(type(exc).__name__, exc)
"""
)

CLEARED = (
    PRELUDE
    + """
first = our_run()
mujoco.set_mjcb_act_dyn(None); mujoco.set_mjcb_act_gain(None); mujoco.set_mjcb_act_bias(None)
second = our_run()
sim = RunSpec().with_changes({"run.duration_s": 0.05}).build()
sim.run(); mujoco.set_mjcb_act_bias(None)
print("runs", first == second, "resumed", sim.run(resume=True).completed)
"""
)

UNSERVED = (
    PRELUDE
    + """
from hydromj.sim.scene import load_scene
our_run()  # the callbacks are in
scene = load_scene("torsional_wall")  # compiled, served by no simulation
d = mujoco.MjData(scene.model)
mujoco.mj_step(scene.model, d)
print("warned", d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0)
"""
)


def _run(script: str) -> str:
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, (proc.returncode, proc.stderr)
    return proc.stdout


def test_foreign_user_actuators_step_as_if_hydromj_were_not_there():
    """Before: after one Simulation every other model's user actuators got NaN (MuJoCo warned
    of a bad acceleration) for the rest of the process. Now a foreign model's trajectory,
    activations of one and of three, is bit-identical before and after."""
    out = _run(NO_CALLBACKS)
    assert "same True warned [0, 0] ours (True, None)" in out, out


def test_a_users_native_callbacks_keep_serving_their_actuators():
    """Before: a user's own mjcb_act_* installed earlier were overwritten without a word. Now
    hydromj chains to them for every actuator that is not its own: their model steps
    bit-identically, each callback is called as often again, and our run is unchanged."""
    out = _run(USER_CALLBACKS)
    assert "same True called [True, True, True]" in out, out
    assert "ours (True, None)" in out, out


def test_a_python_callback_it_cannot_chain_is_refused_by_name():
    """It cannot be chained from native code (and MuJoCo calls it on every model compiled):
    refused in one line naming it and what to install instead."""
    out = _run(PYTHON_CALLBACK)
    assert "Error" in out and "mjcb_act_dyn" in out and "ctypes CFUNCTYPE" in out, out


def test_cleared_callbacks_are_installed_again():
    """Before: once anything cleared ours, every later build failed. Now the next build, and
    the next tick of a running simulation, install them again; the runs are unchanged."""
    out = _run(CLEARED)
    assert "runs True resumed True" in out, out


def test_a_hydraulic_actuator_no_simulation_serves_fails_loudly():
    """A scene's compiled model stepped by hand, with no simulation serving it, gets NaN and
    a warning (the callback's own: MuJoCo 4.2 freezes a NaN in silence behind a friction
    row), never the default of a foreign actuator (a torque of act[8])."""
    assert "warned True" in _run(UNSERVED)


TIMER = (
    PRELUDE
    + """
from hydromj.bridge.hub import _c_global
def timed_trajectory():
    m = mujoco.MjModel.from_xml_string(FOREIGN.format(actdim=1)); KEPT.append(m)
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, 20)
    return d.timer[mujoco.mjtTimer.mjTIMER_STEP].duration > 0
before = timed_trajectory(), _c_global("mjcb_time") is not None
result = our_run()
after = timed_trajectory(), _c_global("mjcb_time") is not None
print("before", before, "after", after, "ours", result[0])
"""
)


def test_the_wheels_profiling_timer_is_cleared_unless_kept_or_the_users():
    """MuJoCo's wheel installs a timer callback in C that times every step's stages (0.5 µs
    of a 5 µs hydraulic step); the hub clears it, keeps it with HYDROMJ_MUJOCO_TIMER=1, and
    never touches one the user set through the bindings."""
    assert "before (True, True) after (False, False) ours True" in _run(TIMER)
    kept = subprocess.run(
        [sys.executable, "-c", TIMER],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "HYDROMJ_MUJOCO_TIMER": "1"},
    )
    assert "before (True, True) after (True, True) ours True" in kept.stdout, kept.stderr
    users = TIMER.replace(
        "before = timed_trajectory()",
        "TICK = ctypes.CFUNCTYPE(ctypes.c_double)(lambda: 7.0)\n"
        "mujoco.set_mjcb_time(TICK)\nbefore = timed_trajectory()",
    )
    out = _run(users)
    assert "after (False, True)" in out  # the user's timer stays (a constant: no duration)
