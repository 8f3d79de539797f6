"""One face: every place a person reads shows a quantity in the unit the guide's table gives
(hydromj.display), one flag name per meaning, and a near miss of any name a user types gets
the nearest spelling."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from hydromj.cli import build_parser, main
from hydromj.display import DISPLAY_UNITS, shown
from hydromj.logging.blueprint import VIEWS
from hydromj.logging.layout import series_for

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))


def test_the_guides_units_table_is_the_display_units():
    from cli_reference import units_table

    page = (ROOT / "docs" / "guide" / "cli.md").read_text(encoding="utf-8")
    assert units_table() in page
    for quantity, unit in DISPLAY_UNITS.items():
        assert f"| {quantity} | {unit.unit} | {unit.si_unit} |" in page


def test_shown_turns_si_into_the_display_unit():
    assert shown("pressure", 2.1e7, ".1f") == "210.0 bar"
    assert shown("flow", 1e-3, ".0f") == "60 L/min"
    assert shown("energy", 93960.0, ".2f") == "93.96 kJ"
    assert shown("angle error", 0.00223, ".2f") == "2.23 mrad"


def test_a_recordings_plots_show_pressure_flow_and_energy_in_the_display_units():
    """Every view title and every traced series' label: pressures in bar, flows in L/min,
    energies in kJ; none in MPa, Pa, m³/s or J."""
    titles = [title for views in VIEWS.values() for title, _ in views]
    for title in titles:
        assert not re.search(r"\[(MPa|Pa|J|m\^3/s)\]", title), title
        assert "MPa" not in title, title
    cases = {
        "pressure/boom/cap_pa": "[bar]",
        "supply/pump_flow_m3_s": "[L/min]",
        "energy/pump_j": "[kJ]",
    }
    for name, unit in cases.items():
        series = series_for(name)
        assert series.label.endswith(unit), series
    assert series_for("pressure/boom/cap_pa").scale == 1e-5
    assert series_for("p1_pa", "p1_pa").label.endswith("[bar]")


def test_a_runs_summary_and_the_design_report_speak_bar_and_newtons(tmp_path, capsys):
    out = tmp_path / "r.rrd"
    assert main(["run", "boom_press", "--set", "run.duration_s=0.2", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert " bar" in printed and "MPa" not in printed and " kN," not in printed
    assert re.search(r"max \|force\| \d+ N", printed)
    assert main(["run", "--duration", "0.2", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "max |θ − θ_I|" in printed and "mrad" in printed and "theta" not in printed
    main(["design", "boom_press"])
    assert re.search(r"contact    at 2\.4 s: boom -?\d+ N,", capsys.readouterr().out)


def test_one_flag_name_per_meaning():
    """``--out`` is where a command writes (a recording or a folder), everywhere it is taken;
    no command has a ``--record``; a sweep's number of recordings is ``--recordings``."""
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    options = {
        name: {o for a in p._actions for o in a.option_strings} for name, p in sub.choices.items()
    }
    assert all("--record" not in flags for flags in options.values())
    assert "--out" in options["view"] and "--out" in options["run"]
    assert "--recordings" in options["sweep"]


@pytest.mark.parametrize(
    ("argv", "suggestion"),
    [
        (["run", "--set", "impedance.torque_gan=3"], "did you mean torque_gain"),
        (["run", "--set", "torque_gan=3"], "did you mean torque_gain"),
        (["run", "--set", "impedanc.torque_gain=3"], "did you mean impedance?"),
        (["run", "torsional_wal"], "did you mean torsional_wall?"),
        (["run", "--set", "controller=impedanc"], "did you mean impedance?"),
        (["run", "boom_press", "--set", "controller.space=jont"], "did you mean joint?"),
        (["run", "boom_press", "--set", "controller.task.mass_k=3"], "did you mean mass_kg?"),
        (["run", "boom_press", "--set", "surface.stiffnes_n_m=3"], "did you mean stiffness_n_m"),
    ],
)
def test_a_near_miss_gets_the_nearest_spelling(argv, suggestion, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("hydromj: error: ") and err.count("\n") == 1
    assert suggestion in err


def test_a_ratios_range_error_ends_without_a_stray_unit(capsys):
    assert main(["run", "--set", "impedance.torque_gain=-3"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("[0, 1e+06]"), err


def test_scene_new_takes_the_names_the_scene_list_gives(tmp_path, capsys):
    """`hydromj scenes` lists torsional_wall and damped_wall; `scene new` takes those names as
    well as the kinds (wall), each from that scene's own environment."""
    from hydromj.environments.builder import BUILTIN

    assert main(["scene", "new", "damped_wall", "--out", str(tmp_path / "d.xml")]) == 0
    assert f"B_e = {BUILTIN['damped_wall'].damping_nm_s_rad:g} N·m·s/rad" in capsys.readouterr().out
    assert main(["scene", "new", "torsional_wall", "--out", str(tmp_path / "t.xml")]) == 0
    assert main(["scene", "new", "wall", "--out", str(tmp_path / "w.xml")]) == 0
    numbers = [
        [line for line in (tmp_path / n).read_text().splitlines() if "hydromj:environment:" in line]
        for n in ("t.xml", "w.xml")
    ]
    assert numbers[0] == numbers[1]


def test_a_recording_shows_no_empty_view_and_legends_sit_in_their_corners():
    """An elbow pressing a fixed wall traces no ``environment/``: its recording leaves that
    view out (θ − reference, derived from ``joint/``, stays); the elbow's views put their
    legends in the corners the runs leave empty."""
    from hydromj.logging.blueprint import LEGEND_CORNERS, PLOTS, _legend
    from hydromj.logging.rerun_sink import views_with_data

    names = [
        "time_s",
        "joint/elbow/actual_rad",
        "current/elbow/applied_a",
        "torque/elbow/environment_nm",
    ]
    kept = [entity for _, entity in views_with_data(PLOTS, names)]
    assert kept == ["joint", "tracking", "current", "torque"]
    for entity in LEGEND_CORNERS:
        assert _legend(entity) is not None
    assert _legend("sensor") is None


def test_a_near_miss_in_a_scene_or_a_run_description_gets_the_nearest_spelling(tmp_path, capsys):
    scene = (ROOT / "scenes" / "boom_press.xml").read_text(encoding="utf-8")
    scene = scene.replace('"hydromj:ground"', '"hydromj:groud"')
    path = tmp_path / "boom.xml"
    path.write_text(scene.replace("../models", str(ROOT / "models")), encoding="utf-8")
    assert main(["run", str(path)]) == 2
    assert "did you mean hydromj:ground" in capsys.readouterr().err
    spec = tmp_path / "d.toml"
    spec.write_text('kind = "arm"\nscene = "boom_press"\n[controler]\nspace = "joint"\n')
    assert main(["run", "--spec", str(spec)]) == 2
    assert "did you mean controller?" in capsys.readouterr().err


def test_a_parameters_label_gives_the_unit_its_field_declares():
    """The maps name a swept field's unit from its name's SI suffix: for every field the
    parameter sets declare (param()'s unit), the label's unit is that one (a pressure shown
    in bar), so a suffix the table lacks cannot label an axis wrong in silence."""
    import dataclasses
    import importlib

    from hydromj.display import parameter_label

    modules = [
        "hydromj.params",
        "hydromj.circuit_params",
        "hydromj.arm_params",
        "hydromj.environments.ground",
        "hydromj.environments.wall",
        "hydromj.environments.spring_paddle",
        "hydromj.environments.swaying_pole",
        "hydromj.environments.brittle_roof",
        "hydromj.control.impedance_filter",
        "hydromj.control.task_space",
        "hydromj.control.arm_controller",
        "hydromj.control.feedback",
        "hydromj.control.trajectories",
        "hydromj.control.pd_servo",
        "hydromj.control.servo",
        "hydromj.control.cylinder_model",
        "hydromj.control.reduced_model",
    ]
    checked = 0
    for module in modules:
        for cls in vars(importlib.import_module(module)).values():
            if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
                continue
            for field in dataclasses.fields(cls):
                unit = field.metadata.get("unit")
                if not unit or field.metadata.get("flag"):
                    continue
                declared = unit.replace("^3", "³").replace("^2", "²")
                shown_as = parameter_label(f"group.{field.name}")[0].rsplit("[", 1)[1][:-1]
                assert shown_as == ("bar" if declared == "Pa" else declared), (cls, field.name)
                checked += 1
    assert checked > 100
