"""Every script in scripts/ runs in the suite, so none rots: each ``--help`` prints its whole
docstring (the parser of scripts/script_help.py) and writes nothing, and each long script
runs whole in its small mode. The docs files' scripts run whole in tests/test_docs.py, the
pictures' in tests/test_pictures.py, the study summary's in tests/test_findings.py."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "scripts"
HELPERS = ("script_help.py", "readme_numbers.py", "cli_reference.py")
"""The scripts' shared helpers, the pages' number checker and their CLI reference: imported,
not run."""
TRACKED = ("docs", "scenes", "hydromj/paper/specs", "README.md")
"""What a script may write when asked to: ``--help`` must touch none of it."""


def run(script: str, *args: str, cwd: Path | None = None, **env: str):
    """The script run as a user runs it; what it prints is for a person: numbers as numbers
    (no ``np.float64(...)`` of a dict printed raw)."""
    done = subprocess.run(
        [sys.executable, str(SCRIPTS / script), *args],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=cwd,
        env={**os.environ, **env},
    )
    for raw in ("np.float64(", "np.int64(", "np.bool_("):
        assert raw not in done.stdout, f"{script} printed a raw {raw[:-1]}: {done.stdout[:300]}"
    return done


def _stamps() -> dict[Path, int]:
    files = []
    for name in TRACKED:
        path = ROOT / name
        files += [path] if path.is_file() else [p for p in path.rglob("*") if p.is_file()]
    return {path: path.stat().st_mtime_ns for path in files}


@pytest.mark.parametrize(
    "script", sorted(p.name for p in SCRIPTS.glob("*.py") if p.name not in HELPERS)
)
def test_every_scripts_help_is_its_whole_docstring_and_writes_nothing(script, tmp_path):
    before = _stamps()
    done = run(script, "--help", cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    source = (SCRIPTS / script).read_text()
    docstring = source.split('"""')[1].strip()
    assert " ".join(docstring.split()) in " ".join(done.stdout.split())  # not its first line
    assert _stamps() == before and not list(tmp_path.iterdir())


def test_the_benchmark_runs_every_part_small(tmp_path):
    """It crashed in its accuracy table on the arm's and the boom's scenes; now it measures
    the elbow scenes, and the circuit_check script the others."""
    done = run("benchmark.py", "--small", "--json", str(tmp_path / "b.json"))
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads((tmp_path / "b.json").read_text())
    assert report["machine"]["mujoco"] and report["variants"]
    rows = report["accuracy_by_scene"]
    assert all(row["completed"] for row in rows)
    assert {row["scene"] for row in rows} == {"brittle_roof"}  # a break's key named a scene
    assert all(row["break_s"] is not None for row in rows)  # the roof breaks at 0.538 s
    for part in ("substeps", "other_elbows", "open_loop_bdf", "contact_mode", "batch"):
        assert report[part], part


@pytest.mark.parametrize(
    ("script", "parts"),
    [
        ("arm_check.py", ("scenes", "static_balance", "payload", "design", "robust_design")),
        (
            "circuit_check.py",
            (
                "sled",
                "boom",
                "folded_arm",
                "jet_pipe_wrist",
                "wrist_speed",
                "energy_balance",
                "speed",
            ),
        ),
        ("design_check.py", ("rows", "full_loop_agreed", "hand_built_agreed")),
        ("timings.py", ("rule", "sweeps", "startup")),
        ("machine_batch.py", ("batches",)),
        ("machine_targets.py", ("runs", "arm_batch")),
        ("servo_design_check.py", ("points", "kick_error")),
        ("boom_design_check.py", ("rows", "points")),
    ],
)
def test_each_long_script_runs_whole_when_small_and_says_what_it_runs(script, parts, tmp_path):
    out = tmp_path / "report.json"
    done = run(script, "--small", "--json", str(out), cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads(out.read_text())
    for part in parts:
        assert report[part] not in (None, [], {}), part
    if script != "design_check.py":
        assert f"{parts[0]} done in" in done.stderr  # minutes are never silent
    if script == "machine_batch.py":  # every machine, each the same bits on 1 and 2 threads
        rows = report["batches"]
        assert [r["machine"] for r in rows] == ["elbow", "boom", "arm"]
        assert all(r["bit_identical"] for r in rows)
        assert [r["compiled"] for r in rows] == [True, True, True]
        assert all(r["plant_step_bound_real_time"] > 0 for r in rows)
    if script == "machine_targets.py":  # the elbow both ways, an arm, a boom; the arm's batch
        machines = [r["machine"] for r in report["runs"]]
        assert machines == ["elbow", "elbow (one machine)", "arm", "boom"]
        assert all(r["loop"] == "compiled" and r["real_time"] > 0 for r in report["runs"])
        assert report["arm_batch"]["bit_identical"]


def test_the_arm_checks_machine_names_the_versions(tmp_path):
    out = tmp_path / "arm.json"
    assert run("arm_check.py", "--small", "--json", str(out)).returncode == 0
    import mujoco

    assert json.loads(out.read_text())["machine"]["mujoco"] == mujoco.__version__


@pytest.mark.parametrize("script", ["write_scenes.py", "write_paper_specs.py"])
def test_the_writers_check_the_committed_files_without_writing(script):
    before = _stamps()
    done = run(script, "--check")
    assert done.returncode == 0, done.stdout
    assert "is what its definition writes" in done.stdout
    assert _stamps() == before


def test_render_recording_draws_every_machines_recording(tmp_path):
    """A boom's recording used to come out as empty axes with exit 0, then was refused; now
    the elbow's, the boom's, the arm's and a circuit's with the paper's controller on a vane
    are each drawn with their own views, and a file that is no recording is refused in one
    line."""
    from hydromj.cli import main
    from hydromj.resources import MODELS_DIR

    wrist = str(MODELS_DIR / "cylinder_examples" / "jet_pipe_wrist.xml")
    for scene, name, more in (
        ("torsional_wall", "elbow", []),
        ("boom_free_space", "boom", []),
        ("arm_reach", "arm", []),
        (wrist, "wrist", ["--set", "impedance.wrist.trajectory.amplitude_rad=0.2"]),
    ):
        rrd, png = tmp_path / f"{name}.rrd", tmp_path / f"{name}.png"
        assert main(["run", scene, "--duration", "0.7", "--out", str(rrd), *more]) == 0
        drawn = run("render_recording.py", str(rrd), str(png), "--times", "0.3,0.6")
        assert drawn.returncode == 0, drawn.stderr[-2000:]
        assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 50_000
    other = tmp_path / "other.rrd"
    other.write_bytes(b"not a recording")
    refused = run("render_recording.py", str(other), str(tmp_path / "o.png"))
    assert refused.returncode != 0 and not (tmp_path / "o.png").exists()
    assert refused.stderr.count("\n") == 1, refused.stderr


def test_make_pictures_without_a_vulkan_driver_says_so_before_any_picture(tmp_path):
    """It wrote two of its three pictures, then the Rerun viewer panicked."""
    done = run(
        "make_pictures.py",
        "--small",
        "--out",
        str(tmp_path / "pictures"),
        "--maps",
        str(tmp_path / "maps"),
        VK_DRIVER_FILES=str(tmp_path / "no_driver.json"),
    )
    assert done.returncode != 0 and not (tmp_path / "pictures").exists()
    assert done.stderr.count("\n") == 1 and "no Vulkan driver" in done.stderr


def test_reproduce_paper_keeps_where_it_is_told(tmp_path):
    kept = tmp_path / "paper.json"
    done = run("reproduce_paper.py", "--out", str(tmp_path / "paper"), "--keep", str(kept))
    assert done.returncode == 0, done.stderr[-2000:]
    stored = json.loads((ROOT / "docs" / "paper.json").read_text())
    assert json.loads(kept.read_text())["experiments"].keys() == stored["experiments"].keys()


def test_update_readme_check_says_the_readme_is_current():
    done = run("update_readme.py", "--check")
    assert done.returncode == 0, done.stdout
