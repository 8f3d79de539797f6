"""The README's measured numbers, tied to the ``docs/*.json`` files the scripts write.

Two kinds of ties, both invisible in the rendered Markdown:

- a **block**, a table rendered whole from one file::

      <!-- docs:paper.json step_table -->
      | ζ_d | ... |
      <!-- /docs -->

- an **inline number**, the value of one entry in a format::

      19.94<!-- docs:paper.json experiments/contact_cycloid_pd/contact/peak_torque_nm .4g -->

  (the path is ``/``-separated, list entries by index; a format starting with ``%`` shows
  the value × 100, with ``m`` × 1000).

:func:`refresh` writes every tie from the files (``python scripts/update_readme.py``), and
:func:`stale` lists every tie whose text is not what its file says now: a test fails on
any, so a number in the README is never older than the file it comes from.
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from hydromj.errors import ParameterError

BLOCK = re.compile(
    r"(?P<open><!-- docs:(?P<file>[\w.-]+) (?P<renderer>\w+) -->\n)"
    r"(?P<body>.*?)(?P<close><!-- /docs -->)",
    re.S,
)
INLINE = re.compile(
    # A sign right after another tie's "-->" is a range's dash, not part of the number.
    r"(?P<value>(?<!>)[−+-]?[0-9][0-9.,]*(?:e[−+-]?[0-9]+)?)"
    r"(?P<tie><!-- docs:(?P<file>[\w.-]+) (?P<path>[^ ]+) (?P<format>[^ ]+) -->)"
)


def _renderers() -> dict[str, Callable[[Any], str]]:
    from hydromj.paper.environments import table_markdown
    from hydromj.paper.reproduce import contact_table, step_table

    return {
        "step_table": step_table,
        "contact_table": contact_table,
        "environment_table": table_markdown,
        "benchmark_table": benchmark_table,
        "versions_line": versions_line,
        "machine_line": machine_line,
        "step_accuracy_table": step_accuracy_table,
        "speed_targets_table": speed_targets_table,
        "machine_targets_table": machine_targets_table,
        "other_elbows_table": other_elbows_table,
        "contact_mode_table": contact_mode_table,
        "ablation_table": ablation_table,
        "full_loop_table": full_loop_table,
        "damping_table": damping_table,
        "cutoff_table": cutoff_table,
        "relay_table": relay_table,
        "circuit_table": circuit_table,
        "arm_scene_table": arm_scene_table,
        "arm_balance_table": arm_balance_table,
        "arm_design_table": arm_design_table,
        "boom_design_table": boom_design_table,
        "boom_grading_table": boom_grading_table,
        "boom_ground_table": boom_ground_table,
        "arm_joint_table": arm_joint_table,
        "arm_nominal_table": arm_nominal_table,
        "arm_robust_design_table": lambda report: arm_design_table(report, "robust_design"),
    }


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A Markdown table: the header's cells, a rule, one line per row."""
    lines = ["| " + " | ".join(str(cell) for cell in line) + " |" for line in [header, *rows]]
    lines.insert(1, "|" + "---|" * len(header))
    return "\n".join(lines) + "\n"


def _minus(text: str) -> str:
    """A printed number with a true minus sign."""
    return text.replace("-", "−")


def damping_table(report: dict[str, Any]) -> str:
    """Eq. 18 against the §5.2 contact over B_d (scripts/controller_table.py), Markdown."""
    rows = report["damping"]
    minimum = next(r for r in rows if r["eq18_holds"])

    def verdict(r: dict[str, Any]) -> str:
        held = "holds" if r["eq18_holds"] else "violated"
        return held + (" (the minimum)" if r is minimum else "")

    header = ["B_d [lb-in·s/rad]", "eq. 18", "contact ζ", "bounces", "torque swings > 2 %"]
    return markdown_table(
        [*header, "peak over settled"],
        (
            [
                f"{r['damping_lb_in_s_rad']:g}",
                verdict(r),
                f"{r['contact_damping_ratio']:.2f}",
                r["bounces"],
                r["swings"],
                _percent(r["overshoot_fraction"]),
            ]
            for r in rows
        ),
    )


def _signed_percent(fraction: float) -> str:
    return _minus(f"{100 * fraction:+.2f} %")


def cutoff_table(report: dict[str, Any]) -> str:
    """The robust variant's cut-off against range and impact (scripts/controller_table.py)."""
    rows = report["robust"]["cutoffs"]
    return markdown_table(
        ["cut-off [Hz]", *(f"{r['cutoff_hz']:g}" for r in rows)],
        [
            ["plant settles at K_e = 600, K_f 50"]
            + ["yes" if r["settles_at_600"] else "no" for r in rows],
            ["§5.2 settled torque vs the paper's"]
            + [_signed_percent(r["settled_vs_paper"]) for r in rows],
            ["§5.2 peak torque vs the paper's"]
            + [_signed_percent(r["peak_vs_paper"]) for r in rows],
        ],
    )


def _percent(fraction: float) -> str:
    """A share in % with two significant figures, whole numbers from 10 % on."""
    value = 100 * fraction
    return f"{value:.0f} %" if abs(value) >= 10 else f"{value:.2g} %"


def full_loop_table(report: dict[str, Any]) -> str:
    """The full-loop rule beside the plant (scripts/full_loop_table.py), Markdown."""
    header = ["K_e [N·m/rad]", "K_f", "B_d [N·m·s/rad]", "eq. 18", "full loop"]
    header += ["least damped mode", "plant: settled ripple", "contact losses"]
    return markdown_table(
        header,
        (
            [
                f"{r['environment']['stiffness_nm_rad']:g}",
                f"{r['impedance']['torque_gain']:g}",
                f"{r['impedance']['damping_nm_s_rad']:.3g}",
                "holds" if r["eq18_holds"] else "violated",
                r["full_loop"],
                f"{r['full_loop_frequency_hz']:.1f} Hz, ζ "
                + _minus(f"{r['full_loop_damping_ratio']:.2f}"),
                _percent(r["ripple_fraction"]),
                r["contact_losses"],
            ]
            for r in report["rows"]
        ),
    )


RELAY_CASES = ("all_relays", "no_friction", "no_play", "neither")


def _ripple(fraction: float) -> str:
    """A ripple as a share of the torque, "< 0.01 %" below a ten-thousandth (still)."""
    return "< 0.01 %" if fraction < 1e-4 else _percent(fraction)


def relay_table(report: dict[str, Any]) -> str:
    """What each relay does to the kicked settled contact (scripts/relay_check.py), Markdown:
    the ripple after the largest kick, a share of the settled torque."""
    header = ["point", "linear loop", "rule", "plant (its ripple)", "kicked: all relays"]
    return markdown_table(
        [*header, "no friction", "no play", "neither"],
        (
            [
                r["point"],
                f"{r['linear']} (ζ {_minus(format(r['linear_damping_ratio'], '.2f'))})",
                r["rule"],
                f"{r['plant']} ({_ripple(r['plant_ripple_fraction'])})",
                *(_ripple(r["kicked"][case]["ripple_fraction"]) for case in RELAY_CASES),
            ]
            for r in report["rows"]
        ),
    )


ABLATION_RUNS = {
    "step_zeta_0.6": "§5.1 ζ_d = 0.6",
    "step_zeta_1.0": "§5.1 ζ_d = 1.0",
    "step_zeta_1.6": "§5.1 ζ_d = 1.6",
    "contact_cycloid": "§5.2 contact",
}


def ablation_table(rows: list[dict[str, Any]]) -> str:
    """The reduced model's ablation (scripts/reduced_model_ablation.py), Markdown."""
    by = {(r["experiment"], r["model"]): r for r in rows}
    cells = []
    for name, label in ABLATION_RUNS.items():
        nominal, paper = by[(name, "nominal")], by[(name, "paper eqs. 9-10")]
        errors = [r[k] for k in ("max_error_rad", "settled_error_rad") for r in (nominal, paper)]
        cells.append([label, *(f"{e:.4f} rad" for e in errors)])
    header = ["run", "max abs(θ − θ_I), nominal model", "paper's eqs. 9-10", "settled, nominal"]
    return markdown_table([*header, "paper's eqs. 9-10"], cells)


BENCHMARK_LABELS = {
    "floor": "floor (bare MuJoCo, plain motor, no callbacks)",
    "native step": "native step (compiled hydraulics, no controller)",
    "plain": "plain (hydraulics and loop in Python)",
    "python loop": "python loop (compiled hydraulics, Python ticks)",
    "compiled loop": "compiled loop (the default)",
}


def versions_line(report: dict[str, Any]) -> str:
    """The versions a report was made on (its ``versions``, or its ``machine``'s), a line."""
    found = report.get("versions") or report.get("machine") or {}
    names = ("hydromj", "python", "mujoco", "numpy", "scipy", "numba", "rerun-sdk")
    return ", ".join(f"{n} {found[n]}" for n in names if n in found) + "\n"


def machine_line(report: dict[str, Any]) -> str:
    """The machine a report was measured on and its versions, a line."""
    machine = report["machine"]
    return f"{machine['cpu']}, {machine['cores']} cores; {versions_line(report)}"


def benchmark_table(report: dict[str, Any]) -> str:
    """The benchmark's variants, one row each (Markdown)."""
    header = ["variant", "µs per MuJoCo step", "wall s per simulated s", "real-time factor"]
    return markdown_table(
        [*header, "× floor", "max abs(θ − θ_ref) [rad]"],
        (
            [
                BENCHMARK_LABELS.get(row["variant"], row["variant"]),
                f"{row['us_per_step']:.1f}",
                f"{row['wall_s_per_sim_s']:.4f}",
                f"{row['real_time_factor']:.2f}",
                f"{row['ratio_to_floor']:.1f}",
                f"{row['max_angle_error_rad']:.1e}" if row["max_angle_error_rad"] else "—",
            ]
            for row in report["variants"]
        ),
    )


def machine_targets_table(report: dict[str, Any]) -> str:
    """Every shipped machine's run with its recording against the one-machine targets
    (``scripts/machine_targets.py``): the whole run's speed, the speed beyond its fixed cost
    (marked met or missed from the numbers themselves) and the bound its plant's step sets
    alone; then the arm's batch (Markdown)."""
    own = next(row for row in report["runs"] if row["machine"] == "elbow")["marginal_real_time"]
    rows = []
    for row in report["runs"]:
        # None: the longer run took no longer (the script's noise), so no speed and no mark
        speed = row["marginal_real_time"]
        if row["machine"] == "elbow":
            target, met = "the reference", None
        elif row["machine"].startswith("elbow"):
            target = "the elbow's own" if own is None else f"≥ {own:.1f} × (the elbow's own)"
            met = None if speed is None or own is None else speed >= own
        else:
            target = f"≥ {row['target_real_time']:g} ×"
            met = None if speed is None else speed >= row["target_real_time"]
        rows.append(
            [
                row["machine"],
                f"`{row['scene']}`",
                f"{row['real_time']:.1f} ×",
                "—" if speed is None else f"{speed:.1f} ×",
                target,
                f"{row['plant_step_bound_real_time']:.0f} ×",
                "" if met is None else ("met" if met else "missed"),
            ]
        )
    batch = report["arm_batch"]
    speedup, goal = batch["speedup_2_threads"], batch["target_speedup_2_threads"]
    same = ", the same bits" if batch["bit_identical"] else ", other bits"
    rows.append(
        [
            "arm",
            f"`run_batch`, {batch['runs']} runs of `{batch['scene']}`, 1 to 2 threads",
            "",
            f"{speedup:.2f} ×{same}",
            f"≥ {goal:g} ×, the same bits",
            "",
            "met" if speedup >= goal and batch["bit_identical"] else "missed",
        ]
    )
    header = ["machine", "run", "whole run", "beyond the fixed cost", "target", "step alone", ""]
    return markdown_table(header, rows)


def speed_targets_table(report: dict[str, Any]) -> str:
    """The compiled tick's speed targets (issue 19) against the benchmark's numbers, each
    marked met or missed from the numbers themselves (Markdown)."""
    variant = {row["variant"]: row for row in report["variants"]}["compiled loop"]
    batch = {(b["threads"], b["runs"]): b["sim_s_per_wall_s"] for b in report["batch"]}
    one, two = batch[(1, max(r for _, r in batch))], batch[(2, max(r for _, r in batch))]
    start = report["startup_process_s"]
    rows = [
        (
            "one run of the 3 s contact spec with its `.rrd`, beyond the fixed cost",
            "≥ 100 × real time",
            report["one_run"]["marginal_real_time_factor"] >= 100,
            f"{report['one_run']['marginal_real_time_factor']:.1f} ×",
        ),
        (
            "per-run fixed cost in a batch",
            "≤ 10 ms",
            report["batch_fixed_cost_s"] <= 0.010,
            f"{report['batch_fixed_cost_s'] * 1e3:.1f} ms",
        ),
        (
            "per MuJoCo step, the compiled loop against bare MuJoCo at the same step",
            "≤ 3 ×",
            variant["ratio_to_floor"] <= 3.0,
            f"{variant['ratio_to_floor']:.2f} ×",
        ),
        (
            "`run_batch`, 64 contact runs of 3 s on 2 threads",
            "≥ 200 simulated s per s",
            two >= 200,
            f"{two:.1f}",
        ),
        ("`run_batch` from 1 to 2 threads", "≥ 1.8 ×", two / one >= 1.8, f"{two / one:.2f} ×"),
        (
            '`hydromj run --duration 0.1` against `python -c "import numpy, mujoco"`',
            "≤ 4 ×",
            start["run_s"] <= 4 * start["numpy_mujoco_s"],
            f"{start['run_s']:.2f} s against {start['numpy_mujoco_s']:.2f} s "
            f"({start['run_s'] / start['numpy_mujoco_s']:.1f} ×)",
        ),
    ]
    return markdown_table(
        ["what", "target", "measured", ""],
        (
            [what, target, measured, "met" if met else "missed"]
            for what, target, met, measured in rows
        ),
    )


def _change(change: dict[str, Any]) -> list[str]:
    torque = change["settled_torque_change"]
    return [
        f"{change['max_angle_change_rad']:.1e}",
        "—" if torque is None else f"{100 * torque:.2f} %",
    ]


def other_elbows_table(report: dict[str, Any]) -> str:
    """The tendon and the rigid elbow at their own steps around every built-in environment,
    against themselves at 0.1 ms and, at 0.1 ms, against the shipped folded elbow
    (scripts/benchmark.py), Markdown."""
    rows = [
        [
            row["scene"],
            row["model"],
            f"{row['timestep_s'] * 1e3:g} ms",
            f"{row['real_time_factor']:.0f}",
            *_change(row["step"]),
            *_change(row["model_change"]),
        ]
        for row in report["other_elbows"]
    ]
    header = ["environment", "elbow", "step", "× real time", "max abs(Δθ) [rad], against 0.1 ms"]
    header += ["settled torque off", "max abs(Δθ) [rad], against the folded elbow"]
    return markdown_table([*header, "settled torque off"], rows)


def contact_mode_table(report: dict[str, Any]) -> str:
    """The least damped contact mode near the stability boundary, linearised at each step,
    for each elbow (scripts/benchmark.py), Markdown."""
    rows = [
        [
            row["model"],
            f"{row['timestep_s'] * 1e3:g} ms",
            f"{row['frequency_hz']:.1f}",
            _minus(f"{row['damping_ratio']:+.3f}"),
            "stable" if row["stable"] else "unstable",
        ]
        for row in report["contact_mode"]
    ]
    header = ["elbow", "MuJoCo step", "contact mode [Hz]", "its damping ratio", "linear loop"]
    return markdown_table(header, rows)


def circuit_table(report: dict[str, Any]) -> str:
    """The sled's and the boom's MuJoCo runs against SciPy's BDF at each step
    (scripts/circuit_check.py), Markdown."""
    rows = []
    for row in report["sled"]:
        rows.append(
            [
                "sled (1 cylinder, slide joint)",
                f"{row['timestep_s'] * 1e3:g} ms",
                f"{row['extension_error_m'] * 1e3:.3f} mm",
                f"{row['pressure_error_pa'] / 1e5:.2f} bar",
            ]
        )
    for row in report["boom"]:
        rows.append(
            [
                "boom (3 cylinders between bodies, one pump)",
                f"{row['timestep_s'] * 1e3:g} ms",
                f"{row['angle_error_rad'] * 1e3:.3f} mrad",
                f"{row['pressure_error_pa'] / 1e5:.2f} bar",
            ]
        )
    for row in report.get("folded_arm", []):
        rows.append(
            [
                "arm (3 folded vanes: rotors and shafts in the block)",
                f"{row['timestep_s'] * 1e3:g} ms",
                f"{row['angle_error_rad'] * 1e3:.3f} mrad",
                f"{row['pressure_error_pa'] / 1e5:.2f} bar",
            ]
        )
    header = ["model", "MuJoCo step", "max position error", "max pressure error"]
    return markdown_table(header, rows)


def arm_scene_table(report: dict[str, Any]) -> str:
    """Each arm scene's default run (scripts/arm_check.py), Markdown."""
    rows = []
    for row in report["scenes"]:
        pressing = row["pressing_force_n"]
        rows.append(
            [
                f"`{row['scene']}`",
                f"{row['path_error_x_m'] * 1e3:.2f} / {row['path_error_z_m'] * 1e3:.2f} mm",
                f"{row['pitch_error_rad'] * 1e3:.2f} mrad",
                f"{row['peak_force_n']:.1f} N",
                ""
                if pressing != pressing
                else f"{pressing:.2f} ± {row['pressing_ripple_n']:.2g} N",
                str(row["contact_onsets"]),
                f"{row['real_time']:.2f} ×",
            ]
        )
    header = [
        "scene",
        "max path error x / z",
        "pitch",
        "peak force",
        "pressing force",
        "contacts",
        "speed (real time)",
    ]
    return markdown_table(header, rows)


def arm_balance_table(report: dict[str, Any]) -> str:
    """The pressed wall's settled force against eq. 19's static balance, Markdown."""
    rows = [
        [
            f"{row['force_gain']:g}",
            f"{row['stiffness_n_m']:g} N/m",
            f"{row['expected_n']:.3f} N",
            f"{row['measured_n']:.3f} N",
            f"{row['relative_error'] * 100:.3f} %",
        ]
        for row in report["static_balance"]
    ]
    header = ["K_f", "K_e", "static balance", "settled in the run", "difference"]
    return markdown_table(header, rows)


def arm_design_table(report: dict[str, Any], key: str = "design") -> str:
    """The arm's design rule against the plant on the K_f x K_e grid of the pressed wall:
    one cell per point, the plant's outcome and the rule's verdict, Markdown."""
    design = report[key]
    gains = sorted({row["force_gain"] for row in design["rows"]})
    stiffnesses = sorted({row["stiffness_n_m"] for row in design["rows"]})
    cells = {(row["force_gain"], row["stiffness_n_m"]): row for row in design["rows"]}
    rows = []
    for k_e in stiffnesses:
        line = [f"{k_e:g} N/m"]
        for k_f in gains:
            row = cells[(k_f, k_e)]
            plant = "settles" if row["plant_settles"] else "rings"
            mark = "" if row["agrees"] else " ✗"
            line.append(f"{plant} / {row['rule'] or '-'}{mark}")
        rows.append(line)
    return markdown_table(["K_e \\ K_f", *[f"{g:g}" for g in gains]], rows)


def boom_grading_table(report: dict[str, Any]) -> str:
    """boom_grade's normal force over its stroke against the static balance, per force
    source and nominal model, Markdown."""
    rows = [
        [
            "wrist sensor" if row["force_source"] == "sensor" else "the pressures",
            row["nominal"],
            f"{row['rms_error_share'] * 100:.2f} %",
            f"{row['peak_error_share'] * 100:.2f} %",
            f"{row['reacted_rms_error_n']:.2f} N",
        ]
        for row in report["grading"]
    ]
    header = ["wrench from", "nominal model", "RMS error", "peak error", "reacted − sensor"]
    return markdown_table(header, rows)


def boom_ground_table(report: dict[str, Any]) -> str:
    """The boom pressing each ground: its contact from its physical parameters, the force
    loop's gain, the settled press against the static balance, Markdown."""
    rows = [
        [
            f"{ground.replace('_', ' ')} (`{row['scene']}`)",
            f"{row['stiffness_n_m']:.3g}",
            f"{row['damping_n_s_m']:.3g}",
            f"{row['force_loop_gain']:g}",
            f"{row['static_balance_n']:.1f}",
            f"{row['settled_mean_n']:.1f}",
            f"{row['settled_std_n']:.2f}",
        ]
        for ground, row in report["presses"].items()
    ]
    header = [
        "ground",
        "K_e [N/m]",
        "B_e [N·s/m]",
        "K_f K_e / K_d",
        "static balance [N]",
        "settled push [N]",
        "its spread [N]",
    ]
    return markdown_table(header, rows)


def boom_design_table(report: dict[str, Any]) -> str:
    """The boom's design rule against its plant on the held-out grid: one row per soil and
    task damping, one cell per force gain (the plant's outcome / the rule's verdict, ✗
    where they disagree), Markdown."""
    gains = sorted({row["force_gain"] for row in report["rows"]})
    cells = {(r["soil"], r["damping_n_s_m"], r["force_gain"]): r for r in report["rows"]}
    keys = list(dict.fromkeys((r["soil"], r["damping_n_s_m"]) for r in report["rows"]))
    rows = []
    for soil, damping in keys:
        stiffness = cells[(soil, damping, gains[0])]["stiffness_n_m"]
        exponent = f"{stiffness:.1e}".replace("e+0", "e")
        line = [f"{soil} ({exponent} N/m)", f"{damping:g}"]
        for k_f in gains:
            row = cells[(soil, damping, k_f)]
            plant = "settles" if row["plant_settles"] else "rings"
            mark = "" if row["agrees"] else " ✗"
            line.append(f"{plant} / {row['rule'] or '-'}{mark}")
        rows.append(line)
    header = ["soil", "B_d [N·s/m]", *[f"K_f {g:g}" for g in gains]]
    return markdown_table(header, rows)


def arm_joint_table(report: dict[str, Any]) -> str:
    """The pressed wall in joint space at three K_f: the plant and the rule, Markdown."""
    rows = [
        [
            f"{row['torque_gain']:g}",
            f"{row['pressing_force_n']:.2f} ± {row['pressing_ripple_n']:.2g} N",
            "settles" if row["plant_settles"] else "rings",
            row["rule"] or "-",
            f"{row['rule_damping_ratio']:.3f}",
        ]
        for row in report["joint_space"]
    ]
    header = ["K_f (per joint)", "pressing force", "plant", "rule", "rule's least damping"]
    return markdown_table(header, rows)


def arm_nominal_table(report: dict[str, Any]) -> str:
    """The square with the nominal arm's masses off the plant's, Markdown."""
    rows = [
        [
            f"{row['mass_scale']:g}",
            "static" if row["washout_hz"] == 0 else f"washout {row['washout_hz']:g} Hz",
            f"{row['path_error_m'] * 1e3:.2f} mm",
            f"{row['final_offset_z_m'] * 1e3:+.2f} mm",
        ]
        for row in report["nominal"]
    ]
    header = ["nominal mass ÷ plant's", "pressure feedback", "max path error", "z off z_I at 4 s"]
    return markdown_table(header, rows)


def step_accuracy_table(report: dict[str, Any]) -> str:
    """Every built-in scene's default run at its step and coarser ones against 1e-4 s
    (scripts/benchmark.py), Markdown."""
    rows = []
    for row in report["accuracy_by_scene"]:
        step = f"{row['timestep_s'] * 1e3:g} ms"
        if not row["completed"]:
            rows.append([row["scene"], step, "failed", "", "", ""])
            continue
        change = row["settled_torque_change"]
        rows.append(
            [
                row["scene"],
                step,
                f"{row['max_angle_change_rad']:.1e}",
                "—" if change is None else f"{100 * change:.2f} %",
                f"{row['real_time_factor']:.0f}",
                "compiled" if row["loop"] == "compiled" else "Python",
            ]
        )
    header = ["scene", "MuJoCo step", "max abs(Δθ) [rad]", "settled torque off"]
    return markdown_table([*header, "× real time", "loop"], rows)


def _load(docs: Path, file: str, cache: dict[str, Any]) -> Any:
    if file not in cache:
        try:
            cache[file] = json.loads((docs / file).read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise ParameterError(f"docs/{file} cannot be read: {exc}") from None
    return cache[file]


def lookup(data: Any, path: str) -> Any:
    """The entry at the ``/``-separated ``path`` of ``data``."""
    for part in path.split("/"):
        data = data[int(part)] if isinstance(data, list) else data[part]
    return data


SCALES = {"%": 100.0, "m": 1e3, "u": 1e6, "k": 1e-3}
"""A format's first character may scale the value: ``%`` × 100 (a share in percent), ``m`` ×
1000 (milli: rad to mrad), ``u`` × 1e6 (micro: rad to µrad), ``k`` × 1/1000 (kilo: Pa to
kPa)."""


def formatted(value: float, spec: str) -> str:
    """``value`` in the format ``spec`` (a first ``%``, ``m``, ``u`` or ``k``: scaled,
    :data:`SCALES`)."""
    if spec[:1] in SCALES:
        return format(SCALES[spec[0]] * value, spec[1:])
    return format(value, spec)


def refresh(text: str, docs: Path) -> str:
    """``text`` with every block and inline number written from the files in ``docs``."""
    cache: dict[str, Any] = {}
    renderers = _renderers()

    def block(match: re.Match) -> str:
        name = match["renderer"]
        if name not in renderers:
            raise ParameterError(f"README: unknown docs renderer {name!r}")
        body = renderers[name](_load(docs, match["file"], cache))
        return match["open"] + body + match["close"]

    def inline(match: re.Match) -> str:
        value = lookup(_load(docs, match["file"], cache), match["path"])
        return formatted(value, match["format"]) + match["tie"]

    return INLINE.sub(inline, BLOCK.sub(block, text))


def ties(text: str) -> int:
    """How many blocks and inline numbers ``text`` ties to files."""
    return len(BLOCK.findall(text)) + len(INLINE.findall(text))


TIE = re.compile(r"<!-- docs:[\w.-]+ [^ ]+ [^ ]+ -->")
"""An inline tie's comment, with or without a number before it that :data:`INLINE` reads."""


def stale(text: str, docs: Path) -> list[str]:
    """Every line of ``text`` that :func:`refresh` would change, and every tie with no number
    before it (it would be skipped: never checked); empty when all are current."""
    fresh = refresh(text, docs)
    lines = [
        f"{number}: {old!r} -> {new!r}"
        for number, (old, new) in enumerate(
            itertools.zip_longest(text.splitlines(), fresh.splitlines(), fillvalue=""), start=1
        )
        if old != new
    ]
    tied = {m.start("tie") for m in INLINE.finditer(text)}
    for orphan in TIE.finditer(text):
        if orphan.start() not in tied:
            number = text.count("\n", 0, orphan.start()) + 1
            lines.append(f"{number}: {orphan.group(0)} has no number before it")
    return lines
