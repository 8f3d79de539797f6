"""The contact-robust variant of the paper's controller: the paper's own unchanged bit for
bit, free-space tracking identical, the §5.2 result within 1 %, and three times the
paper set's smooth range, each measured on the plant."""

import hashlib

import numpy as np
import pytest

from hydromj import RunSpec
from hydromj.batch import run_batch, run_one
from hydromj.paper.experiments import SPECS_DIR
from hydromj.sim.full_loop import full_loop_verdict
from hydromj.study.metrics import run_metrics

CONTACT = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
ROBUST = {"controller.variant": "robust"}


def traces_digest(result) -> str:
    digest = hashlib.sha256()
    for name in sorted(result.traces):
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(result.traces[name]).tobytes())
    return digest.hexdigest()[:32]


@pytest.mark.parametrize(
    ("name", "scene", "folded", "tendon"),
    [
        (
            "contact_cycloid",
            "torsional_wall",
            "7e86f2b1eaa838e08ab049c3668917a6",
            "766df7fe8b8c825188c05e956b6b05cf",
        ),
        (
            "step_zeta_0.6",
            "free_space",
            "ace1538dcbeb88e66420ad6c8feba4a4",
            "b8a12b00337e8e873635ab01f8c2c7a9",
        ),
    ],
)
def test_the_paper_variant_runs_what_it_ran_before_bit_for_bit(
    name, scene, folded, tendon, tmp_path
):
    """Digests of every trace of 0.8 s runs (this build of MuJoCo, numba and NumPy; another
    build may round differently and is to be re-taken). On the tendon elbow (the rotor a
    MuJoCo body, the shaft a tendon: the elbow before the actuator was folded), the digests
    taken before the variant existed, unchanged by the fold's rework of the integrator; on
    the shipped folded elbow, the digests taken when it was folded."""
    from hydromj.cli import model_file
    from hydromj.environments.builder import write_scene
    from hydromj.sim import load_scene

    spec = RunSpec.from_toml(SPECS_DIR / f"{name}.toml").with_changes({"run.duration_s": 0.8})
    assert spec.variant == "paper"
    assert traces_digest(run_one(spec)) == folded
    environment = load_scene(scene).environment
    path = write_scene(environment, tmp_path / "tendon.xml", model=model_file("elbow_tendon"))
    on_tendon = RunSpec.from_dict({**spec.to_dict(), "scene": str(path)})
    assert traces_digest(run_one(on_tendon)) == tendon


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
