"""Every command on one scene of each machine: the elbow (one jet-pipe vane on an ideal
supply, the paper's impedance controller), the boom (three cylinders on one pump, position
servos), the arm (three folded vanes on a pump, the impedance controller per joint) and a
user's model, the wrist (two spool-valve cylinders under servos and a jet-pipe vane under
the paper's impedance controller, one pump): ``run`` with its recording and video, ``spec``
and back, ``run_batch``, ``sweep`` with a failing point, ``view`` and ``design``."""

from __future__ import annotations

import json

import numpy as np
import pytest

import hydromj
from hydromj.cli import main
from hydromj.design.report import SHARED_VERDICT_KEYS
from hydromj.logging.readback import read_rrd
from hydromj.resources import MODELS_DIR
from tests.test_view import virtual_display, watched_view  # noqa: F401 (a fixture)
from tests.utils import explicit_scene

WRIST = str(MODELS_DIR / "cylinder_examples" / "jet_pipe_wrist.xml")
MACHINES = {
    "elbow": ("torsional_wall", "/joint/elbow/actual_rad"),
    "boom": ("boom_ground", "/position/boom/actual_m"),
    "arm": ("arm_wall_press", "/joint/shoulder/actual_rad"),
    "wrist": (WRIST, "/joint/wrist/impedance_rad"),
}
"""Each machine's scene and one trace its recording must hold."""
IMPEDANCE = "impedance.wrist.trajectory.amplitude_rad=0.4"
"""What puts the paper's controller on the wrist's vane."""
SETS = {"wrist": ["--set", IMPEDANCE]}
"""What each machine's commands add (the wrist's controller)."""


def _changes(machine: str) -> dict[str, str]:
    """:data:`SETS` as ``describe``'s changes."""
    words = SETS.get(machine, [])
    return dict(word.split("=", 1) for word in words[1::2])


@pytest.mark.parametrize("machine", sorted(MACHINES))
def test_run_records_and_films_each_machine(machine, tmp_path, capsys):
    scene, trace = MACHINES[machine]
    rrd, video = tmp_path / "run.rrd", tmp_path / "run.mp4"
    args = ["run", scene, "--duration", "0.2", "--out", str(rrd), "--video", str(video)]
    assert main([*args, *SETS.get(machine, [])]) == 0
    assert f"written    {rrd}, {video}" in capsys.readouterr().out
    recording = read_rrd(rrd)
    assert trace in recording
    assert video.stat().st_size > 1000


@pytest.mark.parametrize("machine", sorted(MACHINES))
def test_every_machines_run_offers_what_the_commands_ask_of_it(machine):
    """What ``run``, ``view`` and a sweep's recordings ask of a built run, the same for
    every machine: its model, its recording's views by name, its markers, and a report
    that gathers its numbers as the rows pass and says them (the scene first, the
    simulated time next), as ``hydromj run`` prints it."""
    from hydromj.logging.blueprint import VIEWS

    scene, _ = MACHINES[machine]
    spec = hydromj.describe(scene, {"run.duration_s": "0.05", **_changes(machine)})
    with spec.build() as run:
        assert run.model.nq >= 1
        assert run.recording_views in VIEWS
        assert all(len(marker) == 2 for marker in run.markers().values())
        report = run.report()
        run.run([report], keep_traces=False)
    lines = report.lines(1.0)
    assert lines[0].startswith(f"scene      {run.scene.name} (")
    assert lines[1].startswith("simulated  0.050 s in 1.00 s")
    assert all(np.isfinite(float(word)) for line in lines for word in line.split() if _number(word))


def _number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


@pytest.mark.parametrize("suffix", [".toml", ".json"])
@pytest.mark.parametrize("machine", sorted(MACHINES))
def test_spec_round_trips_for_each_machine(machine, suffix, tmp_path, capsys):
    """``hydromj spec`` prints any machine's run as TOML (or, ``--json``, JSON; a circuit's
    and an arm's were JSON only); ``--spec`` of that file prints it again, the same text,
    and runs it."""
    scene = MACHINES[machine][0]
    change = {
        "elbow": "impedance.torque_gain=20",
        "boom": "servo.position_gain_a_per_m=0.1",
        "arm": "controller.task.force_gain=2",
        "wrist": "impedance.wrist.feedback.kp_a_per_rad=5",
    }[machine]
    as_json = ["--json"] if suffix == ".json" else []
    sets = ["--set", change, "--set", "run.duration_s=0.1", *SETS.get(machine, [])]
    assert main(["spec", scene, *sets, *as_json]) == 0
    text = capsys.readouterr().out
    path = tmp_path / f"run{suffix}"
    path.write_text(text)
    assert main(["spec", "--spec", str(path), *as_json]) == 0
    assert capsys.readouterr().out == text
    assert main(["run", "--spec", str(path), "--out", str(tmp_path / "run.rrd")]) == 0


@pytest.mark.parametrize("machine", sorted(MACHINES))
def test_describe_gives_each_scene_its_description_and_files_give_it_back(machine, tmp_path):
    """``hydromj.describe(scene, changes)`` picks the description the scene's MJCF declares;
    its JSON and its TOML read back by :func:`description_from_file` are the same
    description, with the same key."""
    from hydromj.descriptions import description_from_file, description_from_json

    scene = MACHINES[machine][0]
    spec = hydromj.describe(scene, {"run.duration_s": 0.1, **_changes(machine)})
    expected = {
        "elbow": hydromj.RunSpec,
        "boom": hydromj.MachineSpec,
        "arm": hydromj.ArmSpec,
        "wrist": hydromj.MachineSpec,
    }
    assert type(spec) is expected[machine]
    assert description_from_json(spec.to_json()) == spec
    path = tmp_path / "run.json"
    path.write_text(spec.to_json())
    assert description_from_file(path).key() == spec.key()
    path = tmp_path / "run.toml"
    path.write_text(spec.to_toml())
    assert description_from_file(path) == spec


def test_a_description_of_an_unknown_kind_is_refused_by_name():
    from hydromj.descriptions import description_from_json
    from hydromj.errors import ParameterError

    with pytest.raises(ParameterError, match="kind 'crane' unknown; known: circuit, arm"):
        description_from_json('{"kind": "crane", "scene": "boom_ground"}')


def test_run_batch_takes_every_machine_at_once():
    specs = [
        hydromj.describe(scene, {"run.duration_s": 0.1, **_changes(machine)})
        for machine, (scene, _) in MACHINES.items()
    ]
    results = hydromj.run_batch(specs, threads=2)
    assert [r.ticks for r in results] == [100, 100, 100, 100]
    assert all(r.error is None for r in results)


def _failing_grid(machine: str, tmp_path) -> tuple[str, list[str]]:
    """A scene and a two-point grid whose second point fails: the elbow stepped by explicit
    Euler past its shaft's limit, the boom's and the arm's pumps overfilling their supplies
    past the proof pressure."""
    if machine == "elbow":
        return str(explicit_scene(tmp_path)), ["--grid", "run.timestep_s=2.5e-4,1e-3"]
    grid = ["--grid", "supply.pump_flow_m3_s=1e-4,0.01", *SETS.get(machine, [])]
    if machine == "arm":
        grid = ["--set", "supply.ideal=false", *grid]
    return MACHINES[machine][0], grid


@pytest.mark.parametrize("machine", sorted(MACHINES))
def test_sweep_keeps_a_failing_point_as_a_row_on_each_machine(machine, tmp_path, capsys):
    import pyarrow.parquet as pq

    scene, grid = _failing_grid(machine, tmp_path)
    out = tmp_path / "sweep"
    assert main(["sweep", scene, "--duration", "0.3", "--out", str(out), *grid]) == 0
    assert "2 points, 2 computed now" in capsys.readouterr().out
    rows = pq.read_table(out / "results.parquet").to_pylist()
    assert len(rows) == 2
    assert rows[0]["error"] == ""
    assert "diverged at t =" in rows[1]["error"]


@pytest.mark.parametrize("machine", sorted(MACHINES))
def test_view_shows_each_machine_under_xvfb(machine, virtual_display):  # noqa: F811
    """``hydromj view SCENE --duration 1.5`` on a virtual display: it exits 0 by itself and
    what it draws is not a blank screen."""
    more = tuple(SETS.get(machine, []))
    assert watched_view(virtual_display, 1.5, scene=MACHINES[machine][0], more=more)


@pytest.mark.parametrize("machine", sorted(MACHINES))
def test_design_judges_each_machine(machine, capsys):
    """``hydromj design --json``: each machine's shipped scene is smooth (exit 0), the
    verdict from the tick that runs (the elbow's MuJoCo loop, the boom's servos, the arm's
    impedance controller, the wrist's servos and its vane's impedance controller)."""
    scene = MACHINES[machine][0]
    assert main(["design", scene, "--json", *SETS.get(machine, [])]) == 0
    verdict = json.loads(capsys.readouterr().out)["full_loop"]
    assert set(SHARED_VERDICT_KEYS) <= set(verdict)  # one shape for every machine
    assert verdict["state"] in ("smooth", "quiet") and verdict["stable"] is True
    assert np.isfinite(verdict["spectral_radius"]) and verdict["spectral_radius"] < 1.0
    if machine != "elbow":  # one rule for every machine with a circuit: its held forces
        assert all(np.isfinite(force) for force in verdict["forces"].values())
        assert (verdict["wrench"] is None) == (machine != "arm")  # the arm's wrist sensor's


@pytest.mark.parametrize("machine", ["boom", "arm"])
def test_params_lists_a_circuits_and_an_arms_run_settings(machine, capsys):
    """``hydromj params`` of a circuit or an arm listed no ``run.*`` group, though the run
    takes four: each now with its unit, range and value (the scene's step where none is set)."""
    scene = MACHINES[machine][0]
    assert main(["params", scene, "--set", "run.duration_s=0.5"]) == 0
    table = capsys.readouterr().out.splitlines()
    at = table.index("# run (--set run.*)")
    rows = {line.split()[0]: line.split()[1] for line in table[at + 1 : at + 5]}
    step = {"boom": "0.0005", "arm": "0.00025"}[machine]
    assert rows == {
        "duration_s": "0.5",
        "control_rate_hz": "1000",
        "timestep_s": step,
        "fast_path": "true",
    }
