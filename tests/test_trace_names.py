"""One trace vocabulary: the elbow, an arm and a circuit's impedance vane keep their traces by
the same names (``joint/JOINT/...``, ``current/JOINT/...``, ``pressure/ACTUATOR/...``); the
elbow's flat names and a vane's former ones still read (a Result, a sink's chunk, a file read
back); a name no run has is refused by name, and so is a file that holds no traces."""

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


def test_the_elbows_traces_are_kept_in_the_one_vocabulary_and_read_by_their_flat_names(elbow):
    """The elbow's run keeps every trace by its one vocabulary's name (the joint's by the
    hinge's name, ``elbow``; the chambers' and the jet pipe's by the actuator's, ``valve``)
    and reads each by its flat name too, the very array; P_L = P1 − P2 holds between the
    names (the plant computes it so)."""
    assert elbow.completed
    flat_kept = [n for n in elbow.traces if "/" not in n and n != "time_s"]
    assert all(n.startswith("qpos_") for n in flat_kept), flat_kept
    for flat, template in JOINT_SIGNALS.items():
        if template.format("elbow") in elbow.traces:
            assert elbow[flat] is elbow.traces[template.format("elbow")], flat
    assert elbow["valve/valve/current_a"] is elbow["current_a"]
    assert elbow["vane_angle_rad"] is elbow.traces["rotor/valve/angle_rad"]
    cap, rod = elbow["pressure/valve/cap_pa"], elbow["pressure/valve/rod_pa"]
    assert cap is elbow["p1_pa"] and rod is elbow["p2_pa"]
    np.testing.assert_allclose(
        elbow["load_pressure/elbow/actual_pa"], cap - rod, rtol=0, atol=1e-9 * np.abs(cap).max()
    )
    assert "theta_des_rad" in elbow and "joint/elbow/nothing_rad" not in elbow


def test_a_vanes_controller_traces_are_named_by_its_hinge_as_an_arms_joints(wrist):
    """The wrist's impedance traces are ``joint/wrist/...``, ``current/wrist/...``,
    ``torque/wrist/...``; the angle the controller measured is the row's MuJoCo coordinate of
    the hinge, bit for bit (every trace of a row is the tick's start); the former
    ``control/wrist/...`` names read the same arrays."""
    from hydromj.sim.machine_control import IMPEDANCE_TRACES

    assert wrist.completed
    for signal in IMPEDANCE_TRACES:
        assert joint_signal_trace(signal, "wrist") in wrist.traces, signal
    measured = wrist["joint/wrist/actual_rad"]
    assert np.array_equal(measured, wrist["qpos_2"])  # one row time: the tick's start
    assert wrist["time_s"][0] == 0.0 and measured[0] == 0.0  # the first row is the start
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
    """The ``.npz`` keeps the one vocabulary's names and its metadata the flat ones, so a
    reader of the file can name the traces as the paper does."""
    path = tmp_path / "elbow.npz"
    spec = describe("free_space").with_changes({"run.duration_s": 0.05})
    with spec.build() as sim:
        result = sim.run([NpzSink(path)])
    with np.load(path) as stored:
        aliases = json.loads(str(stored["metadata_json"]))["trace_aliases"]
        assert set(stored.files) >= set(result.traces)
        angle = stored[aliases["theta_rad"]]
    assert aliases["theta_rad"] == "joint/elbow/actual_rad"
    assert aliases["current_a"] == "current/elbow/applied_a"
    assert np.array_equal(angle, result["theta_rad"])


def test_a_file_that_holds_no_traces_is_refused_by_name(tmp_path):
    from hydromj import read_traces
    from hydromj.errors import OutputError

    other = tmp_path / "other.npz"
    other.write_bytes(b"not an npz")
    with pytest.raises(OutputError, match=r"other\.npz"):
        read_traces(other)
    np.savez(tmp_path / "bare.npz", x=np.zeros(3))  # an .npz, not a run's
    with pytest.raises(OutputError, match=r"bare\.npz.*metadata_json"):
        read_traces(tmp_path / "bare.npz")


def test_a_sink_of_the_users_reads_a_chunk_by_the_flat_names_too():
    """A sink written against the flat names (``chunk["theta_rad"]``, ``"p1_pa" in chunk``,
    ``chunk.get``) gets the traces the chunk keeps by the one vocabulary's names."""
    seen = {}

    class Flat:
        def open(self, names, metadata):
            seen["names"] = tuple(names)

        def write(self, chunk):
            assert "theta_rad" in chunk and "p1_pa" in chunk and "nothing_rad" not in chunk
            assert chunk["theta_rad"] is chunk["joint/elbow/actual_rad"]
            assert chunk.get("p2_pa") is chunk["pressure/valve/rod_pa"]
            assert chunk.get("nothing_rad") is None
            seen.setdefault("rows", 0)
            seen["rows"] += len(chunk["theta_rad"])

        def close(self, result):
            pass

    spec = describe("free_space").with_changes({"run.duration_s": 0.05})
    with spec.build() as sim:
        sim.run([Flat()])
    assert seen["rows"] == 50 and "joint/elbow/actual_rad" in seen["names"]
