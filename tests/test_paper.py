"""The paper's §5 reproduced on the truth plant, through ``hydromj reproduce``.

One reproduction (five runs, ~60 s) feeds every test here. The bounds are the paper's own
numbers (§5.1: tracking error 'on the order of 0.012 rad', 0.006 rad settled) or the issue's
(§5.2: peak ≤ 15 % over settled, settled within 10 % of the analytic torque)."""

import dataclasses
import json

import mujoco
import numpy as np
import pytest
from rerun.chunk import RrdReader

from hydromj import read_traces
from hydromj.cli import main
from hydromj.control import design_contact
from hydromj.logging.readback import read_rrd
from hydromj.paper.experiments import experiment, run_experiment
from hydromj.paper.metrics import contact
from hydromj.units import lb_in_to_nm
from tests.utils import json_numbers

STEPS = ("step_zeta_0.6", "step_zeta_1.0", "step_zeta_1.6")
K_E = 112.985  # the scene's wall [N·m/rad]


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    assert main(["reproduce", "--out", str(out)]) == 0
    return out, json.loads((out / "results.json").read_text())


def test_reproduction_writes_every_file(reproduction):
    out, report = reproduction
    for name in (*STEPS, "contact_cycloid"):
        traces = np.load(out / f"{name}.npz")
        result = read_traces(out / f"{name}.npz")
        for trace in ("theta_imp_rad", "current_ff_a", "current_fb_a", "load_pressure_ref_pa"):
            assert trace in result and result.aliases[trace] in traces.files, (name, trace)
        assert bool(traces["completed"])
        settings = json.loads(str(traces["metadata_json"]))["controller_settings"]
        assert {"model", "impedance", "gains", "trajectory"} <= set(settings)
        entities = {
            str(c.entity_path) for c in RrdReader(str(out / f"{name}.rrd")).stream().to_chunks()
        }
        assert {"/joint/elbow/impedance_rad", "/current/elbow/feedforward_a"} <= entities
    numbers = sorted(int(f.split("_")[0][3:]) for f in report["figures"] if f.startswith("fig"))
    assert numbers == list(range(4, 11))  # the paper's Figures 4-10
    for figure in report["figures"]:
        assert (out / figure).read_bytes()[:4] == b"\x89PNG"
    results = (out / "results.md").read_text()
    assert "| 0.6 |" in results
    versions = ", ".join(f"{name} {version}" for name, version in report["versions"].items())
    assert versions in results and f"mujoco {mujoco.__version__}" in versions
    # The comparison recordings: several runs side by side, each under runs/<name>.
    assert report["comparisons"] == ["steps_compared.rrd", "contact_compared.rrd"]
    both = read_rrd(out / "contact_compared.rrd")
    for name in ("contact_cycloid", "contact_cycloid_pd"):
        np.testing.assert_array_equal(
            both[f"/runs/{name}/joint/elbow/actual_rad"]["Scalars:scalars"][:, 0],
            read_traces(out / f"{name}.npz")["theta_rad"],
        )


@pytest.mark.parametrize("name", STEPS)
def test_step_tracks_the_impedance_trajectory(reproduction, name):
    tr = reproduction[1]["experiments"][name]["tracking"]
    assert tr["max_error_rad"] <= 0.012
    assert tr["settled_error_rad"] <= 0.006  # the last 0.5 s of 2 s
    assert tr["saturated_fraction"] == 0.0 and tr["max_current_a"] < 1.0
    # The model carries the motion: the feed-forward current dominates the feedback.
    assert tr["rms_current_ff_a"] > tr["rms_current_fb_a"]


def test_contact_is_smooth_and_settles_at_the_analytic_torque(reproduction):
    entry = reproduction[1]["experiments"]["contact_cycloid"]
    ct, ref = entry["contact"], entry["reference"]
    assert ct["first_contact_s"] is not None
    assert ct["bounces"] == 0
    assert ct["peak_torque_nm"] <= 1.15 * ct["settled_torque_nm"]
    analytic = ref["analytic_settled_torque_nm"]
    assert analytic == pytest.approx(2.017, abs=1e-3)
    assert ct["settled_torque_nm"] == pytest.approx(analytic, rel=0.10)
    assert entry["tracking"]["saturated_fraction"] == 0.0


def test_plain_pd_hits_the_wall_much_harder(reproduction):
    report = reproduction[1]
    # PD drives towards theta_d = 0.3 rad, 0.2 rad into a 113 N·m/rad wall; impedance control
    # yields. "Markedly": at least 3x (measured in the README).
    assert report["pd_to_impedance_peak_torque_ratio"] >= 3.0


def test_eq18_violation_oscillates_on_the_wall_and_the_paper_set_does_not(reproduction):
    paper = reproduction[1]["experiments"]["contact_cycloid"]["contact"]
    assert paper["swings"] <= 1 and paper["bounces"] == 0
    exp = experiment("contact_cycloid")
    weak = dataclasses.replace(exp.impedance, damping_nm_s_rad=lb_in_to_nm(100.0))
    assert not design_contact(weak, K_E).non_oscillatory  # contact damping ratio 0.21
    weak_spec = dataclasses.replace(exp.spec, impedance=weak)
    result = run_experiment(dataclasses.replace(exp, spec=weak_spec), duration_s=1.6)
    ct = contact(result)
    assert ct["swings"] >= 3 or ct["bounces"] > 0, ct


def _number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def test_the_readme_numbers_file_is_what_the_reproduction_gives(reproduction):
    """docs/paper.json (the README's §5 numbers) must be what `hydromj reproduce` gives now;
    rtol 1e-6 leaves room for another CPU's last bits, far below the 3-4 figures shown.
    Stale: run `python scripts/reproduce_paper.py` and `python scripts/update_readme.py`."""
    from pathlib import Path

    _, report = reproduction
    stored = json.loads((Path(__file__).parents[1] / "docs" / "paper.json").read_text())
    fresh = {k: v for k, v in json_numbers(report["experiments"]) if _number(v)}
    kept = {k: v for k, v in json_numbers(stored["experiments"]) if _number(v)}
    assert set(kept) == {k for k in fresh if not k.endswith("wall_time_s")}
    for path, value in kept.items():
        assert value == pytest.approx(fresh[path], rel=1e-6, abs=1e-12), path
