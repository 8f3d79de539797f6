"""The compiled fast path runs the very same equations as the plain path: same traces.

Both paths execute the same Python functions (numba compiles them unchanged, callees
inlined), with the same operation order, so the traces are expected bit-identical; the test
asserts exactly that (measured: 0.0 difference in every trace)."""

import gc

import mujoco
import numpy as np
import pytest

from hydromj.hydraulics.compiled import compiled_advance
from hydromj.hydraulics.integrator import advance, sdirk2_step
from hydromj.hydraulics.layout import pack_parameters, state_scale
from hydromj.hydraulics.steady_state import held_vane_state
from hydromj.paper.experiments import experiment
from hydromj.sim import HUB, RunConfig, Simulation, load_scene


@pytest.mark.parametrize(
    ("name", "duration_s"),
    [("step_zeta_0.6", 0.3), ("contact_cycloid", 0.6)],  # the wall is met at 0.415 s
)
def test_fast_and_plain_paths_give_identical_traces(name, duration_s):
    exp = experiment(name)
    scene = load_scene(exp.scene)
    sims = {
        fast: Simulation(
            scene, exp.controller(scene), RunConfig(duration_s=duration_s, fast_path=fast)
        )
        for fast in (True, False)
    }
    del sims[False]  # alone, so that the fast one runs on MuJoCo's native callbacks
    assert sims[True].actuator.native_slot is not None
    assert HUB.is_installed() and mujoco.get_mjcb_act_dyn() is not HUB._act_dyn
    runs = {True: sims[True].run()}
    plain = Simulation(
        scene, exp.controller(scene), RunConfig(duration_s=duration_s, fast_path=False)
    )
    runs[False] = plain.run()
    for trace, values in runs[False].traces.items():
        np.testing.assert_array_equal(runs[True][trace], values, err_msg=trace)
    if name == "contact_cycloid":
        assert np.min(runs[True]["contact_torque_nm"]) < -0.5  # contact was part of it


def test_step_halving_is_identical_too():
    # A 10 ms step from rest at full current: one SDIRK step fails, halving rescues it.
    hp = load_scene("free_space").actuator.params
    p, scale = pack_parameters(hp), state_scale(hp)
    y, u = held_vane_state(hp, 0.0), np.array([1.0, 0.0, 5.0])
    single = np.empty(9)
    assert not sdirk2_step(y, u, p, scale, 1e-2, single)
    plain, fast = np.empty(9), np.empty(9)
    assert advance(y, u, p, scale, 1e-2, 1e-2, plain)
    assert compiled_advance()(y, u, p, scale, 1e-2, 1e-2, fast)
    np.testing.assert_array_equal(fast, plain)


def tick(sim: Simulation, ticks: int) -> None:
    """Step a simulation by hand, tick by tick, its controller in the loop."""
    for _ in range(ticks):
        out = sim.controller.update(sim.measure())
        sim.data.ctrl[sim.actuator.actuator_id] = out.current_a
        mujoco.mj_step(sim.model, sim.data, sim.config.steps_per_tick)


def test_plain_and_fast_simulations_side_by_side():
    # A plain simulation alive makes the hub serve everything through the Python callbacks
    # (which call the compiled step for the fast one). Stepped alternately, each ends where a
    # fast simulation alone (on the native callbacks) ends: the same state, bit for bit.
    exp = experiment("contact_cycloid")
    scene = load_scene(exp.scene)
    gc.collect()
    alone = Simulation(scene, exp.controller(scene), RunConfig())
    assert mujoco.get_mjcb_act_dyn() is not HUB._act_dyn  # native
    tick(alone, 50)
    expected = alone.data.qpos.copy(), alone.data.act.copy()
    del alone
    gc.collect()
    fast = Simulation(scene, exp.controller(scene), RunConfig())
    plain = Simulation(scene, exp.controller(scene), RunConfig(fast_path=False))
    assert mujoco.get_mjcb_act_dyn() == HUB._act_dyn  # Python callbacks while mixed
    for _ in range(50):
        tick(fast, 1)
        tick(plain, 1)
    for sim in (fast, plain):
        np.testing.assert_array_equal(sim.data.qpos, expected[0])
        np.testing.assert_array_equal(sim.data.act, expected[1])
    del plain
    gc.collect()
    assert mujoco.get_mjcb_act_dyn() is not HUB._act_dyn  # native again once alone


def test_native_failure_reaches_the_loop():
    # The callback flags a step whose Newton iteration failed in the actuator's slot, with
    # its inputs; the loop's check turns that into a DivergenceError naming them.
    from hydromj.bridge.slots import F_FAILED_INPUTS, I_FAILED
    from hydromj.errors import DivergenceError

    exp = experiment("step_zeta_0.6")
    scene = load_scene(exp.scene)
    sim = Simulation(scene, exp.controller(scene), RunConfig(duration_s=0.01))
    slot = sim.actuator.native_slot
    assert slot is not None and sim.actuator.failure is None
    registry = sim.actuator._registry
    registry.floats[slot, F_FAILED_INPUTS : F_FAILED_INPUTS + 3] = (0.5, 0.1, -2.0)
    registry.ints[slot, I_FAILED] = 1
    with pytest.raises(DivergenceError, match=r"did not converge.*current 0\.5 A"):
        sim.run()


FOREIGN = """
import mujoco
from hydromj import RunSpec

sim = RunSpec().with_changes({"run.duration_s": 0.01}).build()  # the native callbacks are in
xml = (
    '<mujoco><worldbody><body><joint name="a"/><geom size=".1"/></body></worldbody>'
    '<actuator><general joint="a" dyntype="user" gaintype="user" biastype="user" actdim="1"'
    ' dynprm="0.5 2"/></actuator></mujoco>'
)
m = mujoco.MjModel.from_xml_string(xml)
d = mujoco.MjData(m)
mujoco.mj_step(m, d)
print("bad qacc warned:", d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0)
sim.run()
"""


def test_a_foreign_user_actuator_does_not_crash_the_process():
    """A user's own dyntype="user" actuator whose dynprm looks like addresses ("0.5 2") was
    followed as one by the native callbacks: the process died (exit 139). Now nothing is
    followed that the registry did not write: it fails loudly (no torque, MuJoCo warns) and
    our simulation still runs."""
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-c", FOREIGN], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, (proc.returncode, proc.stderr)
    assert "bad qacc warned: True" in proc.stdout


def test_the_cache_guard_clears_wherever_numba_keeps_the_cache(tmp_path, monkeypatch):
    """With NUMBA_CACHE_DIR set, numba caches outside the package; the guard used to clear
    only the package's __pycache__, so an edit of the truth model kept the old compiled
    step there. It now clears the folder numba itself would use."""
    from numba.core import config

    from hydromj.hydraulics import compiled

    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path))
    folder = compiled.cache_dir(compiled.__file__)
    assert tmp_path in folder.parents
    folder.mkdir(parents=True, exist_ok=True)  # numba makes it as it looks
    entry = folder / "integrator.step_activation-1.py311.nbi"
    entry.write_bytes(b"stale")
    (folder / "compiled.sources").write_text("sources of another version")
    compiled.guard_cache(compiled.__file__, stale="*.nb[ic]")
    assert not entry.exists()
    entry.write_bytes(b"fresh")  # written after the stamp: kept
    compiled.guard_cache(compiled.__file__, stale="*.nb[ic]")
    assert entry.exists()
