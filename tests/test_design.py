"""The impedance-parameter rule of eqs. 16-18, algebraically."""

import math

import numpy as np
import pytest

from hydromj.control import ImpedanceParams, design_contact, settled_contact_torque
from hydromj.control.design import contact_damping_ratio, eq18_margin
from hydromj.units import lb_in_to_nm

K_E = lb_in_to_nm(1000.0)  # §5.2: 1000 lb-in/rad


def test_paper_contact_set_is_non_oscillatory_with_the_closed_form_minimum():
    p = ImpedanceParams()  # §5.2
    design = design_contact(p, K_E)
    assert design.non_oscillatory
    # B_f = 0: B_d* = 2 sqrt(M_d (K_d + K_f K_e)) = 2 sqrt(4900 + 50000) lb-in·s = 468.6.
    expected = 2 * math.sqrt(p.inertia_kg_m2 * (p.stiffness_nm_rad + p.torque_gain * K_E))
    assert design.min_damping_nm_s_rad == pytest.approx(expected, rel=1e-12)
    assert design.min_damping_nm_s_rad == pytest.approx(lb_in_to_nm(468.615), rel=1e-5)
    assert contact_damping_ratio(p, K_E) == pytest.approx(700 / 468.615, rel=1e-5)


def test_settled_contact_torque_of_the_paper():
    # K_e K_d (theta_d - theta_e) / (K_d + K_f K_e) = 1000 * 4900 * 0.2 / 54900 lb-in.
    torque = settled_contact_torque(ImpedanceParams(), K_E, 0.1, 0.3)
    assert torque == pytest.approx(lb_in_to_nm(1000 * 4900 * 0.2 / 54900), rel=1e-12)
    assert torque == pytest.approx(2.017, abs=1e-3)
    # Short of the wall: no torque.
    assert settled_contact_torque(ImpedanceParams(), K_E, 0.1, 0.05) == 0.0


def test_rule_agrees_with_the_margin_over_random_parameter_sets():
    rng = np.random.default_rng(7)
    for _ in range(300):
        p = ImpedanceParams(
            inertia_kg_m2=rng.uniform(0.01, 2),
            damping_nm_s_rad=rng.uniform(0, 200),
            stiffness_nm_rad=rng.uniform(0, 2000),
            torque_rate_gain_s=rng.choice([0.0, rng.uniform(0, 0.5)]),
            torque_gain=rng.uniform(0, 60),
        )
        k_lo = rng.uniform(0, 500)
        k_hi = k_lo + rng.uniform(0, 2000)
        design = design_contact(p, k_lo, k_hi)
        grid = np.linspace(k_lo, k_hi, 2001)
        margins = np.array([eq18_margin(p, k) for k in grid])
        # The verdict is the margin's sign over the range (a grid cannot see a thinner dip).
        if margins.min() < -1e-9 * abs(margins).max():
            assert not design.non_oscillatory
        # B_d* makes the worst K_e exactly critical and every K_e non-oscillatory.
        critical = ImpedanceParams(
            inertia_kg_m2=p.inertia_kg_m2,
            damping_nm_s_rad=design.min_damping_nm_s_rad,
            stiffness_nm_rad=p.stiffness_nm_rad,
            torque_rate_gain_s=p.torque_rate_gain_s,
            torque_gain=p.torque_gain,
        )
        worst = min(eq18_margin(critical, k) for k in grid)
        scale = max(design.min_damping_nm_s_rad, 1.0) ** 2
        assert worst >= -1e-9 * scale
        assert design.non_oscillatory == (p.damping_nm_s_rad >= design.min_damping_nm_s_rad)


def test_torque_rate_gain_moves_the_worst_stiffness_inside_the_range():
    # With B_f > 0 the needed damping 2 sqrt(M (K_d + K_f K_e)) - B_f K_e peaks inside.
    p = ImpedanceParams(
        inertia_kg_m2=1.0,
        damping_nm_s_rad=0.0,
        stiffness_nm_rad=100.0,
        torque_rate_gain_s=0.1,
        torque_gain=10.0,
    )
    design = design_contact(p, 0.0, 1e5)
    k_star = (p.inertia_kg_m2 * p.torque_gain**2 / p.torque_rate_gain_s**2 - 100.0) / 10.0
    needed = 2 * math.sqrt(100.0 + 10.0 * k_star) - 0.1 * k_star
    assert design.min_damping_nm_s_rad == pytest.approx(needed, rel=1e-12)


def test_the_predicted_impact_is_eq19_followed_exactly():
    """The paper's §5.2 into its wall: the peak comes from eq. 19's own response to the
    approach (its B_d θ̇_d and M_d θ̈_d terms); the plant's peak is 2.174 N·m
    (docs/paper.json), the prediction within 0.2 %; the end is eq. 19's settled torque."""
    from hydromj import RunSpec
    from hydromj.control.design import predicted_contact
    from hydromj.paper.experiments import SPECS_DIR

    spec = RunSpec.from_toml(SPECS_DIR / "contact_cycloid.toml")
    env = spec.environment
    found = predicted_contact(
        spec.impedance,
        env.stiffness_nm_rad,
        env.angle_rad,
        spec.trajectory,
        spec.desired_torque,
        spec.run.duration_s,
    )
    assert found["peak_torque_nm"] == pytest.approx(2.1736, rel=2e-3)
    settled = settled_contact_torque(spec.impedance, env.stiffness_nm_rad, env.angle_rad, 0.3)
    assert found["final_torque_nm"] == pytest.approx(settled, rel=1e-6)
    assert 0.4 < found["peak_time_s"] < 1.0


def test_the_predicted_impact_starts_where_the_run_starts(capsys):
    """A step 0.3 rad past the wall at t = 0: started at θ_d(0), eq. 19 was already deep in
    the wall and ``hydromj design`` predicted 33.89 N·m at 0.0001 s, where the run peaks at
    3.228 N·m at 0.071 s. Started at rest where the run starts (the controller's filter
    starts at the first measurement), it predicts the filter's own push, 3.03 N·m: within
    10 % of the plant's peak, whose current saturates at the impact (what perfect tracking
    leaves out)."""
    import json

    from hydromj import RunSpec
    from hydromj.cli import main

    spec = RunSpec(scene="torsional_wall").with_changes({"trajectory.kind": "step"})
    measured = float(np.max(-spec.build().run()["contact_torque_nm"]))
    assert measured == pytest.approx(3.228, abs=1e-3)
    main(["design", "--trajectory", "step", "--json"])
    impact = json.loads(capsys.readouterr().out)["impact"]
    assert impact["peak_torque_nm"] == pytest.approx(measured, rel=0.1)
    assert impact["peak_time_s"] > 0.03
