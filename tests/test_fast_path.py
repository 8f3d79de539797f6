"""The compiled fast path runs the very same equations as the plain path: same traces.

Both paths execute the same Python functions (numba compiles them unchanged, callees
inlined), with the same operation order, so the traces are expected bit-identical; the test
asserts exactly that (measured: 0.0 difference in every trace)."""

import mujoco
import numpy as np
import pytest

from hydromj.hydraulics.compiled import compiled_advance
from hydromj.hydraulics.integrator import advance, sdirk2_step
from hydromj.hydraulics.layout import pack_parameters, state_scale
from hydromj.hydraulics.steady_state import held_vane_state
from hydromj.paper.experiments import experiment
from hydromj.sim import RunConfig, Simulation, load_scene


@pytest.mark.parametrize(
    ("name", "duration_s"),
    [("step_zeta_0.6", 0.3), ("contact_cycloid", 0.6)],  # the wall is met at 0.415 s
)
def test_fast_and_plain_paths_give_identical_traces(name, duration_s):
    exp = experiment(name)
    scene = load_scene(exp.scene)
    runs = {}
    for fast in (True, False):
        config = RunConfig(duration_s=duration_s, fast_path=fast)
        with Simulation(scene, exp.controller(scene), config) as sim:
            runs[fast] = sim.run()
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


def tick(sim: Simulation, ticks: int, data=None) -> None:
    """Step a simulation by hand, tick by tick, its controller in the loop (on ``data``, a
    copy of the simulation's own, if given)."""
    d = sim.data if data is None else data
    for _ in range(ticks):
        out = sim.controller.update(sim.measure())
        d.ctrl[sim.actuator.actuator_id] = out.current_a
        mujoco.mj_step(sim.model, d, sim.config.steps_per_tick)


def by_ticks(sims: list[Simulation], ticks: int) -> None:
    """Run simulations tick by tick through their plants, interleaved."""
    for sim in sims:
        sim.reset()
        sim.controller.reset(sim.plant.period_s)
    for _ in range(ticks):
        for sim in sims:
            sim.plant.apply(sim.controller.update(sim.measure()).current_a)
            sim.plant.advance()


def test_plain_and_fast_simulations_side_by_side():
    # One set of callbacks serves both paths at once: stepped alternately, each ends where a
    # fast simulation alone ends, bit for bit, and the callbacks are never swapped.
    exp = experiment("contact_cycloid")
    scene = load_scene(exp.scene)
    with Simulation(scene, exp.controller(scene), RunConfig()) as alone:
        installed = mujoco.get_mjcb_act_dyn()
        by_ticks([alone], 50)
        expected = alone.data.qpos.copy(), alone.data.act.copy()
    fast = Simulation(scene, exp.controller(scene), RunConfig())
    plain = Simulation(scene, exp.controller(scene), RunConfig(fast_path=False))
    by_ticks([fast, plain], 50)
    assert mujoco.get_mjcb_act_dyn() == installed
    for sim in (fast, plain):
        np.testing.assert_array_equal(sim.data.qpos, expected[0])
        np.testing.assert_array_equal(sim.data.act, expected[1])
        sim.close()


def test_a_plain_step_is_handed_over_once():
    """On the plain path the callback hands MuJoCo the step Python computed; stepping the
    model by hand, with no fresh step waiting, gives a loud NaN rather than a stale step."""
    with Simulation(
        "free_space",
        experiment("step_zeta_0.6").controller(load_scene("free_space")),
        RunConfig(fast_path=False),
    ) as sim:
        sim.plant.advance()
        mujoco.mj_step(sim.model, sim.data)
        assert np.all(np.isnan(sim.data.act[sim.actuator.act_adr :]))


def test_native_failure_reaches_the_loop():
    # The callback records a step whose Newton iteration failed in the data's block, with
    # its inputs; the loop's check turns that into a DivergenceError naming them.
    from hydromj.bridge import blocks
    from hydromj.errors import DivergenceError

    exp = experiment("step_zeta_0.6")
    scene = load_scene(exp.scene)
    sim = Simulation(scene, exp.controller(scene), RunConfig(duration_s=0.01))
    assert sim.actuator.failure(sim.model, sim.data) is None

    class Fail:
        def open(self, names, metadata):
            block = blocks.data_block(sim.model, sim.data)
            block[blocks.D_INPUTS : blocks.D_RATE] = (0.5, 0.1, -2.0, 2.5e-4, 2.5e-4)
            block[blocks.D_FAILED] = 1.0

        def write(self, chunk):
            pass

        def close(self, result):
            pass

    with pytest.raises(DivergenceError, match=r"did not converge.*current 0\.5 A"):
        sim.run([Fail()])
    sim.close()


def test_a_copy_of_the_data_steps_as_the_original_does():
    """The callbacks read everything from the (m, d) MuJoCo hands them: a copy of the data
    stepped with the simulation's model (on the fast path it gave NaN and a reset) ends
    where the original ends, bit for bit."""
    import copy

    exp = experiment("contact_cycloid")
    scene = load_scene(exp.scene)
    with Simulation(scene, exp.controller(scene), RunConfig()) as sim:
        tick(sim, 200)
        twin = copy.copy(sim.data)
        for d in (sim.data, twin):
            d.ctrl[sim.actuator.actuator_id] = 0.2
            mujoco.mj_step(sim.model, d, 100)
        assert np.all(np.isfinite(twin.act)) and twin.time > 0.2
        np.testing.assert_array_equal(twin.qpos, sim.data.qpos)
        np.testing.assert_array_equal(twin.act, sim.data.act)


def test_rollout_and_batch_run_the_hydraulics_as_a_simulation_does():
    """MuJoCo's own multi-threaded engines (``rollout``, ``batch.Batch``) call the callbacks
    on their threads with their own data: the same states as stepping by hand."""
    from mujoco import batch as mujoco_batch
    from mujoco import rollout

    exp = experiment("contact_cycloid")
    scene = load_scene(exp.scene)
    with Simulation(scene, exp.controller(scene), RunConfig()) as sim:
        m, d = sim.model, sim.data
        tick(sim, 10)
        state_spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        start = np.empty(mujoco.mj_stateSize(m, state_spec))
        mujoco.mj_getState(m, d, start, state_spec)
        controls = np.tile([[0.3]], (4, 400, 1)) * np.array([1.0, -1.0, 0.5, 0.0])[:, None, None]
        states, _ = rollout.rollout(
            m, [copy_of(d) for _ in range(2)], np.tile(start, (4, 1)), controls
        )
        for k in range(4):
            by_hand = copy_of(d)
            for step in range(400):
                by_hand.ctrl[0] = controls[k, step, 0]
                mujoco.mj_step(m, by_hand)
            final = np.empty_like(start)
            mujoco.mj_getState(m, by_hand, final, state_spec)
            np.testing.assert_array_equal(states[k, -1], final)
        batch = mujoco_batch.Batch(m, 3, nthread=2)
        batch.reset()
        qpos, act, ctrl = batch.bind("qpos"), batch.bind("act"), batch.bind("ctrl")
        qpos[:] = d.qpos
        act[:] = d.act
        ctrl[:, 0] = [0.3, -0.3, 0.0]
        batch.step(nstep=400)
        assert np.all(np.isfinite(act)) and np.ptp(act[:, 7]) > 1e5  # three different runs
        for k, current in enumerate([0.3, -0.3, 0.0]):
            by_hand = mujoco.MjData(m)
            by_hand.qpos[:] = d.qpos
            by_hand.act[:] = d.act
            by_hand.ctrl[0] = current
            mujoco.mj_step(m, by_hand, 400)
            np.testing.assert_array_equal(act[k], by_hand.act)
            np.testing.assert_array_equal(qpos[k], by_hand.qpos)


def copy_of(d):
    import copy

    return copy.copy(d)


THREADS = """
import threading, numpy as np
from hydromj import RunSpec
from hydromj.sim import load_scene

spec = RunSpec(scene="contact_cycloid".replace("contact_cycloid", "torsional_wall"))
spec = spec.with_changes({"run.duration_s": 1.0})
alone = spec.build().run()
errors, results = [], []

def run():
    try:
        with spec.build() as sim:
            results.append(sim.run())
    except Exception as exc:
        errors.append(repr(exc))

def disturb():  # compiles, plain simulations appearing and going, while the others step
    for _ in range(6):
        load_scene("free_space")
        with spec.with_changes({"run.fast_path": False, "run.duration_s": 0.002}).build() as p:
            p.run()

threads = [threading.Thread(target=run) for _ in range(3)] + [threading.Thread(target=disturb)]
[t.start() for t in threads]
[t.join() for t in threads]
same = all(np.array_equal(r["theta_rad"], alone["theta_rad"]) for r in results)
print("errors", errors, "runs", len(results), "same", same)
"""


def test_threads_run_while_others_compile_and_come_and_go():
    """The hub used to swap MuJoCo's global callbacks when a plain simulation appeared or
    went, and removed them while a scene compiled: a simulation stepping in another thread
    died (12 of 12 tries). One set of callbacks now serves every path, installed once."""
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-c", THREADS], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    assert "errors [] runs 3 same True" in proc.stdout, proc.stdout + proc.stderr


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


RUN_ONCE = """
import hydromj
result = hydromj.RunSpec().with_changes({"run.duration_s": 0.01}).build().run()
print("completed", result.completed)
"""


def test_an_unreadable_numba_cache_is_cleared_and_said(tmp_path):
    """A corrupt numba cache made every command end in a traceback from numba's loader. Now
    it is cleared, said in one line, and the fast path compiled again."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}

    def run():
        return subprocess.run(
            [sys.executable, "-c", RUN_ONCE], capture_output=True, text=True, env=env, timeout=600
        )

    assert "completed True" in run().stdout
    index = sorted(tmp_path.rglob("*.nbi"))
    assert index
    for path in index:
        path.write_text("garbage")
    proc = run()
    assert proc.returncode == 0 and "completed True" in proc.stdout, proc.stderr
    assert "cache of the fast path failed" in proc.stderr and "Traceback" not in proc.stderr


def test_a_full_cache_disk_runs_uncached_and_says_so(tmp_path):
    """A full disk under numba's cache ended every command in a traceback; the run now
    compiles without the cache and says so (a 64 KiB tmpfs: needs root to mount)."""
    import os
    import subprocess
    import sys

    tiny = tmp_path / "tiny"
    tiny.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(tiny)]).returncode:
        pytest.skip("cannot mount a small tmpfs here")
    try:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(tiny / "cache")}
        proc = subprocess.run(
            [sys.executable, "-c", RUN_ONCE], capture_output=True, text=True, env=env, timeout=600
        )
    finally:
        subprocess.run(["umount", str(tiny)])
    assert proc.returncode == 0 and "completed True" in proc.stdout, proc.stderr
    assert "compiling without it" in proc.stderr and "Traceback" not in proc.stderr


FRESH = """
from hydromj.bridge.hub import _cache_is_fresh
print("fresh", _cache_is_fresh())
"""


def test_the_compile_notice_knows_a_load_from_a_compile(tmp_path):
    """The notice came after 1 s of compiling, so a slow load of a good cache (a busy
    machine, a new scene kind, a Dask worker) said "compiling" too. It is now said only when
    numba's own index is not current for the present sources."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}

    def run(script):
        proc = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=600
        )
        assert proc.returncode == 0, proc.stderr
        return proc.stdout

    assert "fresh False" in run(FRESH)
    assert "completed True" in run(RUN_ONCE)
    assert "fresh True" in run(FRESH)
    for index in tmp_path.rglob("native_callbacks.act_bias-*.nbi"):
        index.write_bytes(b"not an index")
    assert "fresh False" in run(FRESH)
