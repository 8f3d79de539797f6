"""Sweeps over circuit scenes: run descriptions that travel as JSON, keyed by content, the
table of a circuit's metrics, in process and on a Dask LocalCluster."""

from __future__ import annotations

import json

import pyarrow.parquet as pq
import pytest

from hydromj.cli import main
from hydromj.errors import ParameterError
from hydromj.machine_spec import MachineSpec, is_circuit_json
from hydromj.study import Sweep, parse_grid, run_sweep
from hydromj.study.circuit_metrics import CIRCUIT_METRICS
from hydromj.study.sweep import run_block

BASE = MachineSpec("boom_ground").with_changes({"run.duration_s": "1.0"})


def test_a_circuit_spec_travels_as_json_and_keys_by_content():
    spec = BASE.with_changes(
        {
            "supply.ideal": "true",
            "hydraulics.tool.valve.lap_fraction": 0.05,
            "waypoints.boom": "0 0.25 1 0.2",
            "servo.position_gain_a_per_m": 0.1,
        }
    )
    text = spec.to_json()
    assert is_circuit_json(text) and not is_circuit_json('{"scene": "torsional_wall"}')
    again = MachineSpec.from_json(text)
    assert again == spec and again.key() == spec.key()
    assert spec.with_changes({"supply.ideal": "false"}).key() != spec.key()
    # setting a field twice keeps the last: the same run, the same key
    twice = spec.with_changes({"hydraulics.tool.valve.lap_fraction": 0.0})
    assert twice.with_changes({"hydraulics.tool.valve.lap_fraction": 0.05}).key() == spec.key()
    assert spec.value("hydraulics.tool.valve.lap_fraction") == 0.05
    assert spec.value("supply.relief_cracking_pressure_pa") == 2.3e7


def test_a_circuit_block_runs_each_spec_with_its_metrics():
    rows = run_block([BASE.to_json()])
    (row,) = rows
    assert row["key"] == BASE.key() and row["kind"] == "circuit"
    assert set(CIRCUIT_METRICS) <= set(row)
    assert row["error"] == "" and not row["diverged"]
    assert row["peak_pressure_pa"] > 2e7  # pressed onto the ground, the boom cylinder stalls


def test_a_grid_sweep_of_the_boom_is_tabled_and_not_run_twice(tmp_path):
    """Relief setting x servo gain: the peak chamber pressure follows the relief valve's
    setting (no chamber above cracking plus override plus what the accumulator's charge and
    the stall add: 3 bar), a second sweep computes nothing."""
    sweep = Sweep(
        BASE,
        (
            parse_grid("supply.relief_cracking_pressure_pa=1.6e7:2.2e7:2"),
            parse_grid("servo.position_gain_a_per_m=0.1:0.2:2"),
        ),
    )
    report = run_sweep(sweep, tmp_path, progress=None)
    assert report["points"] == 4 and report["computed"] == 4
    rows = pq.read_table(report["table"]).to_pylist()
    assert len({r["key"] for r in rows}) == 4
    for row in rows:
        crack = row["supply.relief_cracking_pressure_pa"]
        assert row["error"] == ""
        assert crack < row["peak_pressure_pa"] < crack + 1e6 + 3e5
    again = run_sweep(sweep, tmp_path, progress=None)
    assert again["computed"] == 0


def test_hydromj_sweep_of_a_circuit_scene_on_a_local_dask_cluster(tmp_path, capsys):
    out = tmp_path / "sweep"
    args = ["sweep", "boom_free_space", "--duration", "0.5", "--out", str(out)]
    args += ["--grid", "hydraulics.boom.valve.lap_fraction=-0.05:0.05:2", "--workers", "2"]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "2 points, 2 computed now" in text and "0 failed" in text
    stored = sorted((out / "runs").glob("*.json"))
    assert len(stored) == 2
    assert all(json.loads(p.read_text())["kind"] == "circuit" for p in stored)


def test_flags_a_circuit_sweep_cannot_take_are_one_line(capsys, tmp_path):
    args = ["sweep", "boom_ground", "--out", str(tmp_path), "--pin-model"]
    args += ["--grid", "servo.position_gain_a_per_m=0.1:0.2:2"]
    assert main(args) == 2
    assert "--pin-model: scene boom_ground is a hydraulic circuit" in capsys.readouterr().err


def test_a_sweep_over_an_unknown_circuit_field_is_refused():
    with pytest.raises(
        ParameterError,
        match=r"--set supply\.pump_size: unknown parameter .pump_size. for SupplyParams",
    ):
        Sweep(BASE, (parse_grid("supply.pump_size=1:2:2"),)).specs()


def test_a_point_whose_fields_clash_is_a_row_with_its_error_and_the_table_is_written(tmp_path):
    """A bore below its rod passes the up-front check (each field is in its range) and fails
    when the run is built: the sweep exited 2 with no table and the block's computed points
    unstored. Now that point is a row with its error, as the elbow's are."""
    short = BASE.with_changes({"run.duration_s": "0.05"})
    sweep = Sweep(short, (parse_grid("hydraulics.boom.cylinder.bore_m=0.03,0.07"),))
    report = run_sweep(sweep, tmp_path, progress=None)
    rows = pq.read_table(report["table"]).to_pylist()
    assert [r["hydraulics.boom.cylinder.bore_m"] for r in rows] == [0.03, 0.07]
    assert "rod" in rows[0]["error"] and rows[1]["error"] == ""
    assert rows[1]["peak_pressure_pa"] > 0


def test_a_sweep_over_a_folded_vanes_rotor_field_writes_its_table(tmp_path):
    """Every run was computed, then writing the table failed: "not a parameter of this
    circuit run"."""
    spec = MachineSpec("arm_free_space").with_changes({"run.duration_s": "0.05"})
    key = "hydraulics.elbow.rotor.shaft_stiffness_nm_rad"
    stiffness = spec.value(key)
    sweep = Sweep(spec, (parse_grid(f"{key}={stiffness:g},{2 * stiffness:g}"),))
    rows = pq.read_table(run_sweep(sweep, tmp_path, progress=None)["table"]).to_pylist()
    assert [r[key] for r in rows] == pytest.approx([stiffness, 2 * stiffness])
    assert all(r["error"] == "" for r in rows)


def test_a_boom_sweep_sets_the_design_rule_beside_the_plant(tmp_path, capsys):
    """Each point's row holds the rule's verdict where the run holds still and whether the
    cylinders still swing over its last second: the shipped servo gain is smooth and still,
    four times it unstable and swinging, and at 2 A/m more unstable still (Newton once left
    the supply's proof pressure there and found no held state) and swinging; the sweep says
    the rule agrees on all three."""
    import pyarrow.parquet as pq

    args = ["sweep", "boom_free_space", "--duration", "6", "--out", str(tmp_path)]
    assert main([*args, "--grid", "servo.position_gain_a_per_m=0.15,0.6,2"]) == 0
    assert "2 oscillating; the design rule agrees on 3 of 3" in capsys.readouterr().out
    rows = pq.read_table(tmp_path / "results.parquet").to_pylist()
    assert [r["rule"] for r in rows] == ["smooth", "unstable", "unstable"]
    assert rows[2]["rule_damping_ratio"] < rows[1]["rule_damping_ratio"] < 0
    assert [r["oscillating"] for r in rows] == [False, True, True]
    assert rows[0]["final_swing"] < 1e-5 < 1e-3 < min(r["final_swing"] for r in rows[1:])


def test_a_short_boom_run_is_not_judged_oscillating_while_its_waypoints_move(tmp_path):
    """At the default 3 s the tool's last waypoint (2.8 s) lies in the final second: the
    swing is the path's own, so ``oscillating`` is None and the rule counts no agreement."""
    import pyarrow.parquet as pq

    args = ["sweep", "boom_free_space", "--out", str(tmp_path)]
    assert main([*args, "--grid", "servo.position_gain_a_per_m=0.15,0.2"]) == 0
    rows = pq.read_table(tmp_path / "results.parquet").to_pylist()
    assert all(r["oscillating"] is None for r in rows)
    assert all(r["final_swing"] > 1e-3 for r in rows)


def test_a_vane_on_a_sine_that_never_stops_is_not_judged_oscillating():
    """The wrist's vane under the paper's controller along a sine (it never comes to rest):
    its swing is the path's own, so the row's ``oscillating`` is None, and the rule is not
    asked (its setpoints move to the run's end), though every servo's last waypoint lies
    more than the swing window before the end. Judged by the waypoints alone, the sine's
    swing had counted as an oscillation."""
    from hydromj.resources import MODELS_DIR

    wrist = MachineSpec(str(MODELS_DIR / "cylinder_examples" / "jet_pipe_wrist.xml"))
    spec = wrist.with_changes(
        {
            "run.duration_s": "2.5",
            "impedance.wrist.trajectory.kind": "sine",
            "impedance.wrist.trajectory.amplitude_rad": "0.2",
        }
    )
    (row,) = run_block([spec.to_json()])
    assert row["error"] == "" and not row["diverged"]
    assert row["final_swing"] > 0.1  # the sine's own swing, 0.4 rad peak to peak
    assert row["oscillating"] is None
    assert row["rule"] == ""
