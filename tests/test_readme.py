"""The README and the guide (docs/guide/*.md) as a reader meets them: the README short, every
`hydromj` command a page shows in a console block run and printing what the page shows,
every Python block run as written, every relative link found, every tied number current,
the CLI reference the parser's, and the public face."""

from __future__ import annotations

import re
import shlex
import sys
from pathlib import Path

import pytest

import hydromj

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
from update_readme import pages  # noqa: E402

README = ROOT / "README.md"
PAGES = pages(ROOT)
README_MOST_LINES = 300
"""The issue's bound: a README a newcomer reads in ten minutes."""


def _blocks(language: str) -> list[tuple[str, str]]:
    """Each ``language`` fenced block of every page: (page name, its text)."""
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for body in re.findall(rf"```{language}\n(.*?)```", text, re.DOTALL):
            found.append((page.relative_to(ROOT).as_posix(), body))
    return found


def _sessions(body: str) -> list[tuple[str, list[str]]]:
    """A console block's commands (``$ ``, a trailing backslash joining the next line) and
    the lines each is shown printing."""
    sessions: list[tuple[str, list[str]]] = []
    lines = iter(body.splitlines())
    for line in lines:
        if line.startswith("$ "):
            command = line[2:]
            while command.endswith("\\"):
                command = command[:-1] + " " + next(lines).strip()
            sessions.append((command, []))
        elif sessions:
            sessions[-1][1].append(line)
    return sessions


CONSOLE = [
    (page, command, shown)
    for page, body in _blocks("console")
    for command, shown in _sessions(body)
]


def test_the_readme_is_short_and_the_guide_has_its_pages():
    assert len(README.read_text(encoding="utf-8").splitlines()) <= README_MOST_LINES
    guide = {p.stem for p in PAGES[1:]}
    for topic in ("plant", "controller", "design_rule", "environments", "circuits", "arm"):
        assert topic in guide
    for topic in ("studies", "recordings", "performance", "run_descriptions", "python_api", "cli"):
        assert topic in guide
    readme = README.read_text(encoding="utf-8")
    for page in PAGES[1:]:  # each page reached from the README
        assert f"(docs/guide/{page.name})" in readme, page.name


def test_every_page_shows_commands_and_python_that_run():
    assert len([c for c in CONSOLE if c[0] == "README.md"]) >= 5
    assert len(_blocks("python")) >= 3


def _shown_pattern(line: str) -> re.Pattern:
    """A shown line as a pattern: ``…`` is what varies from run to run (a wall-clock time)."""
    return re.compile("^" + ".*?".join(re.escape(p) for p in line.split("…")) + "$")


@pytest.mark.parametrize(
    ("page", "command", "shown"),
    CONSOLE,
    ids=[f"{page}: {command[:60]}" for page, command, _ in CONSOLE],
)
def test_a_pages_command_prints_what_the_page_shows(
    page, command, shown, tmp_path, monkeypatch, capsys
):
    """Run as written, from a folder where ``models/`` is the project's (a command may name
    a model by path): each line the page shows is printed, in that order (the page may leave
    lines out)."""
    from hydromj.cli import main

    words = shlex.split(command)
    assert words[0] == "hydromj", f"{page}: a console block runs hydromj commands: {command}"
    (tmp_path / "models").symlink_to(ROOT / "models")
    monkeypatch.chdir(tmp_path)
    main(words[1:])
    printed = capsys.readouterr().out.splitlines()
    at = 0
    for line in (line for line in shown if line.strip()):
        pattern = _shown_pattern(line)
        while at < len(printed) and not pattern.match(printed[at]):
            at += 1
        assert at < len(printed), f"{page}: `{command}` did not print, in order: {line}"
        at += 1


PYTHON = _blocks("python")


@pytest.mark.parametrize(
    ("page", "code"), PYTHON, ids=[f"{p}#{k}" for k, (p, _) in enumerate(PYTHON)]
)
def test_a_pages_python_block_runs_as_written(page, code, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, page, "exec"), {"__name__": "__readme__"})
    assert capsys.readouterr().out.strip()  # each block prints what it found


def test_every_relative_link_of_every_page_is_found():
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
            if "://" in target:
                continue
            assert (page.parent / target).exists(), f"{page.name}: {target}"


def test_import_hydromj_gives_the_user_nouns():
    for name in hydromj.__all__:
        assert getattr(hydromj, name) is not None, name
    assert sorted(hydromj.__all__) == sorted(["__version__", *hydromj._EXPORTS])
    with pytest.raises(AttributeError, match="no attribute 'Nonsense'"):
        _ = hydromj.Nonsense


def test_every_number_the_pages_tie_to_docs_is_current():
    """Every table and number the README and the guide tie to docs/*.json (readme_numbers.py)
    says what the file says now: after a script rewrote a file, `python
    scripts/update_readme.py` brings the pages along, or this fails naming each stale line."""
    from readme_numbers import stale, ties

    total = 0
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        total += ties(text)
        assert stale(text, ROOT / "docs") == [], page.name
    assert total >= 40
    assert ties(README.read_text(encoding="utf-8")) >= 8


def test_the_cli_reference_is_the_parsers():
    """docs/guide/cli.md's reference is `hydromj COMMAND --help` of every command now, and
    names every flag the parser has."""
    import argparse

    from cli_reference import cli_reference, refresh_reference

    from hydromj.cli import build_parser

    page = (ROOT / "docs" / "guide" / "cli.md").read_text(encoding="utf-8")
    assert refresh_reference(page) == page
    reference = cli_reference()

    def flags(parser: argparse.ArgumentParser) -> set[str]:
        found = {o for a in parser._actions for o in a.option_strings}
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    found |= flags(sub)
        return found

    for flag in flags(build_parser()):
        assert flag in reference, flag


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


def test_a_shown_line_that_was_not_printed_fails_the_check():
    """The console check's own matching: ``…`` stands for any text, the rest is literal."""
    pattern = _shown_pattern("simulated  6.000 s in …")
    assert pattern.match("simulated  6.000 s in 0.66 s")
    assert not pattern.match("simulated  5.000 s in 0.66 s")
    assert not _shown_pattern("peak 1.5 (x)").match("peak 1x5 (x)")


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
