"""Many runs at once: each exactly what it gives alone, failures kept in their own Result."""

import numpy as np
import pytest

import hydromj
from hydromj.batch import run_one
from hydromj.errors import ParameterError
from tests.utils import explicit_scene


@pytest.fixture(scope="module")
def mixed_specs(tmp_path_factory):
    """Different hydraulics, gains, controllers, environments and durations, and one that
    diverges (explicit Euler past the shaft mode's limit)."""
    base = hydromj.RunSpec().with_changes({"run.duration_s": 0.5})
    diverging = hydromj.RunSpec(scene=str(explicit_scene(tmp_path_factory.mktemp("x"))))
    return [
        base,
        base.with_changes({"impedance.torque_gain": 5.0, "run.duration_s": 0.3}),
        base.with_changes({"hydraulics.bulk_modulus_pa": 1.2e9}),
        diverging.with_changes({"run.duration_s": 0.5}),
        hydromj.RunSpec(scene="free_space", controller="pd").with_changes({"run.duration_s": 0.2}),
        base.with_changes({"environment.stiffness_nm_rad": 300.0}),
    ]


@pytest.fixture(scope="module")
def alone(mixed_specs):
    return [run_one(spec) for spec in mixed_specs]


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_a_batch_is_each_run_alone_bit_for_bit(mixed_specs, alone, threads):
    results = hydromj.run_batch(mixed_specs, threads=threads)
    assert len(results) == len(mixed_specs)
    for expected, got in zip(alone, results, strict=True):
        assert got.error == expected.error and got.ticks == expected.ticks
        assert got.traces.keys() == expected.traces.keys()
        for name, values in expected.traces.items():
            np.testing.assert_array_equal(got[name], values, err_msg=name)


def test_a_diverging_run_is_its_own_result(alone, mixed_specs):
    errors = [r.error for r in alone]
    assert errors[3] is not None and "diverged at t =" in errors[3]
    assert 0 < alone[3].ticks < 500  # the ticks before the failure are kept
    assert all(e is None for k, e in enumerate(errors) if k != 3)
    assert [r.ticks for r in alone] == [500, 300, 500, alone[3].ticks, 200, 500]


def test_a_run_that_cannot_be_built_is_reported_not_raised(tmp_path):
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco>")
    spec = hydromj.RunSpec(scene="free_space")
    object.__setattr__(spec, "scene", str(broken))  # a file that broke after the spec
    (result,) = hydromj.run_batch([spec])
    assert not result.completed and "well-formed" in result.error and result.ticks == 0


@pytest.mark.parametrize("threads", [0, -1, 1.5])
def test_bad_thread_counts_are_refused(threads):
    with pytest.raises(ParameterError, match="threads"):
        hydromj.run_batch([hydromj.RunSpec()], threads=threads)


def test_a_mujoco_fatal_error_is_that_runs_error(mixed_specs, alone, monkeypatch):
    """mujoco.FatalError (an arena overflow, say) escaped run_batch and threw the good
    results away; now it is the failing run's error, with its ticks, and the other runs are
    what they are alone."""
    import mujoco

    step = mujoco.mj_step
    # The Python loop steps through mujoco.mj_step (patched here); the compiled one calls
    # MuJoCo's C function and leaves a filling arena to the Python loop (test_compiled_loop).
    odd = hydromj.RunSpec().with_changes(
        {"run.duration_s": 0.2, "run.timestep_s": 1.25e-4, "run.compiled_loop": False}
    )

    def overflowing(m, d, nstep=1):
        if m.opt.timestep == 1.25e-4 and d.time > 0.05:
            raise mujoco.FatalError("mj_stackAlloc: out of memory (increase <size memory>)")
        return step(m, d, nstep)

    monkeypatch.setattr(mujoco, "mj_step", overflowing)
    first, failed, last = hydromj.run_batch([mixed_specs[0], odd, mixed_specs[1]])
    assert "MuJoCo: mj_stackAlloc: out of memory" in failed.error
    assert 50 <= failed.ticks < 200
    for result, expected in ((first, alone[0]), (last, alone[1])):
        assert result.error is None
        np.testing.assert_array_equal(result["theta_rad"], expected["theta_rad"])


def test_each_keeps_what_the_caller_asks_and_drops_the_traces(mixed_specs, alone):
    """run_batch kept every run's full traces (31 MiB per 100 s run); with ``each`` it keeps
    what the caller asks for, as each run ends, and no Result at all."""
    import gc
    import weakref

    seen = []

    def final_angle(spec, result):
        seen.append(weakref.ref(result.traces["joint/elbow/actual_rad"]) if result.traces else None)
        return result.ticks, float(result["theta_rad"][-1]) if result.ticks else None

    kept = hydromj.run_batch(mixed_specs[:3], each=final_angle)
    gc.collect()
    assert kept == [(r.ticks, float(r["theta_rad"][-1])) for r in alone[:3]]
    assert all(ref is not None and ref() is None for ref in seen)  # the traces are gone


def test_the_default_thread_count_follows_the_loop_the_runs_take():
    """One thread per core when every run ticks compiled (the GIL is free); one thread when
    any runs the Python loop (two such threads ran at half the speed of one), and each
    built spec's loop agrees with what was read from the spec."""
    from hydromj.batch import DEFAULT_THREADS, default_threads, ticks_compiled

    wall = hydromj.RunSpec().with_changes({"run.duration_s": 0.01})
    pole = hydromj.RunSpec(scene="swaying_pole").with_changes({"run.duration_s": 0.01})
    roof = hydromj.RunSpec(scene="brittle_roof").with_changes({"run.duration_s": 0.01})
    python = wall.with_changes({"run.compiled_loop": False})
    plain = wall.with_changes({"run.fast_path": False})
    assert default_threads([wall, wall]) == DEFAULT_THREADS
    for other in (pole, roof, python, plain):
        assert default_threads([wall, other]) == 1
    for spec in (wall, pole, roof, python, plain):
        with spec.build() as sim:
            assert ticks_compiled(spec) == (sim.loop_refusal() is None)


@pytest.fixture(scope="module")
def machines():
    """One run of each machine: the elbow, the boom (servos on three cylinders, compiled),
    the arm (the impedance controller for three joints, Python), and a boom whose pump
    overloads its supply past the proof pressure after 37 ticks."""
    from hydromj.arm_spec import ArmSpec
    from hydromj.machine_spec import MachineSpec

    short = {"run.duration_s": "0.2"}
    return [
        hydromj.RunSpec().with_changes({"run.duration_s": 0.2}),
        MachineSpec("boom_ground").with_changes(short),
        ArmSpec("arm_wall_press").with_changes(short),
        MachineSpec("boom_ground").with_changes({**short, "supply.pump_flow_m3_s": "0.01"}),
        MachineSpec("boom_free_space").with_changes(short),
    ]


@pytest.fixture(scope="module")
def machines_alone(machines):
    return [run_one(spec) for spec in machines]


@pytest.mark.parametrize("threads", [1, 2])
def test_a_batch_of_every_machine_is_each_run_alone_bit_for_bit(machines, machines_alone, threads):
    """run_batch refused anything but the elbow's RunSpec; the boom's and the arm's runs now
    go through it too, each the very rows it gives alone, whatever the thread count."""
    results = hydromj.run_batch(machines, threads=threads)
    for expected, got in zip(machines_alone, results, strict=True):
        assert got.scene == expected.scene and got.error == expected.error
        assert got.ticks == expected.ticks and got.traces.keys() == expected.traces.keys()
        for name, values in expected.traces.items():
            np.testing.assert_array_equal(got[name], values, err_msg=name)


def test_a_failing_machine_run_is_its_own_result(machines_alone):
    ticks = [r.ticks for r in machines_alone]
    assert ticks == [200, 200, 200, 38, 200]  # the failing run: every tick start it reached
    failed = machines_alone[3]
    assert "passes the 345.0 bar proof pressure of the supply 'supply'" in failed.error
    assert all(r.error is None for k, r in enumerate(machines_alone) if k != 3)
    assert "position/boom/actual_m" in machines_alone[1].traces  # each machine's traces
    assert "joint/shoulder/actual_rad" in machines_alone[2].traces


def test_the_thread_count_follows_each_machines_loop(machines):
    """Every machine's compiled loop frees the GIL (a thread per core; the arm's with its
    controller, which held it while it ran in Python); any run on a Python loop takes one."""
    from hydromj.batch import DEFAULT_THREADS, default_threads

    elbow, boom, arm = machines[:3]
    assert default_threads([elbow, boom, arm]) == DEFAULT_THREADS
    assert default_threads([boom, arm.with_changes({"run.fast_path": "false"})]) == 1
    assert default_threads([boom.with_changes({"run.fast_path": "false"})]) == 1


def test_something_that_is_not_a_run_description_is_refused_by_name():
    with pytest.raises(ParameterError, match="item 1 is a str"):
        hydromj.run_batch([hydromj.RunSpec(), "torsional_wall"])
