"""The contact-robust variant of the paper's controller: the paper's own unchanged bit for
bit, free-space tracking identical, the §5.2 result within 1 %, and three times the
paper set's smooth range, each measured on the plant."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hydromj import RunSpec
from hydromj.batch import run_batch, run_one
from hydromj.design.judge import full_loop_verdict
from hydromj.paper.digests import paper_digests, versions_key
from hydromj.paper.experiments import SPECS_DIR
from hydromj.study.metrics import run_metrics

CONTACT = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
ROBUST = {"controller.variant": "robust"}
SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


DIGESTS = Path(__file__).resolve().parents[1] / "docs" / "digests.json"


def test_the_paper_variant_runs_what_it_ran_before_bit_for_bit():
    """Digests of every trace of 0.8 s runs of the paper's §5.2 contact and §5.1 step, on the
    shipped folded elbow and on the tendon elbow (the rotor a MuJoCo body, the shaft a
    tendon: the elbow before the actuator was folded), against those kept for these very
    versions of MuJoCo, NumPy, SciPy and numba in docs/digests.json. The bits hold for the
    same versions on any thread count; another version rounds differently, and its digests
    are taken by ``python scripts/write_digests.py`` (then held from that commit on)."""
    key = versions_key()
    stored = json.loads(DIGESTS.read_text())
    if key not in stored:
        pytest.skip(f"no digests kept for {key}: python scripts/write_digests.py takes them")
    assert paper_digests() == stored[key]
    assert CONTACT.variant == "paper"


def test_the_digests_script_checks_without_writing(tmp_path):
    """``write_digests.py --check`` compares and writes nothing; a file without this
    machine's versions fails it, and writing then adds them beside the others."""
    other = {"mujoco 0.0.0, numpy 0.0, scipy 0.0, numba 0.0": {"x/folded": "0" * 32}}
    path = tmp_path / "digests.json"
    path.write_text(json.dumps(other))
    script = [sys.executable, str(SCRIPTS / "write_digests.py"), "--json", str(path)]
    checked = subprocess.run([*script, "--check"], capture_output=True, text=True)
    assert checked.returncode == 1 and "differ or are missing" in checked.stdout
    assert json.loads(path.read_text()) == other
    subprocess.run(script, check=True, capture_output=True)
    written = json.loads(path.read_text())
    assert set(written) == {*other, versions_key()}
    assert subprocess.run([*script, "--check"], capture_output=True).returncode == 0


@pytest.mark.parametrize("name", ["step_zeta_0.6", "step_zeta_1.0", "step_zeta_1.6"])
def test_free_space_tracking_is_the_papers_exactly(name):
    """§5.1: with no contact the measured torque is zero and θ_I^free is θ_I, to the bit."""
    paper = RunSpec.from_toml(SPECS_DIR / f"{name}.toml")
    a, b = run_batch([paper, paper.with_changes(ROBUST)])
    for trace, values in a.traces.items():
        np.testing.assert_array_equal(b[trace], values, err_msg=trace)


def test_the_paper_contact_result_is_kept_within_one_percent():
    """§5.2 at 113 N·m/rad: settled and peak torque within 1 % of the paper variant's
    (measured +0.46 % and -0.95 %; Coulomb friction's stiction band alone moves the settled
    torque by about 1 % with the path of approach: without friction the two settle 0.14 %
    apart), no saturation, no bounce."""
    paper, robust = (
        run_metrics(s, r)
        for s, r in zip(
            (CONTACT, CONTACT.with_changes(ROBUST)),
            run_batch([CONTACT, CONTACT.with_changes(ROBUST)]),
            strict=True,
        )
    )
    for metric in ("settled_torque_nm", "peak_torque_nm"):
        assert robust[metric] == pytest.approx(paper[metric], rel=0.01), metric
    assert robust["saturated_fraction"] == paper["saturated_fraction"] == 0.0
    assert robust["contact_losses"] == paper["contact_losses"] == 0


def settles(spec: RunSpec) -> bool:
    return not run_metrics(spec, run_one(spec))["oscillating"]


def test_three_times_the_papers_smooth_range_on_the_plant():
    """At the paper's impedance (θ_e = 0.15 rad): the paper's set settles at 200 N·m/rad and
    oscillates at 210 (K_f K_e ≈ 10 000 N·m/rad); the robust variant settles at 600 (three
    times) and oscillates at 625."""
    wall = CONTACT.with_changes({"environment.angle_rad": 0.15})

    def at(stiffness: float, changes: dict) -> RunSpec:
        return wall.with_changes({"environment.stiffness_nm_rad": stiffness, **changes})

    assert settles(at(200.0, {})) and not settles(at(210.0, {}))
    assert settles(at(600.0, ROBUST)) and not settles(at(625.0, ROBUST))


@pytest.mark.parametrize(
    ("stiffness", "torque_gain", "stable"),
    [(1000.0, 20.0, True), (300.0, 150.0, False), (800.0, 30.0, True), (400.0, 100.0, False)],
)
def test_the_full_loop_rule_knows_the_variant(stiffness, torque_gain, stable):
    """The rule linearises whichever controller the spec runs: its stability verdict on
    points the cut-off was not chosen on matches the plant (the 0.1 damping floor is
    conservative for this variant: at 800 N·m/rad, K_f 30 it sees ζ = 0.06 where the plant
    settles)."""
    spec = CONTACT.with_changes(
        {
            **ROBUST,
            "environment.stiffness_nm_rad": stiffness,
            "environment.angle_rad": 0.15,
            "impedance.torque_gain": torque_gain,
        }
    )
    assert full_loop_verdict(spec).stable is stable
    assert settles(spec) is stable
