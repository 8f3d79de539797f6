"""One trace vocabulary: the elbow, an arm and a circuit's impedance vane read by the same
names (``joint/JOINT/...``, ``current/JOINT/...``, ``pressure/ACTUATOR/...``), the elbow's
flat names and a vane's former ones kept, a name no run has refused by name."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hydromj import NpzSink, describe
from hydromj.batch import run_one
from hydromj.resources import MODELS_DIR
from hydromj.sim.machine_traces import JOINT_SIGNALS, joint_signal_trace

WRIST = MODELS_DIR / "cylinder_examples" / "jet_pipe_wrist.xml"


def _tracking_error_rad(result, joint: str) -> float:
    """The largest |θ − θ_I| of ``joint``: the same code on every machine's run."""
    return float(
        np.abs(result[f"joint/{joint}/actual_rad"] - result[f"joint/{joint}/impedance_rad"]).max()
    )


@pytest.fixture(scope="module")
def elbow():
    return run_one(describe("torsional_wall").with_changes({"run.duration_s": 0.3}))


@pytest.fixture(scope="module")
def wrist():
    from hydromj.control.trajectories import Cycloid
    from hydromj.sim.circuit_scene import load_circuit_scene
    from hydromj.sim.machine_control import JointImpedance
    from hydromj.sim.machine_run import MachineRun

    impedance = {"wrist": JointImpedance(trajectory=Cycloid(amplitude_rad=0.4, rise_time_s=1.0))}
    with MachineRun(load_circuit_scene(WRIST), duration_s=0.3, impedance=impedance) as run:
        return run.run()


def test_the_elbows_flat_traces_read_by_the_one_vocabulary(elbow):
    """Every flat trace with a counterpart reads as the same array under its new name: the
    joint's by the hinge's name (``elbow``), the valve's and the chambers' by the actuator's
    (``valve``); P_L = P1 − P2 holds between the names (the plant computes it so)."""
    assert elbow.completed
    for flat, template in JOINT_SIGNALS.items():
        if flat in elbow.traces:
            assert elbow[template.format("elbow")] is elbow.traces[flat], flat
    assert elbow["valve/valve/current_a"] is elbow.traces["current_a"]
    cap, rod = elbow["pressure/valve/cap_pa"], elbow["pressure/valve/rod_pa"]
    assert np.array_equal(cap, elbow.traces["p1_pa"]) and np.array_equal(rod, elbow["p2_pa"])
    np.testing.assert_allclose(
        elbow["load_pressure/elbow/actual_pa"], cap - rod, rtol=0, atol=1e-9 * np.abs(cap).max()
    )
    assert "joint/elbow/desired_rad" in elbow and "joint/elbow/nothing_rad" not in elbow


def test_a_vanes_controller_traces_are_named_by_its_hinge_as_an_arms_joints(wrist):
    """The wrist's impedance traces are ``joint/wrist/...``, ``current/wrist/...``,
    ``torque/wrist/...``; the measured angle is the hinge's MuJoCo coordinate one row earlier
    (the controller measures at the tick's start, the plant's traces are the tick's end),
    bit for bit; the former ``control/wrist/...`` names read the same arrays."""
    from hydromj.sim.machine_control import IMPEDANCE_TRACES

    assert wrist.completed
    for signal in IMPEDANCE_TRACES:
        assert joint_signal_trace(signal, "wrist") in wrist.traces, signal
    measured = wrist["joint/wrist/actual_rad"]
    assert np.array_equal(measured[1:], wrist["qpos_2"][:-1])  # the hinge's qpos, a tick on
    for former, now in (
        ("theta_imp_rad", "joint/wrist/impedance_rad"),
        ("current_ff_a", "current/wrist/feedforward_a"),
        ("contact_torque_nm", "torque/wrist/environment_nm"),
    ):
        assert wrist[f"control/wrist/{former}"] is wrist.traces[now]
    # a hinge the run keeps no trace of reads by its MuJoCo coordinate
    assert wrist["joint/stick/actual_rad"] is wrist.traces["qpos_1"]


def test_the_same_reading_code_serves_the_elbow_the_arm_and_a_vane(elbow, wrist):
    """θ − θ_I by the one vocabulary on the elbow (0.3 s into the paper's contact), the arm's
    shoulder pressing its wall and the wrist on its cycloid: each finite and within 20 mrad
    (the wrist's bound in its own test is 21 mrad over 2 s)."""
    arm = run_one(describe("arm_wall_press").with_changes({"run.duration_s": 0.3}))
    assert arm.completed
    for result, joint in ((elbow, "elbow"), (arm, "shoulder"), (wrist, "wrist")):
        error = _tracking_error_rad(result, joint)
        assert np.isfinite(error) and error < 20e-3, (joint, error)


def test_a_name_no_run_has_is_a_key_error_naming_it(elbow):
    with pytest.raises(KeyError, match="joint/knee/actual_rad"):
        elbow["joint/knee/actual_rad"]


def test_the_aliases_travel_with_the_traces_file(tmp_path):
    """The ``.npz`` keeps the flat names and its metadata the aliases, so a reader of the file
    can name the traces as a live run's result does."""
    path = tmp_path / "elbow.npz"
    spec = describe("free_space").with_changes({"run.duration_s": 0.05})
    with spec.build() as sim:
        sim.run([NpzSink(path)])
    with np.load(path) as stored:
        aliases = json.loads(str(stored["metadata_json"]))["trace_aliases"]
        assert "theta_rad" in stored.files
    assert aliases["joint/elbow/actual_rad"] == "theta_rad"
    assert aliases["current/elbow/applied_a"] == "current_a"
