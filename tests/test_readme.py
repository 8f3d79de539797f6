"""The README's Python blocks run as they are written, and the public face holds."""

import re
from pathlib import Path

import pytest

import hydromj

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.DOTALL)


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 2


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{k}" for k in range(len(BLOCKS))])
def test_readme_python_block_runs_as_written(code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, str(README), "exec"), {"__name__": "__readme__"})
    assert capsys.readouterr().out.strip()  # each block prints what it found


def test_import_hydromj_gives_the_user_nouns():
    for name in hydromj.__all__:
        assert getattr(hydromj, name) is not None, name
    assert sorted(hydromj.__all__) == sorted(["__version__", *hydromj._EXPORTS])
    with pytest.raises(AttributeError, match="no attribute 'Nonsense'"):
        _ = hydromj.Nonsense


def test_every_number_the_readme_ties_to_docs_is_current():
    """Every table and number tied to docs/*.json (readme_numbers.py) says what the file says
    now: after a script rewrote a file, `python scripts/update_readme.py` brings the README
    along, or this fails naming each stale line."""
    from readme_numbers import stale, ties

    text = README.read_text(encoding="utf-8")
    assert ties(text) >= 40
    assert stale(text, README.parent / "docs") == []


def test_a_stale_number_is_caught(tmp_path):
    import json

    from readme_numbers import refresh, stale

    (tmp_path / "x.json").write_text(json.dumps({"a": [1.23456, {"b": 0.5}]}))
    text = "peak 1.23<!-- docs:x.json a/0 .3g --> N·m, 50<!-- docs:x.json a/1/b %.0f --> %\n"
    assert stale(text, tmp_path) == []
    assert stale(text.replace("1.23<", "1.24<"), tmp_path) != []
    assert refresh(text.replace("1.23<", "9<"), tmp_path) == text
    orphan = text.replace("1.23<", "x<")  # a tie with no number would never be checked
    assert any("has no number before it" in line for line in stale(orphan, tmp_path))
    (tmp_path / "t.json").write_text(json.dumps({"variants": []}))
    grown = "<!-- docs:t.json benchmark_table -->\n<!-- /docs -->\n"
    assert stale(grown, tmp_path) != []  # a table that gains lines is caught, not a crash


DESIGN_BLOCKS = re.findall(
    r"```text\n\$ hydromj (design[^\n]*)\n(.*?)```", README.read_text(encoding="utf-8"), re.S
)


@pytest.mark.parametrize("command, shown", DESIGN_BLOCKS, ids=[c for c, _ in DESIGN_BLOCKS])
def test_the_readme_shows_what_design_prints(command, shown, capsys):
    import shlex

    from hydromj.cli import main

    main(shlex.split(command))
    printed = capsys.readouterr().out
    for line in shown.splitlines():
        assert line in printed, line


def test_the_speed_targets_are_marked_from_the_numbers():
    """The targets table says met or missed from the benchmark's numbers, never by hand."""
    from readme_numbers import speed_targets_table

    report = {
        "variants": [{"variant": "compiled loop", "ratio_to_floor": 2.9}],
        "batch": [
            {"threads": 1, "runs": 64, "sim_s_per_wall_s": 100.0},
            {"threads": 2, "runs": 64, "sim_s_per_wall_s": 190.0},
        ],
        "one_run": {"marginal_real_time_factor": 120.0},
        "batch_fixed_cost_s": 0.012,
        "startup_process_s": {"run_s": 0.8, "numpy_mujoco_s": 0.25},
    }
    rows = speed_targets_table(report).splitlines()[2:]
    marks = [row.rstrip(" |").rsplit("| ", 1)[1] for row in rows]
    assert marks == ["met", "missed", "met", "missed", "met", "met"]


def test_the_machine_targets_are_marked_from_the_numbers():
    """The one-machine targets table says met or missed from the numbers beyond each run's
    fixed cost, the elbow through the one machine against the elbow's own, never by hand."""
    from readme_numbers import machine_targets_table

    def run(machine, speed, target=None):
        return {
            "machine": machine,
            "scene": "s",
            "real_time": speed / 2,
            "marginal_real_time": speed,
            "target_real_time": target,
            "plant_step_bound_real_time": 99.0,
        }

    report = {
        "runs": [
            run("elbow", 50.0),
            run("elbow (one machine)", 51.0),
            run("arm", 29.0, 30.0),
            run("boom", 60.0, 60.0),
        ],
        "arm_batch": {
            "runs": 64,
            "scene": "s",
            "speedup_2_threads": 1.9,
            "bit_identical": False,
            "target_speedup_2_threads": 1.8,
        },
    }
    rows = machine_targets_table(report).splitlines()[2:]
    marks = [row.split("|")[-2].strip() for row in rows]
    assert marks == ["", "met", "missed", "met", "missed"]
    report["runs"][2]["marginal_real_time"] = None  # the longer run took no longer: no mark
    row = machine_targets_table(report).splitlines()[4]
    assert "| — |" in row and row.split("|")[-2].strip() == ""
