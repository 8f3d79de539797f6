"""The arm's tick as one source for two paths (:mod:`hydromj.bridge.arm_tick`,
:mod:`hydromj.bridge.machine_ticks`): the compiled loop's rows are the Python loop's bit for bit
on every arm scene, in joint and task space, with the robust variant, up to a stop; and the
small linear algebra written out for it (:mod:`hydromj.control.task_space`) against
LAPACK's."""

from __future__ import annotations

import numpy as np
import pytest

import hydromj
from hydromj.batch import run_one
from hydromj.control.task_space import (
    KinematicsParams,
    damped_inverse,
    invert_into,
    smallest_eigenvalue,
)
from hydromj.errors import ReachError
from hydromj.hydraulics.circuit import N_POWERS

CASES = [
    ("arm_wall_press", {}),
    ("arm_reach", {}),
    ("arm_table_wipe", {"controller.variant": "robust"}),
    ("arm_wall_taps", {}),
    ("arm_wall_press", {"controller.space": "joint"}),  # joints follow the task path
    ("arm_reach", {"controller.space": "joint", "joint.elbow": "0 0.8828 0.3 0.95"}),
]


@pytest.mark.parametrize("scene, changes", CASES)
def test_the_compiled_arm_loop_is_the_python_loop_bit_for_bit(scene, changes):
    """0.4 s of each arm scene (the wall reached in 0.3 s), each path: every trace equal to
    the last bit; the compiled one is the default."""
    spec = hydromj.describe(scene, {"run.duration_s": "0.4", **changes})
    assert spec.fast_path and spec.ticks_compiled()
    fast = run_one(spec, True)
    plain = run_one(spec.with_changes({"run.fast_path": "false"}), True)
    assert fast.error is None and plain.error is None and fast.ticks == plain.ticks == 400
    assert fast.traces.keys() == plain.traces.keys()
    for name, values in plain.traces.items():
        assert np.array_equal(fast.traces[name], values), name


def test_a_run_leaving_the_arms_reach_stops_at_the_same_tick_on_both_paths():
    """5000 N asked of the wall: both loops stop before the same tick with the same error,
    the rows before it the same bits."""
    spec = hydromj.describe("arm_wall_press", {"run.duration_s": "1", "force.x": "0 0 0.5 5000"})
    found = []
    for fast in ("true", "false"):
        run = spec.with_changes({"run.fast_path": fast}).build()
        with pytest.raises(ReachError) as caught:
            run.run()
        found.append((str(caught.value), caught.value.result))
    (fast_error, fast_result), (plain_error, plain_result) = found
    assert fast_error == plain_error and "left the arm's reach" in fast_error
    assert 100 < fast_result.ticks == plain_result.ticks < 1000
    for name, values in plain_result.traces.items():
        assert np.array_equal(fast_result.traces[name], values), name


def test_ticks_by_hand_are_the_runs_rows():
    """``tick()`` by hand (the design rule's) runs the compiled loop one tick at a time:
    the rows of a run, from its start."""
    spec = hydromj.describe("arm_wall_press", {"run.duration_s": "0.05"})
    whole = run_one(spec, True)
    energy = np.zeros(N_POWERS)  # summed over the ticks, as a run sums it
    with spec.build() as run:
        run.reset()
        rows = np.array([run.tick(energy) for _ in range(50)])
    for k, name in enumerate(run.names):
        assert np.array_equal(rows[:, k], whole.traces[name]), name


def test_the_small_linear_algebra_agrees_with_lapack():
    """On 200 random symmetric positive semi-definite 3 × 3 and 2 × 2 matrices (condition
    numbers to 1e8): the smallest eigenvalue by Jacobi rotations against LAPACK's to 1e-12
    of the largest, the Gauss-Jordan inverse against LAPACK's to 1e-12 relative times the
    condition number, and the damped inverse of a 3 × n Jacobian (n = 3, 4) against the
    SVD-based one it replaced to 1e-12."""
    rng = np.random.default_rng(11)
    params = KinematicsParams()
    for _ in range(200):
        k = int(rng.integers(2, 4))
        basis, _ = np.linalg.qr(rng.normal(size=(k, k)))
        values = 10.0 ** rng.uniform(-8.0, 0.0, k)
        matrix = basis @ np.diag(values) @ basis.T
        matrix = 0.5 * (matrix + matrix.T)
        lapack = np.linalg.eigvalsh(matrix)
        assert abs(smallest_eigenvalue(matrix) - lapack[0]) <= 1e-12 * lapack[-1]
        out = np.empty((k, k))
        invert_into(matrix, out)
        expected = np.linalg.inv(matrix)
        condition = lapack[-1] / lapack[0]
        assert np.abs(out - expected).max() <= 1e-12 * condition * np.abs(expected).max()
        jacobian = rng.normal(size=(3, int(rng.integers(3, 5)))) * rng.uniform(0.01, 1.0)
        scale = np.array([1.0, 1.0, params.orientation_length_m])
        scaled = jacobian * scale[:, None]
        sigma = np.linalg.svd(scaled, compute_uv=False)[-1]
        threshold = params.singular_threshold_m
        lam2 = (1 - (sigma / threshold) ** 2) * params.damping_m**2 if sigma < threshold else 0.0
        old = scaled.T @ np.linalg.inv(scaled @ scaled.T + lam2 * np.eye(3)) * scale[None, :]
        assert np.abs(damped_inverse(jacobian, params) - old).max() <= 1e-12 * np.abs(old).max()


def test_a_singular_matrix_inverts_to_nan_not_an_exception():
    out = np.empty((3, 3))
    invert_into(np.zeros((3, 3)), out)
    assert np.isnan(out).all()


def test_task_space_control_of_an_arm_of_two_joints_is_refused_by_name():
    """Three task coordinates (x, z, pitch) from two joints: the damped inverse had no
    damping there and inverted a singular matrix."""
    from hydromj.control.feedback import FeedbackGains
    from hydromj.errors import ParameterError
    from hydromj.sim.arm_control import ArmImpedanceController

    class TwoJoints:
        dof_count = 2

    table = np.array([[0.0, 0.0]])
    models, gains = [None] * 2, [FeedbackGains()] * 2  # refused before they are read
    for space, follows in (("task", False), ("joint", True)):
        with pytest.raises(ParameterError, match="needs at least 3 joints; this arm has 2"):
            ArmImpedanceController(
                TwoJoints(),
                models,
                gains,
                [table] * 2,
                [table] * 3,
                [table] * 3,
                np.zeros(2),
                space=space,
                follows_task=follows,
            )


def test_an_interrupted_compiled_arm_run_keeps_its_recording(tmp_path):
    """Ctrl-C between the compiled loop's chunks (a sink raising it, as the signal does once
    the chunk hands back the GIL): the run stops, its recording readable up to there."""
    from hydromj.logging import RerunSink
    from hydromj.logging.blueprint import ARM_PLOTS
    from hydromj.logging.readback import read_rrd
    from tests.test_machine import _Interrupting

    run = hydromj.describe("arm_wall_press", {"run.duration_s": "2"}).build()
    out = tmp_path / "cut.rrd"
    sinks = [RerunSink(out, model=run.plant.model, plots=ARM_PLOTS), _Interrupting()]
    with pytest.raises(KeyboardInterrupt) as caught:
        run.run(sinks)
    result = caught.value.result
    assert not result.completed and 100 <= len(result) < 2000
    assert len(read_rrd(out)["/task/pose/actual_x_m"]["time_s"]) == len(result)


def test_a_current_that_is_not_finite_is_refused_on_both_paths():
    """A reduced model with a NaN displacement makes every feed-forward current NaN while
    the impedance references stay finite: the Python loop's valve refuses it by name, and
    the compiled loop, which wrote controls straight into MuJoCo, now refuses it the same
    way, before any step of that tick."""
    from hydromj.bridge import arm_tick
    from hydromj.control.reduced_model import M_DISPLACEMENT
    from hydromj.errors import ParameterError

    spec = hydromj.describe("arm_wall_press", {"run.duration_s": "0.1"})
    errors = []
    for fast in ("true", "false"):
        run = spec.with_changes({"run.fast_path": fast}).build()
        run.controller.arrays[arm_tick.C_REDUCED][0, M_DISPLACEMENT] = np.nan
        with pytest.raises(ParameterError) as caught:
            run.run()
        errors.append((str(caught.value), caught.value.result.ticks))
    assert (
        errors[0] == errors[1] == ("the valve current of 'shoulder' is nan: it must be finite", 0)
    )
