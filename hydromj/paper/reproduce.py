"""Run every experiment of the paper's §5 and write recordings, traces, figures and a table
of measured numbers next to the paper's."""

from __future__ import annotations

import json
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hydromj.control.design import design_contact, settled_contact_torque
from hydromj.errors import OutputError
from hydromj.logging import NpzSink, RerunRecording, RerunSink, log_result
from hydromj.paper import figures
from hydromj.paper.experiments import EXPERIMENTS, PAPER_REPORTS, Experiment
from hydromj.paper.metrics import contact, tracking
from hydromj.sim import Result, Scene
from hydromj.sim.scene import environment_numbers
from hydromj.versions import versions


def _measure(exp: Experiment, result: Result) -> dict[str, Any]:
    out: dict[str, Any] = {"title": exp.title, "tracking": tracking(result, exp.current_limit_a)}
    if exp.scene != "free_space":
        out["contact"] = contact(result)
    return out


def _contact_reference(exp: Experiment, scene: Scene) -> dict[str, float]:
    env = environment_numbers(scene)
    k_e, theta_e = env["stiffness_nm_rad"], env["angle_rad"]
    final = exp.trajectory(exp.duration_s).angle_rad
    assert exp.impedance is not None
    design = design_contact(exp.impedance, k_e)
    return {
        "env_stiffness_nm_rad": k_e,
        "env_angle_rad": theta_e,
        "analytic_settled_torque_nm": settled_contact_torque(exp.impedance, k_e, theta_e, final),
        "eq18_min_damping_nm_s_rad": design.min_damping_nm_s_rad,
        "damping_nm_s_rad": exp.impedance.damping_nm_s_rad,
        "contact_damping_ratio": design.worst_damping_ratio,
    }


def reproduce(
    out_dir: Path | str,
    progress: Callable[[str], None] = lambda line: None,
    duration_scale: float = 1.0,
) -> dict[str, Any]:
    """Run :data:`EXPERIMENTS` into ``out_dir``: ``NAME.rrd``, ``NAME.npz``, the comparison
    recordings of :data:`COMPARISONS`, the PNG figures (when matplotlib is installed),
    ``results.json`` and ``results.md``. Returns the results.
    ``duration_scale`` < 1 shortens every run (previews only: the table then is not §5's)."""
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create {out}: {exc.strerror}") from None
    results: dict[str, Result] = {}
    report: dict[str, Any] = {
        "paper_reports": PAPER_REPORTS,
        "duration_scale": duration_scale,
        "machine": f"{platform.processor() or platform.machine()}, {platform.system()}",
        "versions": versions(),
        "experiments": {},
    }
    wall_angle = None
    scenes: dict[str, Scene] = {}
    for exp in EXPERIMENTS:
        spec = exp.spec.with_changes({"run.duration_s": exp.duration_s * duration_scale})
        start = time.perf_counter()
        with spec.build() as sim:
            scene = scenes[exp.name] = sim.scene
            rrd = RerunSink(out / f"{exp.name}.rrd", model=scene.model)
            result = sim.run([rrd, NpzSink(out / f"{exp.name}.npz")])
        wall = time.perf_counter() - start
        results[exp.name] = result
        entry = _measure(exp, result)
        entry["wall_time_s"] = wall
        if "contact" in entry and exp.impedance is not None:
            entry["reference"] = _contact_reference(exp, scene)
            wall_angle = entry["reference"]["env_angle_rad"]
        report["experiments"][exp.name] = entry
        simulated = exp.duration_s * duration_scale
        progress(f"{exp.name:20s} {simulated:.1f} s simulated in {wall:.1f} s")
    imp = report["experiments"].get("contact_cycloid", {}).get("contact")
    pd = report["experiments"].get("contact_cycloid_pd", {}).get("contact")
    if imp and pd and imp["peak_torque_nm"] > 0:
        report["pd_to_impedance_peak_torque_ratio"] = pd["peak_torque_nm"] / imp["peak_torque_nm"]
    report["comparisons"] = _comparisons(out, results, scenes)
    if figures.available():
        report["figures"] = [p.name for p in figures.write_figures(results, out, wall_angle)]
    else:
        report["figures"] = []
        report["figures_skipped"] = 'matplotlib is not installed: pip install "hydromj[figures]"'
    (out / "results.json").write_text(json.dumps(report, indent=2) + "\n")
    (out / "results.md").write_text(results_markdown(report))
    return report


COMPARISONS = {
    "steps_compared.rrd": ("step_zeta_0.6", "step_zeta_1.0", "step_zeta_1.6"),
    "contact_compared.rrd": ("contact_cycloid", "contact_cycloid_pd"),
}
"""Recordings that hold several runs side by side, each under ``runs/<name>``."""


def _comparisons(out: Path, results: dict[str, Result], scenes: dict[str, Scene]) -> list[str]:
    written = []
    for file, names in COMPARISONS.items():
        present = [n for n in names if n in results]
        if not present:
            continue
        recording = RerunRecording(out / file, [f"runs/{n}" for n in present])
        for name in present:
            log_result(recording, f"runs/{name}", results[name], scenes[name].model)
        recording.close()
        written.append(file)
    return written


def _f(value: float | None, digits: int = 4) -> str:
    return "—" if value is None else f"{value:.{digits}g}"


def step_table(report: dict[str, Any]) -> str:
    """The §5.1 table: the paper's numbers above the measured ones (Markdown)."""
    paper = report["paper_reports"]
    lines = [
        "| ζ_d | max abs(θ − θ_I) [rad] | settled abs(θ − θ_I) [rad] | max abs(i) [A] | "
        "saturated | RMS i_ff [A] | RMS i_fb [A] |",
        "|---|---|---|---|---|---|---|",
        f"| paper | ≈ {paper['step_max_error_rad']} | {paper['step_settled_error_rad']} | "
        "below 1 | none | — | smaller than i_ff |",
    ]
    for name, e in report["experiments"].items():
        if not name.startswith("step_zeta_"):
            continue
        tr = e["tracking"]
        lines.append(
            f"| {name.removeprefix('step_zeta_')} | {_f(tr['max_error_rad'], 3)} | "
            f"{_f(tr['settled_error_rad'], 3)} | {_f(tr['max_current_a'], 3)} | "
            f"{100 * tr['saturated_fraction']:.1f} % | {_f(tr['rms_current_ff_a'], 3)} | "
            f"{_f(tr['rms_current_fb_a'], 3)} |"
        )
    return "\n".join(lines) + "\n"


def contact_heading(report: dict[str, Any]) -> str:
    ref = report["experiments"]["contact_cycloid"]["reference"]
    return (
        "§5.2 cycloid 0 → 0.3 rad in 1 s into the wall (K_e = "
        f"{ref['env_stiffness_nm_rad']:.1f} N·m/rad at θ_e = {ref['env_angle_rad']} rad)"
    )


def contact_table(report: dict[str, Any]) -> str:
    """The §5.2 table: the paper's words beside the measured numbers (Markdown)."""
    paper = report["paper_reports"]
    c = report["experiments"]["contact_cycloid"]
    ct, tr, ref = c["contact"], c["tracking"], c["reference"]
    lines = [
        "| quantity | paper | measured |",
        "|---|---|---|",
        f"| peak torque on the wall [N·m] | just over {paper['contact_torque_nm']} | "
        f"{_f(ct['peak_torque_nm'])} |",
        f"| settled torque [N·m] | — | {_f(ct['settled_torque_nm'])} |",
        "| analytic settled torque K_e K_d (θ_d − θ_e) / (K_d + K_f K_e) [N·m] | — | "
        f"{_f(ref['analytic_settled_torque_nm'])} |",
        f"| peak over settled | no oscillation | {100 * ct['overshoot_fraction']:.1f} % |",
        f"| bounces off the wall after first contact | none | {ct['bounces']} |",
        f"| swings of the torque (> 2 % of settled) | none | {ct['swings']} |",
        f"| first contact [s] | — | {_f(ct['first_contact_s'], 3)} |",
        f"| max abs(θ − θ_I) [rad] | — | {_f(tr['max_error_rad'], 3)} |",
        f"| max abs(i) [A] | below 1 | {_f(tr['max_current_a'], 3)} |",
        f"| RMS i_ff / RMS i_fb [A] | i_ff larger in free space | "
        f"{_f(tr['rms_current_ff_a'], 3)} / {_f(tr['rms_current_fb_a'], 3)} |",
        f"| B_d against the eq. 18 minimum [N·m·s/rad] | 700 vs 469 lb-in·s | "
        f"{_f(ref['damping_nm_s_rad'])} vs {_f(ref['eq18_min_damping_nm_s_rad'])} "
        f"(contact ζ = {_f(ref['contact_damping_ratio'], 3)}) |",
    ]
    return "\n".join(lines) + "\n"


def results_markdown(report: dict[str, Any]) -> str:
    """The reproduction table: the paper's numbers next to the measured ones."""
    exps = report["experiments"]
    lines = [
        "# Reproduction of the paper's §5 on the truth plant",
        "",
        ", ".join(f"{name} {version}" for name, version in report["versions"].items())
        + f"; {report['machine']}.",
        "",
        "## §5.1 step 0.4 rad, ω_n = 10 rad/s (free space)",
        "",
        step_table(report).rstrip("\n"),
    ]
    if exps.get("contact_cycloid"):
        lines += ["", f"## {contact_heading(report)}", "", contact_table(report).rstrip("\n")]
    pd = exps.get("contact_cycloid_pd")
    if pd and "pd_to_impedance_peak_torque_ratio" in report:
        lines += [
            "",
            "## Plain PD servo into the same wall",
            "",
            f"Peak torque on the wall {_f(pd['contact']['peak_torque_nm'])} N·m, "
            f"{report['pd_to_impedance_peak_torque_ratio']:.1f} × the impedance controller's; "
            f"current saturated {100 * pd['tracking']['saturated_fraction']:.1f} % of the time.",
        ]
    if report.get("figures_skipped"):
        lines += ["", f"Figures skipped: {report['figures_skipped']}."]
    if report["duration_scale"] != 1.0:
        lines += ["", f"Runs shortened to {report['duration_scale']} of §5's durations."]
    return "\n".join(lines) + "\n"
