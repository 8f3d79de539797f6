"""The loop: determinism, independent simulations in one process, callbacks, divergence."""

import mujoco
import numpy as np
import pytest

from hydromj.control import Cycloid, PDServo
from hydromj.errors import CallbackError, DivergenceError
from hydromj.params import HydraulicParams
from hydromj.sim import HUB, RunConfig, Simulation
from tests.utils import OpenLoop, explicit_scene

SHORT = RunConfig(duration_s=0.2)


def run(params=None, scene="torsional_wall"):
    return Simulation(scene, PDServo(Cycloid(rise_time_s=0.2)), SHORT, params).run()


def step_by_hand(sim, ticks=200):
    """Step a simulation's MuJoCo model directly at 0.2 A; the activations after each tick."""
    acts = [sim.data.act.copy()]
    for _ in range(ticks):
        sim.data.ctrl[0] = 0.2
        for _ in range(10):
            mujoco.mj_step(sim.model, sim.data)
        acts.append(sim.data.act.copy())
    return acts


def test_same_run_twice_is_bit_identical():
    a, b = run(), run()
    for name in a.traces:
        assert np.array_equal(a[name], b[name]), name


def test_interleaved_simulations_do_not_trample_each_other():
    soft = HydraulicParams(bulk_modulus_pa=0.5e9)
    alone_a = run()
    config = RunConfig(duration_s=0.2)
    alone_b = step_by_hand(Simulation("free_space", OpenLoop(lambda t: 0.2), config, soft))

    b2 = Simulation("free_space", OpenLoop(lambda t: 0.2), config, soft)
    interleaved_b = [b2.data.act.copy()]

    class StepOther:
        """A sink that advances the other simulation by one tick whenever it is called."""

        def open(self, names, metadata):
            pass

        def write(self, chunk):
            b2.data.ctrl[0] = 0.2
            for _ in range(10):
                mujoco.mj_step(b2.model, b2.data)
            interleaved_b.append(b2.data.act.copy())

        def close(self, result):
            pass

    a2 = Simulation("torsional_wall", PDServo(Cycloid(rise_time_s=0.2)), SHORT)
    together_a = a2.run([StepOther()], chunk_ticks=1)
    for name in alone_a.traces:
        assert np.array_equal(alone_a[name], together_a[name]), name
    assert np.array_equal(np.array(alone_b), np.array(interleaved_b))
    # The softer oil really changes the run, so sharing parameters would have shown.
    stiff_b = step_by_hand(Simulation("free_space", OpenLoop(lambda t: 0.2), config))
    assert np.max(np.abs(np.array(alone_b) - np.array(stiff_b))) > 1e3


def test_callbacks_cleared_behind_its_back_are_installed_again():
    """Someone else's code removed MuJoCo's callback: the next tick installs it again (it
    used to refuse every later run and build); the run is what it was."""
    sim = Simulation("free_space", OpenLoop(lambda t: 0.2), SHORT)
    before = sim.run()
    mujoco.set_mjcb_act_bias(None)
    again = sim.run()
    assert again.completed and np.array_equal(before["theta_rad"], again["theta_rad"])
    sim.close()


def test_a_timestep_changed_behind_its_back_is_refused():
    """A zero timestep written into the model printed "Exception ignored ...
    ZeroDivisionError" from the compiled step two thousand times and returned error=None
    with time stuck at 0. The simulation now refuses to step a model whose timestep is not
    its run's, and the hydraulic step itself fails, never raises, on such a step."""
    sim = Simulation("free_space", OpenLoop(lambda t: 0.2), SHORT)
    sim.model.opt.timestep = 0.0
    with pytest.raises(CallbackError, match="timestep was changed to 0 s"):
        sim.run()
    sim.close()


@pytest.mark.parametrize("fast", [True, False])
def test_a_zero_step_inside_mujoco_fails_the_run_in_words(fast):
    """Stepped by hand with a zero step, both paths record a failure the loop names."""
    from hydromj.bridge import blocks

    config = RunConfig(duration_s=0.01, fast_path=fast)
    with Simulation("free_space", OpenLoop(lambda t: 0.2), config) as sim:
        sim.model.opt.timestep = 0.0
        m, d = sim.model, sim.data
        if fast:
            mujoco.mj_step(m, d)
        else:
            mujoco.mj_step1(m, d)
            sim.actuator.hand_step(m, d)
            mujoco.mj_step2(m, d)
        assert blocks.failed_inputs(m, d) is not None
        assert "MuJoCo step of 0 s" in sim.actuator.failure(m, d)


def test_divergence_stops_with_time_and_state_and_keeps_the_ticks(tmp_path):
    # Explicit Euler at 1 ms makes the stiff vane-shaft mode (3.5 krad/s) unstable.
    config = RunConfig(duration_s=1.0)
    sim = Simulation(explicit_scene(tmp_path), PDServo(Cycloid()), config)
    # Its pressures pass the actuator's proof pressure on the way (518 bar at 0.084 s).
    with pytest.raises(DivergenceError, match=r"diverged at t = [0-9.e+-]+ s: ") as info:
        sim.run()
    partial = info.value.result
    assert 0 < len(partial) < config.ticks
    assert partial.error is not None
    assert np.all(np.isfinite(partial["theta_rad"][:-1]))


def test_run_starts_from_the_reset_state_and_resume_continues():
    sim = Simulation("torsional_wall", PDServo(Cycloid(rise_time_s=0.2)), SHORT)
    first, again = sim.run(), sim.run()
    for name in first.traces:
        np.testing.assert_array_equal(first[name], again[name], err_msg=name)
    # Two halves resumed make the whole: the same ticks, the same values.
    half = Simulation(
        "torsional_wall", PDServo(Cycloid(rise_time_s=0.2)), RunConfig(duration_s=0.1)
    )
    a = half.run()
    b = half.run(resume=True)
    np.testing.assert_allclose(b["time_s"][0], 0.1, atol=1e-12)
    for name in first.traces:
        joined = np.concatenate([a[name], b[name]])
        np.testing.assert_array_equal(joined, first[name], err_msg=name)
    half.close()
    sim.close()


def test_close_and_with_unregister_at_once():
    before = HUB.served_models
    with Simulation("free_space", OpenLoop(lambda t: 0.0), SHORT) as sim:
        assert HUB.served_models == before + 1 and HUB.is_installed()
    assert HUB.served_models == before  # no garbage collector needed
    assert HUB.is_installed()  # the callbacks stay: one set, never swapped
    sim.close()  # idempotent
    with pytest.raises(RuntimeError, match="closed"):
        sim.run()


def test_a_controllers_signal_named_as_another_trace_is_refused_by_both_names():
    """A controller of the user's whose signal is called ``theta_rad`` would have been kept
    under the plant's θ (``joint/elbow/actual_rad``), one of the two lost without a word; the
    simulation refuses it when built, naming both, and leaves no model with the hub."""
    from hydromj.errors import ParameterError

    class Echo(OpenLoop):
        signal_names = ("theta_rad",)

    served = HUB.served_models
    with pytest.raises(ParameterError, match=r"'joint/elbow/actual_rad' twice.*'theta_rad'"):
        Simulation("free_space", Echo(lambda t: 0.0), SHORT)
    assert HUB.served_models == served


def test_a_run_that_keeps_no_traces_still_feeds_its_sinks():
    class Rows:
        def __init__(self):
            self.theta = []

        def open(self, names, metadata):
            pass

        def write(self, chunk):
            self.theta.append(chunk["theta_rad"])

        def close(self, result):
            pass

    sink = Rows()
    sim = Simulation("torsional_wall", PDServo(Cycloid(rise_time_s=0.2)), SHORT)
    kept = sim.run()
    light = sim.run([sink], chunk_ticks=7, keep_traces=False)
    assert light.traces == {} and len(light) == len(kept) == 200
    np.testing.assert_array_equal(np.concatenate(sink.theta), kept["theta_rad"])
    sim.close()


def test_the_simulation_data_cannot_be_swapped_behind_its_back():
    """Replacing ``sim.data`` used to run on the old data and report zeros as completed; the
    model and data are the plant's now, read-only from the simulation."""
    with Simulation("free_space", OpenLoop(lambda t: 0.0), SHORT) as sim:
        with pytest.raises(AttributeError):
            sim.data = mujoco.MjData(sim.model)
        with pytest.raises(AttributeError):
            sim.model = sim.scene.model


def test_a_model_stepped_after_its_simulation_fails_loudly():
    """Stepped without its simulation, a model of ours ran with no callbacks and no warning
    (the link fell through 21 516 rad in 50 ms). Its NaN force alone is not loud on MuJoCo
    4.2: with a constraint row (the elbow's friction loss) the solver answers ``qacc = 0``,
    the link frozen, no warning. The callback counts the NaN as ``mjWARN_BADQACC`` itself."""
    sim = Simulation("free_space", OpenLoop(lambda t: 0.2), SHORT)
    model = sim.model
    sim.close()
    data = mujoco.MjData(model)
    for _ in range(10):
        mujoco.mj_step(model, data)
    assert data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0


def test_a_state_cleared_by_mj_reset_data_is_named_not_resumed():
    """``mj_resetData`` on the elbow's data, then ``run(resume=True)``: it completed with no
    error at P1 = P2 = 0 Pa and the valve saturated, where the circuit plant refused the
    same state. A pressure of exactly 0 Pa (the oil law never reaches it) is now refused."""
    sim = Simulation("torsional_wall", PDServo(Cycloid(rise_time_s=0.2)), SHORT)
    sim.run()
    mujoco.mj_resetData(sim.model, sim.data)
    with pytest.raises(DivergenceError, match=r"cannot resume at t = 0 s: .*exactly 0 Pa: "):
        sim.run(resume=True)
    assert sim.run().completed  # a run from the reset state sets it again
    sim.close()


def test_the_elbows_check_holds_every_pressure_to_its_proof_pressure():
    """The jitable check (plain and compiled, one source) fails a pressure past the
    actuator's proof pressure as it fails a negative one; the plant names the actuator."""
    import numba

    from hydromj.bridge.readings import state_ok
    from hydromj.hydraulics.layout import CHAMBER2_PRESSURE, PRESSURE_STATES

    sim = Simulation("torsional_wall", PDServo(Cycloid(rise_time_s=0.2)), SHORT)
    sim.run()
    proof = sim.params.proof_pressure_pa
    act = sim.actuator.act_adr
    hydraulic = sim.data.act[act : act + sim.actuator.size].copy()
    args = ([0.0], [0.0], hydraulic, [0], (0,), 0.0, proof)
    compiled = numba.njit(state_ok)
    assert state_ok(*args) and max(hydraulic[k] for k in PRESSURE_STATES) < proof
    hydraulic[CHAMBER2_PRESSURE] = 1.01 * proof
    assert not state_ok(*args)
    assert not compiled(
        np.zeros(1),
        np.zeros(1),
        hydraulic,
        np.zeros(1, np.int32),
        np.zeros(1, np.int32),
        0.0,
        proof,
    )
    sim.data.act[act + CHAMBER2_PRESSURE] = 1.01 * proof
    with pytest.raises(
        DivergenceError, match=r"diverged at t = .*proof pressure of actuator 'valve'"
    ):
        sim.plant.check(sim.data.time)
    sim.close()
