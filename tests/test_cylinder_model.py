"""The reduced model of a single-rod cylinder (:mod:`hydromj.control.cylinder_model`)
against the circuit's truth model (:mod:`hydromj.hydraulics.circuit`, the same equations
the plant runs in MuJoCo's callbacks), with SciPy's BDF for the motion: the symmetric case
is the paper's eqs. 7 and 9; a blocked cylinder's load-pressure rise; the feed-forward's
current moving a mass at the speed it was asked for; the plain and compiled paths alike."""

from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np
import pytest

from hydromj.control import cylinder_model as cm
from hydromj.control.cylinder_model import CylinderReducedModel
from hydromj.control.reduced_model import ReducedModel, valve_load_flow
from hydromj.errors import ParameterError
from hydromj.hydraulics.circuit import circuit_rhs
from hydromj.hydraulics.circuit_layout import (
    BRANCH_INPUTS,
    EXTENSION,
    SPOOL_CAP_PRESSURE,
    SPOOL_POSITION,
    SPOOL_ROD_PRESSURE,
    SUPPLY_PRESSURE,
    VALVE_CURRENT,
    circuit_size,
    pack_circuit,
    state_base,
)
from hydromj.hydraulics.cylinder import pressure_force
from hydromj.hydraulics.fluid import bulk_modulus
from hydromj.hydraulics.spool_valve import valve_flows
from hydromj.presets import CYLINDER_PRESETS, SUPPLY_PRESETS, VALVE_PRESETS
from hydromj.sim.circuit_reference import RodLoad, simulate_circuit

VALVE = VALVE_PRESETS["proportional_60lpm"]
BOOM = CYLINDER_PRESETS["boom_70_40"]
IDEAL = SUPPLY_PRESETS["ideal_210bar"]
TIGHT_VALVE = dataclasses.replace(VALVE, leakage_flow_m3_s=0.0)
TIGHT_BOOM = dataclasses.replace(BOOM, piston_leakage_m3_s_pa=0.0)
CASES = [(0.3, 5000.0), (-0.3, 5000.0), (0.6, -3000.0), (-0.5, -8000.0)]
"""(spool command as a share of the rated current, the load pushing the rod in [N])."""


def _plant_state(supply, valve, cylinder, spool, cap_pa, rod_pa) -> tuple[np.ndarray, np.ndarray]:
    """The circuit's parameters and its state with the spool at ``spool`` and the chambers
    at ``cap_pa``, ``rod_pa``."""
    p = pack_circuit(supply, [(valve, cylinder)])
    y = np.zeros(circuit_size(p))
    y[SUPPLY_PRESSURE] = supply.supply_pressure_pa
    base = state_base(p, 0)
    y[base + SPOOL_POSITION] = spool
    y[base + SPOOL_CAP_PRESSURE], y[base + SPOOL_ROD_PRESSURE] = cap_pa, rod_pa
    return p, y


def test_the_symmetric_cylinder_is_the_papers_vane():
    """``A1 = A2`` and equal dead volumes: the capacitance at mid-stroke is eq. 9's
    ``V_t / (4 β)`` and the valve's law eq. 7's, with the gain of two lands in series
    (``K / √2``): to rounding (1e-12)."""
    area, dead, beta = 2e-3, 1e-4, 1.2e9
    model = CylinderReducedModel(
        cap_area_m2=area,
        rod_area_m2=area,
        stroke_m=0.4,
        cap_dead_volume_m3=dead,
        rod_dead_volume_m3=dead,
        bulk_modulus_pa=beta,
        piston_leakage_m3_s_pa=0.0,
        land_leakage_m3_s_pa=0.0,
        supply_pressure_pa=21e6,
        return_pressure_pa=0.2e6,
        flow_gain_m3_s_a_sqrt_pa=1e-5,
        coulomb_friction_n=0.0,
        viscous_friction_n_s_m=0.0,
    )
    total = 2 * dead + area * 0.4
    assert cm.capacitance(model.vector, 0.2) == pytest.approx(total / (4 * beta), rel=1e-12)
    vane = ReducedModel(
        inertia_kg_m2=1.0,
        damping_nm_s_rad=0.0,
        gravity_torque_nm=0.0,
        friction_torque_nm=0.0,
        displacement_m3_per_rad=1e-4,
        total_volume_m3=total,
        bulk_modulus_pa=beta,
        leakage_m3_per_s_pa=0.0,
        pressure_drop_pa=21e6 - 0.2e6,
        flow_gain_m3_s_a_sqrt_pa=1e-5 / math.sqrt(2.0),
    )
    for current in (-0.7, -0.1, 0.2, 0.9):
        for load_pa in (-8e6, 0.0, 5e6):
            assert cm.valve_flow(model.vector, current, load_pa) == pytest.approx(
                valve_load_flow(vane, current, load_pa), rel=1e-12
            )


@pytest.mark.parametrize("command, load_n", CASES)
def test_the_steady_pressures_are_where_the_plants_valve_keeps_the_flows_ratio(command, load_n):
    """At the model's steady chamber pressures for a load pressure, the plant's own spool
    valve sends into the rod side ``−α`` times what it sends into the cap side, and the
    pressures push with the load (``P1 A1 − P2 A2 − P_atm (A1 − A2) = A1 p_L``, to 1e-6 of
    the supply's push). The ratio's bound: the plant's orifice root turns laminar below
    ``p_lam`` (0.1 bar), off the square root by ``(p_lam / Δp)² / 4`` at a land's drop
    ``Δp``; the two open lands' errors added."""
    model = CylinderReducedModel.from_circuit(TIGHT_BOOM, TIGHT_VALVE, IDEAL)
    load_pa = load_n / model.cap_area_m2
    cap, rod = cm.steady_pressures(model.vector, load_pa, command >= 0)
    assert pressure_force(cap, rod, BOOM.cap_area_m2, BOOM.rod_area_m2) == pytest.approx(
        load_n, abs=1e-6 * BOOM.cap_area_m2 * IDEAL.supply_pressure_pa
    )
    p_to_a, a_to_t, p_to_b, b_to_t = valve_flows(
        command,
        IDEAL.supply_pressure_pa,
        IDEAL.return_pressure_pa,
        cap,
        rod,
        TIGHT_VALVE.flow_gain,
        0.0,
        0.0,
        IDEAL.laminar_transition_pa,
    )
    if command >= 0:
        drops = (IDEAL.supply_pressure_pa - cap, rod - IDEAL.return_pressure_pa)
    else:
        drops = (cap - IDEAL.return_pressure_pa, IDEAL.supply_pressure_pa - rod)
    bound = sum((IDEAL.laminar_transition_pa / drop) ** 2 / 4 for drop in drops)
    assert p_to_b - b_to_t == pytest.approx(-model.area_ratio * (p_to_a - a_to_t), rel=bound)


PRESSURES = [(5e6, 12e6), (15e6, 3e6), (9e6, 9e6)]
"""Chamber pressures [Pa] off the steady split (cap, rod): a cylinder at rest, say."""


@pytest.mark.parametrize("air", [0.0, IDEAL.entrained_air_fraction])
def test_a_blocked_cylinders_load_pressure_rises_as_the_plants(air):
    """The rod held still, the spool open either way, the chambers at the steady split of
    three load pressures and at three pairs off it: the model's ``ṗ_L`` against the plant's
    ``ṗ1 − α ṗ2``, each chamber's rate taken at the model's bulk modulus (the plant's
    depends on the chamber's pressure where the oil holds air; the model holds one, at
    mid-span: up to 3 % apart here, near the return pressure). They agree to the laminar
    root's error, ``(p_lam / Δp)² / 4`` at each open land's drop, added."""
    supply = dataclasses.replace(IDEAL, entrained_air_fraction=air)
    model = CylinderReducedModel.from_circuit(BOOM, VALVE, supply)
    r = model.vector
    extension = 0.2
    for command in (0.3, -0.3):
        current = command * VALVE.rated_current_a
        split = [cm.steady_pressures(r, load, command >= 0) for load in (-3e6, 0.0, 5e6)]
        for cap, rod in [*split, *PRESSURES]:
            p, y = _plant_state(supply, VALVE, BOOM, command, cap, rod)
            inputs = np.zeros(BRANCH_INPUTS)
            inputs[VALVE_CURRENT], inputs[EXTENSION] = current, extension
            rates = np.zeros_like(y)
            circuit_rhs(y, inputs, p, rates)
            base = state_base(p, 0)
            moduli = [bulk_modulus(pa, supply.bulk_modulus_pa, air) for pa in (cap, rod)]
            cap_rate = rates[base + SPOOL_CAP_PRESSURE] / moduli[0]
            rod_rate = rates[base + SPOOL_ROD_PRESSURE] / moduli[1]
            plant = model.bulk_modulus_pa * (cap_rate - model.area_ratio * rod_rate)
            predicted = cm.load_pressure_rate(r, extension, 0.0, current, cap, rod)
            if command >= 0:
                drops = (supply.supply_pressure_pa - cap, rod - supply.return_pressure_pa)
            else:
                drops = (cap - supply.return_pressure_pa, supply.supply_pressure_pa - rod)
            laminar = sum((supply.laminar_transition_pa / d) ** 2 / 4 for d in drops)
            assert abs(predicted / plant - 1) <= laminar


def test_the_feedforward_asks_the_rate_it_is_given_at_the_reference_split():
    """``current_at`` inverts ``load_pressure_rate`` (to 1e-12), at chamber pressures whose
    load pressure :func:`reference_chambers` moved to the reference's (to 1e-9 of the
    supply), their split kept (``P1 + α P2`` unchanged)."""
    model = CylinderReducedModel.from_circuit(BOOM, VALVE, IDEAL)
    r = model.vector
    for cap, rod in PRESSURES:
        for reference in (-4e6, 2e6):
            moved = cm.reference_chambers(r, reference, cap, rod)
            assert cm.load_pressure_of(r, *moved) == pytest.approx(reference, abs=1e-9 * 21e6)
            assert moved[0] * model.area_ratio + moved[1] * 1.0 == pytest.approx(
                cap * model.area_ratio + rod, rel=1e-12
            )
            for speed, rate in ((0.1, 0.0), (-0.05, 2e8), (0.0, -5e8)):
                current = cm.current_at(r, 0.2, speed, rate, *moved)
                back = cm.load_pressure_rate(r, 0.2, speed, current, *moved)
                assert back == pytest.approx(rate, abs=1e-12 * 1e9)


def _settled_speed(valve, cylinder, current_a, load_n, extension_m) -> tuple[float, float]:
    """The plant's rod speed [m/s] with ``current_a`` held, moving 200 kg against
    ``load_n`` from rest at ``extension_m``, over its last 0.1 s of 0.6 s (BDF): the mean
    and the spread (the oil column's ringing, which must have nearly died out)."""
    model = CylinderReducedModel.from_circuit(cylinder, valve, IDEAL)
    cap, rod = cm.steady_pressures(model.vector, load_n / model.cap_area_m2, current_a >= 0)
    _, y0 = _plant_state(IDEAL, valve, cylinder, current_a / valve.rated_current_a, cap, rod)
    load = RodLoad(extension_m, 200.0, load_n)
    trace = simulate_circuit(IDEAL, [(valve, cylinder)], [load], lambda t: [current_a], 0.6, y0)
    last = trace.rate_m_s[trace.time_s > 0.5, 0]
    return float(last.mean()), float(last.max() - last.min())


SPEEDS = [(0.15, 5000.0), (-0.14, 5000.0), (0.3, -3000.0), (-0.2, -8000.0)]
"""(rod speed asked [m/s], the load pushing the rod in [N])."""


@pytest.mark.parametrize("speed_m_s, load_n", SPEEDS)
def test_the_feedforward_current_moves_the_plants_rod_at_the_speed_asked(speed_m_s, load_n):
    """The feed-forward's current for a steady speed against a load (``ṗ_L = 0``, the
    chambers at the steady split a steadily moving rod has), held on the plant's valve, its
    rod moving 200 kg from rest: it settles at the speed asked. The oil column's ringing (a
    mode near 70 Hz, little damped) must be under 1e-4 of the speed by then; its mean over
    the last 0.1 s (seven periods) is what is compared. Without leakage to 1e-5 (the laminar
    root under 1e-6, the ringing's mean the rest); with the valve's and the piston's
    leakage to the leaks' share of the flow, ``(|L1| + |L2|) / (A1 |v|)`` (with leaks the
    steady split is not exactly the no-leak one the current was asked at)."""
    extension = 0.1 if speed_m_s > 0 else 0.4
    for valve, cylinder, leaky in ((TIGHT_VALVE, TIGHT_BOOM, False), (VALVE, BOOM, True)):
        model = CylinderReducedModel.from_circuit(cylinder, valve, IDEAL)
        r = model.vector
        load_pa = cm.load_pressure_for(r, load_n, speed_m_s)
        cap, rod = cm.steady_pressures(r, load_pa, speed_m_s > 0)
        current = cm.current_at(r, extension, speed_m_s, 0.0, cap, rod)
        assert abs(current) < valve.rated_current_a  # the spool within its stroke
        speed, ringing = _settled_speed(valve, cylinder, current, load_n, extension)
        assert ringing < 1e-4 * abs(speed)
        if leaky:
            span = IDEAL.supply_pressure_pa + IDEAL.return_pressure_pa
            leaks = model.land_leakage_m3_s_pa * (abs(span - 2 * cap) + abs(span - 2 * rod))
            leaks += 2 * model.piston_leakage_m3_s_pa * abs(cap - rod)
            bound = leaks / (model.cap_area_m2 * abs(speed_m_s))
        else:
            bound = 1e-5
        assert speed == pytest.approx(speed_m_s, rel=bound)


def test_the_compiled_functions_give_the_plain_ones_bits():
    """The same source through numba and plain Python: the feed-forward's chain (the load
    pressure through a lever arm and its rate, the reference split, the current), the
    chambers' rate, the steady law, bit for bit over 200 random points."""

    def plain(r, x, v, pl, rate, current):
        cap, rod = cm.steady_pressures(r, pl, v >= 0.0)
        moved = cm.reference_chambers(r, pl + 1e6, cap + 2e6, rod)
        return (
            cm.current_at(r, x, v, rate, moved[0], moved[1]),
            cm.load_pressure_rate(r, x, v, current, cap, rod),
            cm.valve_flow(r, current, pl),
            cm.capacitance(r, x),
            cm.load_pressure_of(r, cap, rod),
            cm.hinge_load_pressure(r, 1234.5, 0.3, v),
            cm.hinge_load_pressure_rate(r, 1234.5, -50.0, -0.3, 0.02, v, rate * 1e-9),
        )

    compiled = numba.njit(cache=False)(plain)
    model = CylinderReducedModel.from_circuit(BOOM, VALVE, IDEAL)
    row = np.array(model.vector)
    rng = np.random.default_rng(34)
    for _ in range(200):
        x, v = rng.uniform(0.0, BOOM.stroke_m), rng.uniform(-0.5, 0.5)
        pl, rate = rng.uniform(-15e6, 15e6), rng.uniform(-1e9, 1e9)
        current = rng.uniform(-0.01, 0.01)
        point = (x, v, pl, rate, current)
        assert compiled(row, *point) == plain(model.vector, *point)


@pytest.mark.parametrize(
    "field, value, words",
    [
        ("bulk_modulus_pa", float("nan"), "bulk_modulus_pa"),
        ("cap_area_m2", -1e-3, "cap_area_m2"),
        ("rod_area_m2", 5e-3, "must not exceed cap_area_m2"),
    ],
)
def test_a_bad_model_is_refused_by_name(field, value, words):
    model = CylinderReducedModel.from_circuit(BOOM, VALVE, IDEAL)
    with pytest.raises(ParameterError, match=words):
        dataclasses.replace(model, **{field: value})
