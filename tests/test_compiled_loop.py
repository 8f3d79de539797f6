"""The compiled tick loop runs the very functions the Python loop runs: the same rows, bit for
bit, on every scene it takes; the same failure at the same tick; and it says when it cannot
run (a Python driver, a controller of the user's), which then takes the Python loop.

Both loops execute the same jitable control functions with the same operation order (powers
written as products, since numba multiplies where Python calls pow()), and read the same
MuJoCo state, so equality is exact: measured 0.0 difference in every trace."""

import dataclasses

import mujoco
import numba
import numpy as np
import pytest

import hydromj
from hydromj.bridge.structs import loop_layout
from hydromj.control import impedance_tick as tick
from hydromj.control import trajectories as traj
from hydromj.control.impedance_controller import ImpedanceController
from hydromj.control.pd_servo import PDServo, pd_tick
from hydromj.errors import DivergenceError
from hydromj.sim import RunConfig, Simulation
from hydromj.sim.compiled_loop import COMPILED, tick_kernel
from hydromj.sim.measure import environment_torque
from tests.utils import explicit_scene

SHORT = {"run.duration_s": 0.6}
CASES = {
    "paper on the wall": ("torsional_wall", {}),
    "robust, washout, friction": (
        "torsional_wall",
        {
            "controller.variant": "robust",
            "feedback.pressure_washout_hz": 5.0,
            "model.friction_torque_nm": 0.5,
            "trajectory.kind": "ramp",
        },
    ),
    "taps with a torque ramp": (
        "damped_wall",
        {"trajectory.kind": "in_out", "desired_torque.kind": "ramp"},
    ),
    "paddle, a step": ("spring_paddle", {"trajectory.kind": "step"}),
    "free space, a sine": ("free_space", {"trajectory.kind": "sine"}),
    "PD servo": ("torsional_wall", {"controller": "pd"}),
}


def runs(scene: str, changes: dict, jacobian: int | None = None):
    """The spec's run on both loops: {compiled_loop: (Result, controller state)}."""
    out = {}
    for compiled in (True, False):
        spec = hydromj.RunSpec(scene=scene).with_changes(
            {**SHORT, **changes, "run.compiled_loop": compiled}
        )
        with spec.build() as sim:
            if jacobian is not None:
                sim.model.opt.jacobian = jacobian
            result = sim.run()
            state = sim.controller.state() if hasattr(sim.controller, "state") else ()
        out[compiled] = result, state
    return out


def assert_identical(a, b) -> None:
    assert a.traces.keys() == b.traces.keys()
    for name, values in a.traces.items():
        np.testing.assert_array_equal(values, b.traces[name], err_msg=name)


@pytest.mark.parametrize("case", CASES)
def test_the_compiled_loop_gives_the_python_loops_rows_bit_for_bit(case):
    scene, changes = CASES[case]
    both = runs(scene, changes)
    (fast, fast_state), (plain, plain_state) = both[True], both[False]
    assert fast.metadata["loop"] == COMPILED
    assert plain.metadata["loop"] == "python: run.compiled_loop = false"
    assert_identical(fast, plain)
    assert fast_state == plain_state  # the controller carries on from the same state
    if scene != "free_space":
        assert np.min(fast["contact_torque_nm"]) < -0.1  # the contact was part of it


def test_sparse_constraint_rows_are_read_as_measure_reads_them():
    """A sparse Jacobian (MuJoCo's pick for large models) stores the rows another way."""
    both = runs("torsional_wall", {}, jacobian=int(mujoco.mjtJacobian.mjJAC_SPARSE))
    assert_identical(both[True][0], both[False][0])
    assert np.min(both[True][0]["contact_torque_nm"]) < -0.5


def test_the_kernels_torque_is_measures_torque_in_contact():
    spec = hydromj.RunSpec(scene="torsional_wall").with_changes(SHORT)
    kernel = tick_kernel()
    with spec.build() as sim:
        sim.run()  # ends pressed against the wall: contact and friction rows
        m, d = sim.model, sim.data
        assert d.nefc > 0 and loop_layout().matches(d)
        dof = sim.scene.elbow_dof_adr
        for jacobian in (mujoco.mjtJacobian.mjJAC_DENSE, mujoco.mjtJacobian.mjJAC_SPARSE):
            m.opt.jacobian = jacobian
            mujoco.mj_forward(m, d)
            expected = environment_torque(m, d, dof)
            sparse = mujoco.mj_isSparse(m)
            got = kernel.environment_torque(d._address, d.qfrc_constraint, dof, m.nv, sparse)
            assert got == expected and expected < -0.5


def test_resuming_continues_on_the_compiled_loop_as_on_the_python_one():
    results = {}
    for compiled in (True, False):
        spec = hydromj.RunSpec().with_changes(
            {"run.duration_s": 0.3, "run.compiled_loop": compiled}
        )
        with spec.build() as sim:
            first = sim.run()
            second = sim.run(resume=True)
        results[compiled] = (first, second)
    for a, b in zip(results[True], results[False], strict=True):
        assert_identical(a, b)
    np.testing.assert_allclose(results[True][1]["time_s"][0], 0.3, atol=1e-12)


def test_a_failing_run_stops_at_the_same_tick_with_the_same_message(tmp_path):
    scene = explicit_scene(tmp_path)  # explicit Euler at 1 ms: the shaft mode diverges
    outcome = {}
    for compiled in (True, False):
        config = RunConfig(duration_s=1.0, compiled_loop=compiled)
        with Simulation(scene, PDServo(traj.Cycloid()), config) as sim:
            assert (sim.loop_refusal() is None) == compiled
            with pytest.raises(DivergenceError) as info:
                sim.run()
        outcome[compiled] = str(info.value), info.value.result
    assert outcome[True][0] == outcome[False][0]
    assert "diverged at t = " in outcome[True][0]
    fast, plain = outcome[True][1], outcome[False][1]
    assert 0 < len(fast) < 1000 and fast.error == plain.error
    assert_identical(fast, plain)


class MyController(ImpedanceController):
    """A user's controller (a subclass counts: its update may differ)."""


@dataclasses.dataclass(frozen=True)
class MyTrajectory:
    def __call__(self, time_s: float) -> traj.Setpoint:
        return traj.Setpoint(0.1, 0.0, 0.0, 0.0)


def _scene_run(scene: str) -> Simulation:
    return hydromj.RunSpec(scene=scene).with_changes({"run.duration_s": 0.05}).build()


def _own(controller) -> Simulation:
    return Simulation("free_space", controller, RunConfig(duration_s=0.05))


MODEL = hydromj.RunSpec(scene="free_space").nominal_model()


@pytest.mark.parametrize(
    ("make", "reason"),
    [
        (lambda: _scene_run("brittle_roof"), "driver (BreakDriver) runs in Python"),
        (lambda: _scene_run("swaying_pole"), "driver (SwayDriver) runs in Python"),
        (lambda: _own(MyController(traj.Cycloid(), MODEL)), "own (MyController)"),
        (lambda: _own(PDServo(MyTrajectory())), "trajectory of its own (MyTrajectory)"),
    ],
)
def test_what_the_compiled_loop_cannot_run_takes_the_python_loop_and_says_why(make, reason):
    with make() as sim:
        assert reason in sim.loop_refusal()
        result = sim.run()
        assert result.metadata["loop"] == f"python: {sim.loop_refusal()}"
        assert result.completed and len(result) == 50


def test_the_plain_hydraulic_path_keeps_the_python_loop():
    spec = hydromj.RunSpec().with_changes({"run.duration_s": 0.01, "run.fast_path": False})
    with spec.build() as sim:
        assert "run.fast_path = false" in sim.loop_refusal()


# The control functions themselves, compiled against plain, over many inputs ---------------
@numba.njit
def _setpoints(code, row, times):
    out = np.empty((len(times), 4))
    for i in range(len(times)):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = traj.setpoint(code, row, times[i])
    return out


@numba.njit
def _torques(code, row, times):
    out = np.empty((len(times), 3))
    for i in range(len(times)):
        out[i, 0], out[i, 1], out[i, 2] = traj.torque_setpoint(code, row, times[i])
    return out


TIMES = np.cumsum(np.full(4000, 7.3e-4)) - 0.01  # not on the ticks: phases of every kind
KINDS = [traj.Step(), traj.Cycloid(rise_time_s=0.7), traj.Ramp(start_s=0.2)]
KINDS += [traj.Sine(frequency_hz=3.0)]
KINDS += [traj.InOut(move_time_s=0.3, hold_time_s=0.13, taps=2.0)]


@pytest.mark.parametrize("trajectory", KINDS, ids=lambda t: type(t).__name__)
def test_every_trajectory_kind_compiled_is_its_class_bit_for_bit(trajectory):
    code = traj.TRAJECTORY_CODES[type(trajectory)]
    compiled = _setpoints(code, np.array(trajectory.row), TIMES)
    np.testing.assert_array_equal(compiled, np.array([trajectory(t) for t in TIMES]))


@pytest.mark.parametrize("profile", [traj.ConstantTorque(2.0, 0.3), traj.RampTorque(3.0, 0.4, 0.1)])
def test_every_torque_profile_compiled_is_its_class_bit_for_bit(profile):
    code = traj.TORQUE_CODES[type(profile)]
    compiled = _torques(code, np.array(profile.row), TIMES)
    np.testing.assert_array_equal(compiled, np.array([profile(t) for t in TIMES]))


@numba.njit
def _impedance_ticks(p, r, s, desired, torques, measurements, out):
    currents = np.empty(len(measurements))
    signals = np.empty(7)
    for i in range(len(measurements)):
        d = (desired[i, 0], desired[i, 1], desired[i, 2], desired[i, 3])
        t = (torques[i, 0], torques[i, 1], torques[i, 2])
        currents[i] = tick.impedance_tick(p, r, s, d, t, measurements[i], signals)
        out[i] = signals
    return currents


@numba.njit
def _pd_ticks(g, desired, measurements, out):
    currents = np.empty(len(measurements))
    signals = np.empty(3)
    for i in range(len(measurements)):
        d = (desired[i, 0], desired[i, 1], desired[i, 2], desired[i, 3])
        currents[i] = pd_tick(g, d, measurements[i], signals)
        out[i] = signals
    return currents


@pytest.mark.parametrize("variant", ["paper", "robust"])
def test_the_impedance_tick_compiled_is_the_controllers_bit_for_bit(variant):
    """Random measurements far from any run (saturation both ways, negative pressures),
    friction and the washout on: every branch of the tick."""
    rng = np.random.default_rng(7)
    n = 3000
    model = hydromj.RunSpec().with_changes({"model.friction_torque_nm": 0.7}).nominal_model()
    gains = hydromj.FeedbackGains(pressure_washout_hz=3.0)
    impedance = hydromj.ImpedanceParams(torque_rate_gain_s=0.01)
    desired = rng.normal(0, 0.3, (n, 4))
    torques = rng.normal(0, 2.0, (n, 3))
    measurements = np.column_stack(
        [
            np.arange(n) * 1e-3,
            rng.normal(0, 0.3, (n, 2)),
            rng.normal(3e6, 5e6, (n, 2)),
            rng.normal(0, 5.0, n),
        ]
    )
    controller = ImpedanceController(traj.Cycloid(), model, impedance, gains, variant=variant)
    controller.reset(1e-3)
    p, r, s = controller.rows()
    state = np.array(s)
    out = np.empty((n, 7))
    currents = _impedance_ticks(
        np.array(p), np.array(r), state, desired, torques, measurements, out
    )
    plain_currents, plain_out = [], []
    signals = [0.0] * 7
    for i in range(n):
        plain_currents.append(
            tick.impedance_tick(
                p, r, s, tuple(desired[i]), tuple(torques[i]), tuple(measurements[i]), signals
            )
        )
        plain_out.append(list(signals))
    np.testing.assert_array_equal(currents, plain_currents)
    np.testing.assert_array_equal(out, plain_out)
    np.testing.assert_array_equal(state, s)
    assert min(currents) == -1.0 and max(currents) == 1.0  # both limits were reached


def test_the_pd_tick_compiled_is_the_servos_bit_for_bit():
    rng = np.random.default_rng(3)
    n = 2000
    desired, measurements = rng.normal(0, 0.5, (n, 4)), rng.normal(0, 0.5, (n, 6))
    servo = PDServo(traj.Cycloid())
    out = np.empty((n, 3))
    currents = _pd_ticks(np.array(servo.row), desired, measurements, out)
    signals = [0.0] * 3
    for i in range(n):
        current = pd_tick(servo.row, tuple(desired[i]), tuple(measurements[i]), signals)
        assert current == currents[i] and signals == list(out[i])


@pytest.mark.parametrize("share", [0.0, "midway"])
def test_a_filling_arena_hands_the_rest_of_the_run_to_the_python_loop(share, monkeypatch):
    """MuJoCo's stack overflow is an error compiled code cannot catch: past the arena share,
    the Python loop steps on (from the first tick, or midway), and the rows stay the same."""
    from hydromj.sim import compiled_loop

    spec = hydromj.RunSpec().with_changes(SHORT)
    with spec.with_changes({"run.compiled_loop": False}).build() as sim:
        plain = sim.run()
        narena, used_at_end = sim.data.narena, sim.data.maxuse_stack + sim.data.maxuse_arena
    with spec.build() as sim:
        sim.reset()
        start = sim.data.maxuse_stack + sim.data.maxuse_arena
    assert start < used_at_end  # the high-water mark rises as the contact comes
    limit = 0.0 if share == 0.0 else (start + used_at_end) / 2 / narena
    monkeypatch.setattr(compiled_loop, "ARENA_SHARE", limit)
    calls = []
    with spec.build() as sim:
        original = sim.controller.update
        sim.controller.update = lambda m: calls.append(m.time_s) or original(m)
        result = sim.run()
    assert_identical(result, plain)
    assert calls and (calls[0] == 0.0) == (share == 0.0)  # where the Python loop took over


def test_data_that_does_not_read_back_at_the_offsets_keeps_the_python_loop(monkeypatch):
    """The loop reads mjData at offsets found on probes; each run's own data is read back
    first, and data that disagree (here: a layout whose first constraint array is one
    pointer off; the joint's dry friction keeps a constraint row in every state) take the
    Python loop."""
    from hydromj.bridge import structs
    from hydromj.sim import compiled_loop

    good = loop_layout()
    first, *rest = good.efc_arrays
    shifted = dataclasses.replace(good, efc_arrays=(first + 8, *rest))
    monkeypatch.setattr(structs, "loop_layout", lambda: shifted)
    spec = hydromj.RunSpec().with_changes({"run.duration_s": 0.05})
    with spec.build() as sim:
        sim.run()
        assert not shifted.matches(sim.data)
        assert "does not read back" in compiled_loop.refusal(sim.plant, sim.controller)
        result = sim.run()
        assert result.completed and result.metadata["loop"].startswith("python: ")


def test_the_rigid_elbow_runs_the_same_rows_on_both_loops(tmp_path):
    """One hinge (the actuator on the link itself) at one 1 ms MuJoCo step a tick."""
    from hydromj.cli import model_file
    from hydromj.environments.builder import write_scene
    from hydromj.sim import load_scene

    env = load_scene("torsional_wall").environment
    scene = write_scene(env, tmp_path / "wall_rigid.xml", model=model_file("elbow_rigid"))
    both = runs(str(scene), {})
    assert both[True][0].metadata["loop"] == COMPILED
    assert_identical(both[True][0], both[False][0])
    assert np.min(both[True][0]["contact_torque_nm"]) < -0.5


def test_a_state_whose_sum_overflows_is_refused_in_one_line():
    """The shared check sums the state; entries all finite but past 1e308 together used to
    pass the Python loop's check silently (the compiled loop then said 'please report')."""
    with hydromj.RunSpec().with_changes({"run.duration_s": 0.01}).build() as sim:
        sim.data.qpos[:] = 1e308
        sim.data.qvel[:] = 1e308
        with pytest.raises(DivergenceError, match="overflows"):
            sim.plant.check(0.0)
