"""The circuit's physics (one supply, spool valves, cylinders) against analytic results and
balances computed from the states alone, with SciPy's BDF as the integrator."""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from hydromj.circuit_params import CylinderParams, SpoolValveParams, SupplyParams
from hydromj.errors import ParameterError
from hydromj.hydraulics.circuit import (
    N_POWERS,
    POWER_PISTONS,
    POWER_PUMP,
    POWER_PUMP_LEAK,
    POWER_RELIEF,
    POWER_STORED,
    POWER_VALVES,
    POWER_WORK,
    circuit_powers,
    circuit_rhs,
    rod_force,
)
from hydromj.hydraulics.circuit_layout import (
    SPOOL_CAP_PRESSURE,
    SPOOL_ROD_PRESSURE,
    SUPPLY_PRESSURE,
    circuit_size,
    pack_circuit,
    state_base,
)
from hydromj.hydraulics.cylinder import pressure_force
from hydromj.hydraulics.fluid import ATMOSPHERIC_PRESSURE_PA, bulk_modulus
from hydromj.hydraulics.spool_valve import spool_acceleration, valve_flows
from hydromj.hydraulics.supply import gas_volume, supply_capacitance
from hydromj.presets import CYLINDER_PRESETS, SUPPLY_PRESETS, VALVE_PRESETS, circuit_preset
from hydromj.sim.circuit_reference import RodLoad, simulate_circuit

VALVE = VALVE_PRESETS["proportional_60lpm"]
BOOM = CYLINDER_PRESETS["boom_70_40"]
STICK = CYLINDER_PRESETS["stick_63_35"]
IDEAL = SUPPLY_PRESETS["ideal_210bar"]
PUMP = SUPPLY_PRESETS["excavator_pump"]


def _initial(supply: SupplyParams, n: int, chamber_pa: float) -> np.ndarray:
    """``n`` spool branches' state at rest, both chambers at ``chamber_pa``."""
    p = pack_circuit(supply, [(VALVE, BOOM)] * n)
    y = np.zeros(circuit_size(p))
    y[SUPPLY_PRESSURE] = supply.supply_pressure_pa
    for k in range(n):
        y[state_base(p, k) + SPOOL_CAP_PRESSURE] = y[state_base(p, k) + SPOOL_ROD_PRESSURE] = (
            chamber_pa
        )
    return y


def _stored_from_states(trace, supply, branches) -> float:
    """What the oil and the gas stored over the run [J], from the sampled states alone
    (trapezoid in pressure): the supply's ``(P - P_R) C(P) dP``, each chamber's
    ``(P - P_R) V / beta_e dP``."""
    p = pack_circuit(supply, branches)
    tank = supply.return_pressure_pa
    y = trace.states
    stored = 0.0
    for i in range(len(y) - 1):
        mid = 0.5 * (y[i] + y[i + 1])
        step = y[i + 1] - y[i]
        if not supply.ideal:
            s = mid[SUPPLY_PRESSURE]
            stored += (s - tank) * supply_capacitance(s, p) * step[SUPPLY_PRESSURE]
        for k, (_, cylinder) in enumerate(branches):
            x = 0.5 * (trace.extension_m[i, k] + trace.extension_m[i + 1, k])
            volumes = (
                cylinder.cap_dead_volume_m3 + cylinder.cap_area_m2 * x,
                cylinder.rod_dead_volume_m3 + cylinder.rod_area_m2 * (cylinder.stroke_m - x),
            )
            for index, volume in zip(
                (SPOOL_CAP_PRESSURE, SPOOL_ROD_PRESSURE), volumes, strict=True
            ):
                pressure = mid[state_base(p, k) + index]
                beta = bulk_modulus(pressure, supply.bulk_modulus_pa, supply.entrained_air_fraction)
                stored += (pressure - tank) * volume / beta * step[state_base(p, k) + index]
    return stored


# --- the spool valve against its datasheet ---------------------------------------------------


@pytest.mark.parametrize("lap", [-0.05, 0.0, 0.1])
def test_spool_meets_its_datasheet_point_and_the_square_root_law(lap):
    """Full command, the rated drop on a land: the rated flow, whatever the lap (leakage off;
    the regularised root is within (p_lam/dp)^2/4 = 2e-6 of sqrt at 35 bar: bound 1e-5)."""
    valve = dataclasses.replace(VALVE, lap_fraction=lap, leakage_flow_m3_s=0.0)
    drop = valve.rated_drop_pa
    tank = 2e5
    for supply_pa, scale in ((tank + 2 * drop, 1.0), (tank + 8 * drop, 2.0)):
        # ports mid-way: each land of the path P-A-B-T drops half the valve's drop
        port_a = supply_pa - (supply_pa - tank) / 2
        p_to_a, a_to_t, p_to_b, b_to_t = valve_flows(
            1.0, supply_pa, tank, port_a, port_a, valve.flow_gain, lap, 0.0, 1e4
        )
        assert p_to_a == pytest.approx(scale * valve.rated_flow_m3_s, rel=1e-5)
        assert b_to_t == pytest.approx(scale * valve.rated_flow_m3_s, rel=1e-5)
        assert p_to_b == 0.0 and a_to_t == 0.0


def test_overlap_closes_the_valve_around_null():
    """Within the overlap no land opens: only the leakage flows."""
    valve = dataclasses.replace(VALVE, lap_fraction=0.1)
    flows = valve_flows(0.09, 2.1e7, 2e5, 1e7, 1e7, valve.flow_gain, 0.1, 0.0, 1e4)
    assert flows == (0.0, 0.0, 0.0, 0.0)
    assert valve_flows(0.11, 2.1e7, 2e5, 1e7, 1e7, valve.flow_gain, 0.1, 0.0, 1e4)[0] > 0.0


@pytest.mark.parametrize("name", sorted(VALVE_PRESETS))
@pytest.mark.parametrize("ratio", [0.5, 1.0, 2.0])
def test_spool_small_signal_response_matches_its_natural_frequency_and_damping(name, ratio):
    """A sine command of 5 % at ``ratio`` times the natural frequency: the spool's amplitude
    and phase against the second-order law ``1 / (1 - r^2 + 2 j zeta r)`` (fitted over the
    last 5 of 40 periods, the start transient decayed below 1e-9; bound 1e-4 relative and
    1e-4 rad, the fit's and BDF's error)."""
    valve = VALVE_PRESETS[name]
    w = ratio * valve.natural_frequency_rad_s
    amplitude = 0.05

    def f(t, x):
        current = amplitude * valve.rated_current_a * math.sin(w * t)
        return [
            x[1],
            spool_acceleration(
                x[0],
                x[1],
                current,
                valve.rated_current_a,
                valve.natural_frequency_rad_s,
                valve.damping_ratio,
            ),
        ]

    period = 2 * math.pi / w
    t = np.linspace(35 * period, 40 * period, 2001)
    solution = solve_ivp(f, (0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-14)
    basis = np.column_stack([np.sin(w * t), np.cos(w * t)])
    (a, b), *_ = np.linalg.lstsq(basis, solution.y[0], rcond=None)
    expected = 1.0 / complex(1 - ratio**2, 2 * valve.damping_ratio * ratio)
    assert math.hypot(a, b) / amplitude == pytest.approx(abs(expected), rel=1e-4)
    assert math.atan2(b, a) == pytest.approx(np.angle(expected), abs=1e-4)


# --- a cylinder held still: the bridge of lands sets its pressures -----------------------------


def _held_pressures(valve, spool, supply=IDEAL):
    """The chamber pressures where the held, leak-free cylinder's flows balance (root of the
    circuit's own right-hand side, chamber by chamber)."""
    branches = [(valve, dataclasses.replace(BOOM, piston_leakage_m3_s_pa=0.0))]
    p = pack_circuit(supply, branches)
    u = np.array([0.0, 0.25, 0.0])
    y = _initial(supply, 1, 0.0)
    y[state_base(p, 0)] = spool
    out = np.empty(len(y))
    pressures = []
    for index in (SPOOL_CAP_PRESSURE, SPOOL_ROD_PRESSURE):

        def residual(pressure, index=index):
            y[state_base(p, 0) + index] = pressure
            circuit_rhs(y, u, p, out)
            return out[state_base(p, 0) + index]

        lo, hi = supply.return_pressure_pa, supply.supply_pressure_pa
        pressures.append(brentq(residual, lo, hi, xtol=1e-6, rtol=1e-15))
        y[state_base(p, 0) + index] = pressures[-1]
    return pressures, y, u, p


@pytest.mark.parametrize("spool", [-0.03, 0.0, 0.02])
def test_held_cylinder_settles_at_the_underlapped_bridge_balance(spool):
    """Underlap ``u``, no leakage: ``P_A = P_R + (P_S - P_R)(u + s)^2 / ((u + s)^2 + (u - s)^2)``
    (and B with ``-s``), from ``K (u + s) sqrt(P_S - P_A) = K (u - s) sqrt(P_A - P_R)``; the
    rod's force is then ``P1 A1 - P2 A2`` less the atmosphere on the rod's end. Bound 1e-5 of
    the supply's span: the regularised root near 35-200 bar."""
    u = 0.05
    valve = dataclasses.replace(VALVE, lap_fraction=-u, leakage_flow_m3_s=0.0)
    (cap, rod), y, inputs, p = _held_pressures(valve, spool)
    span = IDEAL.supply_pressure_pa - IDEAL.return_pressure_pa
    share_a = (u + spool) ** 2 / ((u + spool) ** 2 + (u - spool) ** 2)
    assert cap == pytest.approx(IDEAL.return_pressure_pa + span * share_a, abs=1e-5 * span)
    assert rod == pytest.approx(IDEAL.return_pressure_pa + span * (1 - share_a), abs=1e-5 * span)
    force = cap * BOOM.cap_area_m2 - rod * BOOM.rod_area_m2
    force -= ATMOSPHERIC_PRESSURE_PA * (BOOM.cap_area_m2 - BOOM.rod_area_m2)
    assert rod_force(y, inputs, p, 0) == pytest.approx(force, rel=1e-12)


def test_held_cylinder_pressure_gain_is_the_bridge_gain():
    """The load pressure's slope at null: ``d(P_A - P_B)/ds = 2 (P_S - P_R) / u`` (bound 1e-3:
    the difference quotient over ±1e-4 and the regularised root)."""
    u = 0.05
    valve = dataclasses.replace(VALVE, lap_fraction=-u, leakage_flow_m3_s=0.0)
    ds = 1e-4
    (a_hi, b_hi), *_ = _held_pressures(valve, ds)
    (a_lo, b_lo), *_ = _held_pressures(valve, -ds)
    gain = ((a_hi - b_hi) - (a_lo - b_lo)) / (2 * ds)
    span = IDEAL.supply_pressure_pa - IDEAL.return_pressure_pa
    assert gain == pytest.approx(2 * span / u, rel=1e-3)


def test_cylinder_driven_into_its_end_stop_rests_on_the_cushion():
    """Full command out from 5 mm short of the end: the rod runs into the stop and rests
    where the stop's spring holds the pressures' push (``k delta = P1 A1 - P2 A2 - ...``),
    the cap side near supply; pressed in by a few millimetres, never teleported back."""
    branches = [(VALVE, BOOM)]
    load = RodLoad(BOOM.stroke_m - 0.005, mass_kg=200.0)
    trace = simulate_circuit(
        IDEAL, branches, [load], lambda t: [VALVE.rated_current_a], 0.4, _initial(IDEAL, 1, 5e6)
    )
    end = trace.states[-1]
    p = pack_circuit(IDEAL, branches)
    depth = trace.extension_m[-1, 0] - BOOM.stroke_m
    push = pressure_force(
        end[state_base(p, 0) + SPOOL_CAP_PRESSURE],
        end[state_base(p, 0) + SPOOL_ROD_PRESSURE],
        BOOM.cap_area_m2,
        BOOM.rod_area_m2,
    )
    assert abs(trace.rate_m_s[-1, 0]) < 1e-6
    assert BOOM.end_stop_stiffness_n_m * depth == pytest.approx(push, rel=1e-6)
    assert end[state_base(p, 0) + SPOOL_CAP_PRESSURE] > 0.99 * IDEAL.supply_pressure_pa
    assert 0.0 < depth < 0.01
    assert np.all(np.diff(trace.extension_m[:, 0]) > -1e-4)  # no jump back out of the stop


# --- balances over a run -----------------------------------------------------------------------


def _two_cylinder_run(supply, currents, duration_s=1.0, samples=4001):
    branches = [(VALVE, BOOM), (VALVE, STICK)]
    loads = [RodLoad(0.1, 500.0, 5000.0), RodLoad(0.1, 300.0, 3000.0)]
    trace = simulate_circuit(
        supply, branches, loads, currents, duration_s, _initial(supply, 2, 5e6), samples=samples
    )
    return trace, branches


def _strokes(t):
    return [0.006 if t < 0.5 else -0.004, 0.008 if 0.2 < t < 0.6 else -0.003]


def test_flow_continuity_over_a_stroke():
    """What each valve delivered into a chamber equals the volume the piston swept, plus the
    oil's compression (from the pressures) and the piston's leakage (bound 1e-4 of the swept
    volume: the trapezoid over 4001 samples)."""
    trace, branches = _two_cylinder_run(IDEAL, _strokes)
    p = pack_circuit(IDEAL, branches)
    for k, (_, cylinder) in enumerate(branches):
        x = trace.extension_m[:, k]
        swept = cylinder.cap_area_m2 * (x[-1] - x[0])
        assert abs(x).max() > 0.05  # it moved
        cap = trace.states[:, state_base(p, k) + SPOOL_CAP_PRESSURE]
        rod = trace.states[:, state_base(p, k) + SPOOL_ROD_PRESSURE]
        beta = np.vectorize(bulk_modulus)
        xm = 0.5 * (x[1:] + x[:-1])
        mid_cap = 0.5 * (cap[1:] + cap[:-1])
        mid_rod = 0.5 * (rod[1:] + rod[:-1])
        v_cap = cylinder.cap_dead_volume_m3 + cylinder.cap_area_m2 * xm
        v_rod = cylinder.rod_dead_volume_m3 + cylinder.rod_area_m2 * (cylinder.stroke_m - xm)
        args = (IDEAL.bulk_modulus_pa, IDEAL.entrained_air_fraction)
        squeeze_cap = np.sum(v_cap / beta(mid_cap, *args) * np.diff(cap))
        squeeze_rod = np.sum(v_rod / beta(mid_rod, *args) * np.diff(rod))
        leak = trace.piston_leak_m3[-1, k]
        scale = cylinder.cap_area_m2 * np.ptp(x)
        assert trace.cap_inflow_m3[-1, k] == pytest.approx(
            swept + squeeze_cap + leak, abs=1e-4 * scale
        )
        assert trace.rod_inflow_m3[-1, k] == pytest.approx(
            -cylinder.rod_area_m2 * (x[-1] - x[0]) + squeeze_rod - leak, abs=1e-4 * scale
        )


def _steady_supply(supply: SupplyParams, valves: int) -> float:
    """Where a supply settles with every valve at null, ports blocked: the pump's flow less
    its leakage, the relief's, and each valve's leakage ``G (P_S - P_R)`` balance."""
    p = pack_circuit(supply, [(VALVE, BOOM)] * valves)
    from hydromj.hydraulics.supply import pump_flow, relief_flow

    def net(ps):
        leaks = valves * VALVE.land_leakage_m3_s_pa * (ps - supply.return_pressure_pa)
        return pump_flow(ps, p) - relief_flow(ps, p) - leaks

    return brentq(net, supply.return_pressure_pa + 1.0, 1e8, xtol=1e-6, rtol=1e-15)


@pytest.mark.parametrize("name", ["excavator_pump", "compensated_pump"])
def test_supply_settles_where_pump_relief_and_leakage_balance(name):
    """Valves at null, rods held: the supply rises from its start and settles at the analytic
    balance (the relief's setting plus its override share for the fixed pump, the
    compensator's band for the other; bound 1 Pa). The fixed pump's relief caps it below
    cracking plus override."""
    supply = dataclasses.replace(circuit_preset(SupplyParams, name), accumulator_volume_m3=0.0)
    target = _steady_supply(supply, 2)
    y0 = _initial(supply, 2, 0.5 * (target + supply.return_pressure_pa))
    branches = [(VALVE, BOOM), (VALVE, STICK)]
    loads = [RodLoad(0.1), RodLoad(0.2)]
    # the chambers follow through the valves' leakage, V / (2 G beta) = 0.2 s: run 2 s
    trace = simulate_circuit(supply, branches, loads, lambda t: [0.0, 0.0], 2.0, y0)
    settled = trace.states[-1, SUPPLY_PRESSURE]
    assert settled == pytest.approx(target, abs=1.0)
    if supply.compensator_pressure_pa is None:
        assert supply.relief_cracking_pressure_pa < settled
        assert settled < supply.relief_cracking_pressure_pa + supply.relief_override_pa
    else:
        assert supply.compensator_pressure_pa < settled < supply.relief_cracking_pressure_pa


def test_two_cylinders_sag_the_accumulator_by_its_polytropic_law():
    """No pump: two cylinders drawing at once empty the accumulator. The supply's end pressure
    against the gas law: the oil the valves drew equals what the accumulator gave,
    ``V_0 ((P_0/P_end)^(1/n) - (P_0/P_start)^(1/n))``, plus the line's decompression (bound
    1e-4 relative in pressure: BDF's tolerance on the drawn volume)."""
    supply = dataclasses.replace(
        PUMP, pump_flow_m3_s=0.0, pump_leakage_m3_s_pa=0.0, relief_cracking_pressure_pa=3e7
    )
    valve = dataclasses.replace(VALVE, leakage_flow_m3_s=0.0)
    branches = [(valve, BOOM), (valve, STICK)]
    loads = [RodLoad(0.1, 500.0, 5000.0), RodLoad(0.1, 300.0, 3000.0)]
    trace = simulate_circuit(
        supply, branches, loads, lambda t: [0.004, 0.004], 0.15, _initial(supply, 2, 5e6)
    )
    p = pack_circuit(supply, branches)
    start = supply.supply_pressure_pa
    drawn = trace.supply_draw_m3[-1].sum()

    def given(end):
        accumulator = gas_volume(end, p) - gas_volume(start, p)
        pressures = np.linspace(end, start, 20001)
        beta = np.vectorize(bulk_modulus)(
            pressures, supply.bulk_modulus_pa, supply.entrained_air_fraction
        )
        line = np.trapezoid(supply.line_volume_m3 / beta, pressures)
        return accumulator + line - drawn

    expected = brentq(given, supply.accumulator_precharge_pa, start, rtol=1e-14)
    settled = trace.states[-1, SUPPLY_PRESSURE]
    assert start - settled > 2e6  # a real sag: more than 20 bar
    assert settled > supply.accumulator_precharge_pa
    assert settled == pytest.approx(expected, rel=1e-4)


def test_energy_balance_pump_equals_work_heat_and_storage():
    """Pump on, relief cracking, accumulator charging and discharging, two cylinders
    stroking under load: the pump's energy equals the work on the rods, the heat in the
    valves, seals and relief valve, and what the oil and gas stored, the last computed from
    the pressures alone (bound 1e-3 of the pump's energy, the issue's 1 % made tighter: the
    trapezoid over 6001 samples measured 3e-5)."""

    def currents(t):
        return [0.0, 0.0] if t < 0.3 else _strokes(t - 0.3)

    trace, branches = _two_cylinder_run(PUMP, currents, duration_s=1.2, samples=6001)
    energy = trace.energy_j[-1]
    for term in (
        POWER_PUMP,
        POWER_RELIEF,
        POWER_PUMP_LEAK,
        POWER_VALVES,
        POWER_PISTONS,
        POWER_WORK,
    ):
        assert energy[term] != 0.0
    heat_and_work = energy[
        [POWER_RELIEF, POWER_PUMP_LEAK, POWER_VALVES, POWER_PISTONS, POWER_WORK]
    ].sum()
    stored = _stored_from_states(trace, PUMP, branches)
    assert energy[POWER_RELIEF] > 0.01 * energy[POWER_PUMP]  # the relief did crack
    assert heat_and_work + stored == pytest.approx(energy[POWER_PUMP], rel=1e-3)
    assert energy[POWER_STORED] == pytest.approx(stored, rel=1e-2)


# --- one source for both paths; parameter checks ------------------------------------------


def test_compiled_circuit_is_bit_identical_to_the_plain_one():
    """numba compiles the very functions the plain path runs: the same bits."""

    @numba.njit
    def compiled(y, u, p, out, powers):
        circuit_rhs(y, u, p, out)
        circuit_powers(y, u, p, powers)

    rng = np.random.default_rng(7)
    branches = [(VALVE, BOOM), (VALVE_PRESETS["servo_40lpm"], STICK)]
    for supply in (IDEAL, PUMP, SUPPLY_PRESETS["compensated_pump"]):
        p = pack_circuit(supply, branches)
        for _ in range(20):
            y = _initial(supply, 2, 0.0)
            y[SUPPLY_PRESSURE] = rng.uniform(5e6, 2.5e7)
            for k in range(2):
                y[state_base(p, k)] = rng.uniform(-1.2, 1.2)
                y[state_base(p, k) + 1] = rng.uniform(-50, 50)
                y[state_base(p, k) + 2 : state_base(p, k) + 4] = rng.uniform(1e5, 2.5e7, 2)
            u = np.array([rng.uniform(-0.02, 0.02), rng.uniform(-0.01, 0.51), rng.normal()] * 2)
            plain, fast = np.empty(len(y)), np.empty(len(y))
            plain_w, fast_w = np.empty(N_POWERS), np.empty(N_POWERS)
            circuit_rhs(y, u, p, plain)
            circuit_powers(y, u, p, plain_w)
            compiled(y, u, p, fast, fast_w)
            assert plain.tobytes() == fast.tobytes()
            assert plain_w.tobytes() == fast_w.tobytes()


@pytest.mark.parametrize(
    ("cls", "changes", "match"),
    [
        (CylinderParams, {"rod_m": 0.08}, "rod_m must be below bore_m"),
        (CylinderParams, {"stroke_m": float("nan")}, r"CylinderParams.stroke_m = nan"),
        (SpoolValveParams, {"lap_fraction": 0.6}, r"lap_fraction = 0.6 is outside .* \[-0.2"),
        (SpoolValveParams, {"rated_flow_m3_s": -1.0}, "rated_flow_m3_s"),
        (SupplyParams, {"supply_pressure_pa": 1e5}, "must be below supply_pressure_pa"),
        (SupplyParams, {"relief_cracking_pressure_pa": 1e5}, "must be above return_pressure_pa"),
        (SupplyParams, {"polytropic_exponent": 2.0}, "polytropic_exponent"),
        (SupplyParams, {"ideal": 1}, "ideal must be true or false"),
    ],
)
def test_bad_circuit_parameters_are_refused_by_name(cls, changes, match):
    base = {CylinderParams: BOOM, SpoolValveParams: VALVE, SupplyParams: IDEAL}[cls]
    with pytest.raises(ParameterError, match=match):
        dataclasses.replace(base, **changes)


def test_unknown_circuit_preset_lists_the_known_ones():
    with pytest.raises(ParameterError, match=r"unknown cylinder preset 'arm'.*boom_70_40"):
        circuit_preset(CylinderParams, "arm")


def test_the_circuit_blocks_analytic_jacobian_is_its_finite_difference_one():
    """At random states of a three-branch circuit (a cylinder on an underlapped valve, one on
    a critically lapped one, a vane, on its hinge or folded with its rotor: some rotors
    beyond an end stop) on each supply: the analytic Jacobian against forward differences
    (bound 2e-5 relative to its largest entry: the differences' truncation, measured
    2.4e-6)."""
    from hydromj.hydraulics.circuit_block import circuit_block_jacobian
    from hydromj.hydraulics.circuit_layout import (
        block_scale,
        block_size,
        circuit_size,
        rotor_slot,
    )
    from hydromj.hydraulics.integrator import finite_difference_jacobian
    from hydromj.params import RotorParams
    from hydromj.presets import VANE_PRESETS

    rng = np.random.default_rng(3)
    underlapped = dataclasses.replace(VALVE_PRESETS["servo_40lpm"], lap_fraction=-0.05)
    branches = [
        (VALVE, BOOM),
        (underlapped, STICK),
        (VALVE_PRESETS["servo_40lpm"], VANE_PRESETS["sarcos_vane"]),
    ]
    rotor = RotorParams(2e-3, 0.5, 2.5e4, 0.3)
    for name, low, high in (
        ("ideal_210bar", 1.5e7, 2.4e7),
        ("excavator_pump", 1.5e7, 2.4e7),
        ("compensated_pump", 2.12e7, 2.19e7),  # inside the compensator's band
    ):
        for rotors in (None, [None, None, rotor]):
            p = pack_circuit(SUPPLY_PRESETS[name], branches, rotors)
            for trial in range(30):
                y = np.zeros(block_size(p))
                y[SUPPLY_PRESSURE] = rng.uniform(low, high)
                for k in range(3):
                    base = state_base(p, k)
                    y[base] = rng.uniform(-0.9, 0.9)
                    y[base + 1] = rng.uniform(-50, 50)
                    y[base + 2 : base + 4] = rng.uniform(2e6, 1.8e7, 2)
                    y[circuit_size(p) + k] = rng.uniform(0.05, 0.3)
                if rotors:
                    slot = rotor_slot(p, 2)
                    beyond = trial % 3 == 0  # a third of them pressed into the far stop
                    y[circuit_size(p) + 2] = 2.41 if beyond else rng.uniform(0.1, 2.3)
                    y[slot] = rng.uniform(-3.0, 3.0)
                    y[slot + 1] = y[circuit_size(p) + 2] + rng.uniform(-1e-3, 1e-3)
                u = np.array([rng.uniform(-0.01, 0.01), 0.0, 0.1 * rng.normal()] * 3)
                analytic = np.empty((len(y), len(y)))
                circuit_block_jacobian(y, u, p, analytic)
                scale = block_scale(p)
                analytic *= scale[None, :] / scale[:, None]
                differences = finite_difference_jacobian(y, u, p, scale)
                largest = max(1.0, np.abs(differences).max())
                assert np.abs(analytic - differences).max() < 2e-5 * largest, name
