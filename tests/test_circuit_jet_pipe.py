"""A circuit's jet-pipe branch (the elbow's servovalve, torque motor and lines on a circuit's
supply): the elbow's truth model where the two describe the same actuator, its Jacobian, its
energy balance and its compiled twin, and SciPy's BDF on the circuit's own equations."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import mujoco
import numba
import numpy as np
import pytest

from hydromj.circuit_params import JetPipeValveParams, SupplyParams, VaneParams
from hydromj.control.servo import CylinderServoParams
from hydromj.errors import SceneError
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
)
from hydromj.hydraulics.circuit_layout import (
    BRANCH_INPUTS,
    JET_BRANCH_STATES,
    SUPPLY_PRESSURE,
    block_scale,
    block_size,
    branch_states,
    circuit_size,
    pack_circuit,
    rotor_slot,
    state_base,
)
from hydromj.hydraulics.fluid import bulk_modulus
from hydromj.hydraulics.layout import (
    CHAMBER1_PRESSURE,
    N_STATES,
    pack_parameters,
    state_scale,
)
from hydromj.hydraulics.truth_model import rhs
from hydromj.params import HydraulicParams, RotorParams
from hydromj.presets import (
    CYLINDER_PRESETS,
    JET_PIPE_PRESETS,
    SUPPLY_PRESETS,
    VALVE_PRESETS,
    valve_class,
)
from hydromj.resources import MODELS_DIR
from hydromj.sim.circuit_plant import CircuitPlant, sample_open_loop
from hydromj.sim.circuit_reference import RodLoad, simulate_circuit, simulate_machine
from hydromj.sim.circuit_scene import load_circuit_scene
from hydromj.sim.machine_run import MachineRun
from tests.utils import random_hydraulic_state

ELBOW = HydraulicParams()
ELBOW_SCENES = [
    "free_space",
    "torsional_wall",
    "damped_wall",
    "spring_paddle",
    "swaying_pole",
    "brittle_roof",
]
"""The elbow's shipped scenes."""
JET = JET_PIPE_PRESETS["sarcos_jet_pipe"]
VANE = VaneParams(
    displacement_m3_per_rad=ELBOW.displacement_m3_per_rad,
    chamber_volume_m3=ELBOW.chamber_volume_m3,
    leakage_m3_per_s_pa=ELBOW.leakage_m3_per_s_pa,
)
ELBOW_SUPPLY = SupplyParams(
    supply_pressure_pa=ELBOW.supply_pressure_pa,
    return_pressure_pa=ELBOW.return_pressure_pa,
    bulk_modulus_pa=ELBOW.bulk_modulus_pa,
    entrained_air_fraction=ELBOW.entrained_air_fraction,
    laminar_transition_pa=ELBOW.laminar_transition_pa,
    oil_density_kg_m3=ELBOW.oil_density_kg_m3,
)
PUMP = SUPPLY_PRESETS["excavator_pump"]
SPOOL = VALVE_PRESETS["proportional_60lpm"]
BOOM = CYLINDER_PRESETS["boom_70_40"]


def test_the_jet_pipe_preset_is_the_elbows_valve_field_by_field():
    """Every field of the circuit's jet-pipe valve is the elbow's, value and metadata, so the
    two cannot drift apart (the oil's density is the supply's); a jet-pipe preset name picks
    the jet-pipe kind."""
    assert JetPipeValveParams.from_hydraulic(ELBOW) == JET
    elbow_fields = {f.name: f for f in dataclasses.fields(HydraulicParams)}
    for f in dataclasses.fields(JetPipeValveParams):
        assert f.metadata == elbow_fields[f.name].metadata, f.name
    assert JET.line_resistance_pa_s_m3() == ELBOW.line_resistance_pa_s_m3
    assert JET.line_inertance_kg_m4(ELBOW_SUPPLY) == ELBOW.line_inertance_kg_m4
    assert valve_class("sarcos_jet_pipe") is JetPipeValveParams
    assert valve_class("proportional_60lpm").kind == "spool"


def test_a_jet_pipe_vane_on_an_ideal_supply_is_the_elbows_truth_model():
    """The elbow's actuator written as a one-branch circuit (its valve, its vane's
    displacement, chambers and leakage, on an ideal supply at its pressure): at 300 random
    states over the whole envelope the valve's, ports' and lines' rates are the elbow's bit
    for bit (the same functions), the chambers' to 1e-12 of their scale (the circuit measures
    the vane from its travel's end, the elbow from its middle: the volumes round apart by a
    few ulps)."""
    p = pack_circuit(ELBOW_SUPPLY, [(JET, VANE)])
    elbow = pack_parameters(ELBOW)
    scale = state_scale(ELBOW)
    travel = VANE.travel_rad
    rng = np.random.default_rng(5)
    assert circuit_size(p) == 1 + JET_BRANCH_STATES
    for _ in range(300):
        states = np.empty(N_STATES)
        random_hydraulic_state(rng, ELBOW, scale, states)
        angle = rng.uniform(-0.45, 0.45) * travel
        speed = rng.normal() * 3.0
        current = rng.uniform(-1.2, 1.2)
        expected = np.empty(N_STATES)
        rhs(states, np.array([current, angle, speed]), elbow, expected)
        y = np.concatenate([[ELBOW.supply_pressure_pa], states])
        u = np.array([current, angle + travel / 2.0, speed])
        got = np.empty(len(y))
        circuit_rhs(y, u, p, got)
        assert got[SUPPLY_PRESSURE] == 0.0
        assert np.array_equal(got[1 : CHAMBER1_PRESSURE + 1], expected[:CHAMBER1_PRESSURE])
        chambers = slice(1 + CHAMBER1_PRESSURE, None)
        rate_scale = ELBOW.supply_pressure_pa * 1e3  # a chamber's pressure rate [Pa/s]
        assert np.abs(got[chambers] - expected[CHAMBER1_PRESSURE:]).max() <= 1e-12 * max(
            rate_scale, np.abs(expected).max()
        )


ROTOR = RotorParams(2e-3, 0.5, 2.5e4, 0.3)
MIXED = [(JET, VANE), (SPOOL, BOOM), (JET, CYLINDER_PRESETS["stick_63_35"])]
"""A jet pipe on a vane, a spool valve on a cylinder, a jet pipe on a cylinder."""


def _random_block(rng, p, supply_pa: float) -> np.ndarray:
    """A random state of ``p``'s block: a jet branch over its whole envelope
    (:func:`tests.utils.random_hydraulic_state`), a spool branch's spool and pressures, each
    actuator inside its travel, a folded rotor near its link."""
    y = np.zeros(block_size(p))
    y[SUPPLY_PRESSURE] = supply_pa
    scale = state_scale(ELBOW)
    for k in range(len(MIXED)):
        base = state_base(p, k)
        if branch_states(p, k) == JET_BRANCH_STATES:
            random_hydraulic_state(rng, ELBOW, scale, y[base : base + JET_BRANCH_STATES])
        else:
            y[base] = rng.uniform(-0.9, 0.9)
            y[base + 1] = rng.uniform(-50, 50)
            y[base + 2 : base + 4] = rng.uniform(2e6, 1.8e7, 2)
        stroke = MIXED[k][1].branch_values()["stroke"]
        y[circuit_size(p) + k] = rng.uniform(0.1, 0.9) * stroke
    if len(y) > circuit_size(p) + len(MIXED):  # the vane folded: its rotor near its link
        slot = rotor_slot(p, 0)
        y[slot] = rng.uniform(-3.0, 3.0)
        y[slot + 1] = y[circuit_size(p)] + rng.uniform(-1e-3, 1e-3)
    return y


@pytest.mark.parametrize("supply_name", ["ideal_210bar", "excavator_pump", "compensated_pump"])
@pytest.mark.parametrize("folded", [False, True])
def test_the_mixed_blocks_analytic_jacobian_is_its_finite_difference_one(supply_name, folded):
    """A jet-pipe vane (on its hinge or folded with its rotor), a spool-valve cylinder and a
    jet-pipe cylinder on one supply: at 40 random states the analytic Jacobian of the block
    against forward differences (bound 1e-5 of its largest entry, the elbow's: the
    differences' truncation near an orifice's laminar transition), the supply's row and
    column (what the valves draw, and how the ports feel the supply) included."""
    from hydromj.hydraulics.circuit_block import circuit_block_jacobian
    from hydromj.hydraulics.integrator import finite_difference_jacobian

    supply = SUPPLY_PRESETS[supply_name]
    low, high = (2.12e7, 2.19e7) if supply_name == "compensated_pump" else (1.5e7, 2.4e7)
    p = pack_circuit(supply, MIXED, [ROTOR if folded else None, None, None])
    rng = np.random.default_rng(11)
    for _ in range(40):
        y = _random_block(rng, p, rng.uniform(low, high))
        u = np.array([rng.uniform(-1.2, 1.2), 0.0, rng.normal()] * 3)
        u[BRANCH_INPUTS + 0] = rng.uniform(-0.012, 0.012)  # the spool valve's current [A]
        analytic = np.empty((len(y), len(y)))
        circuit_block_jacobian(y, u, p, analytic)
        scale = block_scale(p)
        analytic *= scale[None, :] / scale[:, None]
        differences = finite_difference_jacobian(y, u, p, scale)
        largest = max(1.0, np.abs(differences).max())
        assert np.abs(analytic - differences).max() <= 1e-5 * largest


@pytest.mark.parametrize("supply_name", ["ideal_210bar", "excavator_pump"])
def test_the_jet_pipe_branchs_powers_sum_to_the_pumps_at_every_state(supply_name):
    """``pump = relief + pump_leak + valves + pistons + work + stored`` holds pointwise with
    jet-pipe branches (their orifices' and lines' heat, their ports' and lines' storage) at
    200 random states (bound 1e-9 of the largest term: the sum's rounding)."""
    supply = SUPPLY_PRESETS[supply_name]
    p = pack_circuit(supply, MIXED)
    rng = np.random.default_rng(13)
    powers = np.empty(N_POWERS)
    for _ in range(200):
        y = _random_block(rng, p, rng.uniform(1.5e7, 2.4e7))[: circuit_size(p)]
        u = np.array([rng.uniform(-1.2, 1.2), 0.0, rng.normal()] * 3)
        for k in range(3):
            stroke = MIXED[k][1].branch_values()["stroke"]
            u[BRANCH_INPUTS * k + 1] = rng.uniform(0.1, 0.9) * stroke
        circuit_powers(y, u, p, powers)
        parts = powers[
            [POWER_RELIEF, POWER_PUMP_LEAK, POWER_VALVES, POWER_PISTONS, POWER_WORK, POWER_STORED]
        ]
        assert powers[POWER_PUMP] == pytest.approx(parts.sum(), abs=1e-9 * np.abs(powers).max())


def test_the_compiled_jet_pipe_circuit_is_bit_identical_to_the_plain_one():
    """numba compiles the very same right-hand side, Jacobian and powers: a mixed circuit on
    a pump gives the same bits both ways at 20 random states."""
    from hydromj.hydraulics.circuit_block import circuit_block_jacobian, circuit_block_rhs

    fast_rhs = numba.njit(circuit_block_rhs)
    fast_jacobian = numba.njit(circuit_block_jacobian)
    fast_powers = numba.njit(circuit_powers)
    p = pack_circuit(PUMP, MIXED, [ROTOR, None, None])
    rng = np.random.default_rng(17)
    for _ in range(20):
        y = _random_block(rng, p, rng.uniform(1.5e7, 2.4e7))
        u = np.array([rng.uniform(-1.2, 1.2), 0.0, rng.normal()] * 3)
        for plain_fn, fast_fn, shape in (
            (circuit_block_rhs, fast_rhs, (len(y),)),
            (circuit_block_jacobian, fast_jacobian, (len(y), len(y))),
        ):
            plain, fast = np.empty(shape), np.empty(shape)
            plain_fn(y, u, p, plain)
            fast_fn(y, u, p, fast)
            assert np.array_equal(plain, fast)
        plain, fast = np.empty(N_POWERS), np.empty(N_POWERS)
        y_circuit = y[: circuit_size(p)]
        circuit_powers(y_circuit, u, p, plain)
        fast_powers(y_circuit, u, p, fast)
        assert np.array_equal(plain, fast)


def test_a_jet_pipe_vane_and_a_cylinder_on_one_pump_balance_their_energy():
    """SciPy's BDF on the circuit's own equations: a jet-pipe vane swinging a mass and a
    spool-valve cylinder lifting a load on one pump. Over the run the
    pump's energy equals the heat, the work and what the oil, the gas and the lines stored
    (the integrals of the power terms, bound 1e-9 of the pump's: the terms sum pointwise),
    and each jet-pipe chamber's volume balance closes: what its line delivered equals the
    swept volume, the compression and the leakage (bound 1e-4 of the swept volume: the
    trapezoid over 4001 samples)."""
    branches = [(JET, VANE), (SPOOL, BOOM)]
    loads = [RodLoad(1.2, 0.05, 0.0), RodLoad(0.1, 500.0, 5000.0)]
    p = pack_circuit(PUMP, branches)
    level = 0.5 * (PUMP.supply_pressure_pa + PUMP.return_pressure_pa)
    y0 = np.zeros(circuit_size(p))
    y0[SUPPLY_PRESSURE] = PUMP.supply_pressure_pa
    jet = state_base(p, 0)
    y0[jet + 3 : jet + 5] = level  # the ports
    y0[jet + 7 : jet + 9] = level  # the chambers
    spool = state_base(p, 1)
    y0[spool + 2 : spool + 4] = 5e6

    def currents(t):
        return [0.3 if t < 0.3 else -0.2, 0.006 if t < 0.4 else -0.004]

    trace = simulate_circuit(PUMP, branches, loads, currents, 0.8, y0, samples=4001)
    energy = trace.energy_j[-1]
    assert energy[POWER_VALVES] > 0.0 and energy[POWER_WORK] != 0.0
    parts = energy[
        [POWER_RELIEF, POWER_PUMP_LEAK, POWER_VALVES, POWER_PISTONS, POWER_WORK, POWER_STORED]
    ].sum()
    assert parts == pytest.approx(energy[POWER_PUMP], rel=1e-9)
    angle = trace.extension_m[:, 0]
    assert np.ptp(angle) > 0.2  # the vane swung
    swept = VANE.displacement_m3_per_rad * (angle[-1] - angle[0])
    values = VANE.branch_values()
    cap = trace.states[:, jet + CHAMBER1_PRESSURE]
    mid_angle = 0.5 * (angle[1:] + angle[:-1])
    volume = values["cap_dead"] + values["cap_area"] * mid_angle
    mid_p = 0.5 * (cap[1:] + cap[:-1])
    beta = np.vectorize(bulk_modulus)(mid_p, PUMP.bulk_modulus_pa, PUMP.entrained_air_fraction)
    compression = np.sum(volume / beta * np.diff(cap))
    delivered = trace.cap_inflow_m3[-1, 0]
    leaked = trace.piston_leak_m3[-1, 0]
    assert delivered == pytest.approx(swept + compression + leaked, abs=1e-4 * abs(swept))


# --- inside MuJoCo: a user model with a jet-pipe wrist and two cylinders on one pump ---------

WRIST = MODELS_DIR / "cylinder_examples" / "jet_pipe_wrist.xml"


def _wrist_currents(t: float) -> list[float]:
    """The boom's and stick's spool currents [A] (10 mA rated) and the wrist's jet pipe's
    (1 A rated)."""
    return [0.002 * math.sin(2 * math.pi * t), -0.001, 0.3 * math.sin(4 * math.pi * t)]


def test_the_wrist_model_declares_a_jet_pipe_among_spool_valves():
    spec = load_circuit_scene(WRIST).circuit
    assert [b.valve.kind for b in spec.branches] == ["spool", "spool", "jet_pipe"]
    assert [b.states for b in spec.branches] == [4, 4, 9]
    assert not spec.supply.ideal  # one pump feeds all three


def test_the_jet_pipe_wrist_in_mujoco_converges_to_the_bdf_reference():
    """Open loop for 0.5 s (the boom and the stick on their spool valves, the wrist's jet pipe
    on a 2 Hz sine), MuJoCo's run against SciPy's BDF on the same equations (MuJoCo's
    rigid-body functions for the mechanics, the circuit block's right-hand side for the
    hydraulics). First order in the step: the errors halve (ratios 1.8-2.2; measured 2.02 on
    the joints, 1.94 on the states) and stay under 1.5x what was measured at 0.5 ms (joints
    7.13e-4 rad, the circuit's pressures 1.50 bar)."""
    scene = load_circuit_scene(WRIST)
    reference = simulate_machine(scene.model, scene.circuit, _wrist_currents, 0.5, samples=101)
    assert np.ptp(reference.qpos, axis=0).min() > 0.05  # every joint moved
    errors = []
    for dt, (angle_bound, pressure_bound) in {
        5e-4: (7.13e-4, 1.50e5),
        2.5e-4: (None, None),
    }.items():
        run = sample_open_loop(scene, _wrist_currents, dt, 0.5, 100)
        angle = np.abs(run.qpos - reference.qpos[1:]).max()
        states = np.abs(run.states - reference.states[1:]).max()
        if angle_bound is not None:
            assert angle < 1.5 * angle_bound and states < 1.5 * pressure_bound
        errors.append((angle, states))
    (a0, s0), (a1, s1) = errors
    assert 1.8 < a0 / a1 < 2.2 and 1.8 < s0 / s1 < 2.2


def test_the_compiled_step_of_a_jet_pipe_circuit_is_the_plain_one_on_mujocos_arrays():
    """The step the leader's callback runs, compiled and plain, on a running wrist model's
    arrays: the same bits, and the rates MuJoCo was handed."""
    from hydromj.hydraulics.circuit_step import step_circuit
    from hydromj.hydraulics.compiled import compiled_step_circuit

    plant = CircuitPlant(load_circuit_scene(WRIST))
    try:
        plant.set_currents([0.002, -0.001, 0.4])
        plant.step(300)
        m, d, spec = plant.model, plant.data, plant.spec
        mujoco.mj_forward(m, d)
        args = (
            spec.supply_member.act_adr,
            np.array([b.member.act_adr for b in spec.branches], dtype=np.int64),
            np.array([b.member.ctrl_adr for b in spec.branches], dtype=np.int64),
            np.array([b.member.actuator_id for b in spec.branches], dtype=np.int64),
            spec.packed(),
            m.opt.timestep,
            plant.max_substep_s,
        )
        arrays = (d.act, d.ctrl, d.actuator_length, d.actuator_velocity)
        plain, fast = np.zeros(m.na), np.zeros(m.na)
        assert step_circuit(arrays[0], plain, *arrays[1:], *args)
        assert compiled_step_circuit()(arrays[0], fast, *arrays[1:], *args)
        assert plain.tobytes() == fast.tobytes() == d.act_dot.tobytes()
        assert np.abs(plain[spec.branches[2].member.act_adr :]).max() > 0.0
    finally:
        plant.close()


def test_servos_drive_the_spool_cylinders_and_the_jet_pipe_vane_sharing_one_pump():
    """The machine's run: position servos on all three, the wrist's own gain for its 1 A
    valve declared by the model (4 A/rad: the full current at 0.25 rad). The wrist turns its
    0.4 rad and settles on its last waypoint, the boom holds, each to within what its
    proportional servo leaves against gravity (bound 1.5x what was measured over the last
    0.1 s: boom 0.059 mm, wrist 0.033 mrad; the wrist lags by at most 76 mrad while moving);
    the plain and compiled loops give the same rows bit for bit."""
    scene = load_circuit_scene(WRIST)
    rows = {}
    for fast in (True, False):
        with MachineRun(scene, duration_s=2.0, fast_path=fast) as run:
            assert run.actuator_servos["wrist"].angle_gain_a_per_rad == 4.0
            assert run.actuator_servos["boom"] == CylinderServoParams()
            rows[fast] = run.run().traces
    for name in rows[True]:
        assert np.array_equal(np.asarray(rows[True][name]), np.asarray(rows[False][name])), name
    traces = rows[True]
    time_s = np.asarray(traces["time_s"])
    late = time_s > 1.9
    wrist = np.asarray(traces["position/wrist/actual_rad"])
    wrist_ref = np.asarray(traces["position/wrist/reference_rad"])
    assert np.ptp(wrist) > 0.35  # it turned through the commanded 0.4 rad
    assert np.abs(wrist - wrist_ref)[late].max() < 1.5 * 3.3e-5
    assert np.abs(wrist - wrist_ref).max() < 1.5 * 0.076
    boom = np.asarray(traces["position/boom/actual_m"])
    boom_ref = np.asarray(traces["position/boom/reference_m"])
    assert np.abs(boom - boom_ref)[late].max() < 1.5 * 5.9e-5
    assert np.abs(np.asarray(traces["valve/wrist/current_a"])).max() <= 1.0


# --- the paper's controller on a machine's jet-pipe vane -------------------------------------


def test_a_jet_pipe_vane_branch_gives_back_the_elbows_parameters_and_reduced_model():
    """The elbow's actuator as a circuit branch gives back the elbow's parameter set exactly,
    so the controller's reduced model of the branch is the elbow's: the same fitted flow
    gain, leakage and bulk modulus (:func:`~hydromj.sim.mechanics.nominal_reduced_model`)."""
    from hydromj.bridge.circuit_blocks import Branch, CircuitMember
    from hydromj.hydraulics.steady_state import (
        load_leakage_m3_s_pa,
        valve_flow_gain,
        working_bulk_modulus_pa,
    )
    from hydromj.sim.joint_model import joint_reduced_model

    assert JET.hydraulic_params(ELBOW_SUPPLY, VANE) == ELBOW
    branch = Branch(CircuitMember(1, "wrist", 1, 1), JET, VANE)
    model = joint_reduced_model(branch, ELBOW_SUPPLY, 0.05)
    gain = valve_flow_gain(ELBOW)
    assert model.flow_gain_m3_s_a_sqrt_pa == gain
    assert model.leakage_m3_per_s_pa == load_leakage_m3_s_pa(ELBOW, gain)
    assert model.bulk_modulus_pa == working_bulk_modulus_pa(ELBOW)
    assert model.total_volume_m3 == ELBOW.total_volume_m3
    assert model.gravity_torque_nm == 0.0


def test_the_papers_controller_turns_the_jet_pipe_wrist_while_servos_hold_the_cylinders():
    """The README's example: the paper's impedance controller on the wrist's jet-pipe vane
    along a 0.4 rad cycloid in 1 s (its §5.2 set, in free space: τ_e = 0, so θ_I is θ_d
    through eq. 19), position servos holding the boom and the stick, one pump. Bounds 1.5x
    what was measured: the hinge follows θ_I to 14.1 mrad while moving and θ_d to 4.8 mrad
    after 1.5 s; the cylinders stay within 0.40 mm (boom) and 0.94 mm (stick) of their
    holds; the current never passes the valve's ±1 A. The plain and fast paths give the
    same rows bit for bit (the compiled loop and the Python one); the recording carries the
    controller's signals."""
    from hydromj.control.trajectories import Cycloid
    from hydromj.sim.machine_control import IMPEDANCE_TRACES, JointImpedance
    from hydromj.sim.machine_traces import joint_signal_trace

    scene = load_circuit_scene(WRIST)
    wrist = JointImpedance(trajectory=Cycloid(amplitude_rad=0.4, rise_time_s=1.0))
    traces = {}
    for fast in (True, False):
        with MachineRun(scene, duration_s=2.0, impedance={"wrist": wrist}, fast_path=fast) as run:
            assert run.compiled_loop == fast
            traces[fast] = run.run().traces
    for name in traces[True]:
        assert np.array_equal(np.asarray(traces[True][name]), np.asarray(traces[False][name]))
    tr = {name: np.asarray(values) for name, values in traces[True].items()}
    for signal in IMPEDANCE_TRACES:
        assert joint_signal_trace(signal, "wrist") in tr
    time_s = tr["time_s"]
    angle = tr["position/wrist/actual_rad"] - VANE.travel_rad / 2.0  # the hinge's angle
    assert np.abs(angle - tr["joint/wrist/impedance_rad"]).max() < 1.5 * 14.1e-3
    late = time_s > 1.5
    assert np.abs(angle - tr["joint/wrist/desired_rad"])[late].max() < 1.5 * 4.8e-3
    assert np.ptp(angle) > 0.39
    assert np.all(tr["torque/wrist/environment_nm"] == 0.0)  # free space
    assert np.abs(tr["valve/wrist/current_a"]).max() <= 1.0
    for name, bound in (("boom", 0.40e-3), ("stick", 0.94e-3)):
        error = tr[f"position/{name}/actual_m"] - tr[f"position/{name}/reference_m"]
        assert np.abs(error).max() < 1.5 * bound, name


@pytest.mark.parametrize(
    "name, match",
    [
        ("boom", "drives a vane's hinge; 'boom' is a cylinder"),
        ("elbow", "no such actuator"),
    ],
)
def test_the_impedance_controller_on_a_cylinder_or_an_unknown_actuator_is_refused(name, match):
    from hydromj.errors import ParameterError
    from hydromj.sim.machine_control import JointImpedance

    with pytest.raises(ParameterError, match=match):
        MachineRun(load_circuit_scene(WRIST), duration_s=0.1, impedance={name: JointImpedance()})


@pytest.mark.parametrize("fast", [True, False])
def test_a_reset_run_ticks_by_hand_as_a_fresh_one_impedance_filters_included(fast):
    """Ticked by hand, reset, ticked again: the same rows as the first time, bit for bit
    (the reset clears the impedance controller's filters, as the viewer's reset needs), and
    the same on the compiled loop (a tick a call) as on the Python one."""
    from hydromj.control.trajectories import Cycloid
    from hydromj.sim.machine_control import JointImpedance

    wrist = JointImpedance(trajectory=Cycloid(amplitude_rad=0.4, rise_time_s=0.2))
    ticked = {}
    for path in (fast, not fast):
        scene = load_circuit_scene(WRIST)
        with MachineRun(scene, duration_s=1.0, impedance={"wrist": wrist}, fast_path=path) as run:
            run.reset()
            first = [run.tick() for _ in range(100)]
            run.reset()
            again = [run.tick() for _ in range(100)]
            ticked[path] = np.array(first)
        assert np.array_equal(np.array(first), np.array(again))
    assert np.ptp(ticked[fast][:, 1:], axis=0).max() > 0.0  # it moved
    assert ticked[True].tobytes() == ticked[False].tobytes()


@pytest.mark.parametrize("jacobian", ["dense", "sparse"])
@pytest.mark.parametrize("variant", ["paper", "robust"])
def test_the_compiled_loop_runs_the_impedance_vane_as_the_python_loop_in_contact(
    tmp_path, jacobian, variant
):
    """The wrist driven by the paper's controller past its joint's limit (1 rad asked, the
    hinge stops at 0.9), with a desired torque that ramps: the environment's torque on the
    hinge is the limit's constraint force, read from MuJoCo's constraint rows (dense or
    sparse Jacobian). The compiled loop gives the Python loop's rows bit for bit, and the
    controllers end in the same state; the contact is there (tens of N·m for a third of
    the run)."""
    from hydromj.control.trajectories import Cycloid, RampTorque
    from hydromj.sim.machine_control import JointImpedance

    text = WRIST.read_text(encoding="utf-8")
    option = '<option timestep="0.0005"/>'
    assert option in text
    path = tmp_path / "wrist.xml"
    path.write_text(text.replace(option, f'<option timestep="0.0005" jacobian="{jacobian}"/>'))
    wrist = JointImpedance(
        trajectory=Cycloid(amplitude_rad=1.0, rise_time_s=0.5),
        contact_torque=RampTorque(torque_nm=5.0, rise_time_s=0.5),
        variant=variant,
    )
    runs = {}
    for fast in (True, False):
        scene = load_circuit_scene(path)
        with MachineRun(scene, duration_s=1.0, impedance={"wrist": wrist}, fast_path=fast) as run:
            assert run.compiled_loop == fast
            runs[fast] = (run.run(), run.controller_state())
    (fast, fast_state), (plain, plain_state) = runs[True], runs[False]
    assert fast.traces.keys() == plain.traces.keys()
    for trace, values in fast.traces.items():
        assert values.tobytes() == plain[trace].tobytes(), trace
    assert fast_state.tobytes() == plain_state.tobytes()
    torque = np.abs(fast["torque/wrist/environment_nm"])
    assert torque.max() > 50.0 and np.mean(torque > 1.0) > 0.05


def test_a_setpoint_of_the_users_own_runs_the_python_loop_and_says_why():
    """An impedance vane's trajectory of a type of the user's (a Python callable the
    compiled loop cannot call) takes the Python loop; the run says which and why."""
    from hydromj.control.trajectories import Cycloid, Setpoint
    from hydromj.sim.machine_control import JointImpedance

    class Held:
        row = ()

        def __call__(self, time_s: float) -> Setpoint:
            return Setpoint(0.1, 0.0, 0.0, 0.0)

    wrist = JointImpedance(trajectory=Held())
    with MachineRun(load_circuit_scene(WRIST), duration_s=0.1, impedance={"wrist": wrist}) as run:
        assert not run.compiled_loop
        assert "trajectory of 'wrist' is of its own (Held)" in run.loop_refusal()
        result = run.run()
    assert np.isfinite(result["joint/wrist/desired_rad"]).all()
    wrist = JointImpedance(trajectory=Cycloid())
    with MachineRun(load_circuit_scene(WRIST), duration_s=0.1, impedance={"wrist": wrist}) as run:
        assert run.compiled_loop and run.loop_refusal() is None


def _elbow_as_one_branch_circuit(folder) -> str:
    """The shipped elbow model (``models/sarcos_elbow/elbow.xml``) declared as a circuit: an
    ideal supply at the elbow's pressure and oil, and its actuator a jet-pipe vane of the
    elbow's displacement, chambers and leakage, folded with the elbow's own rotor and shaft
    (its ``hydromj:valve:rotor:*`` numbers, one vocabulary), the vane's seal friction nil
    (the elbow's is the joint's ``frictionloss``, in both)."""
    text = (MODELS_DIR / "sarcos_elbow" / "elbow.xml").read_text()
    declared = '<text name="hydromj:valve" data="sarcos_elbow"/>'
    fields = [f.name for f in dataclasses.fields(SupplyParams)]
    supply = {name: getattr(ELBOW, name) for name in fields if hasattr(ELBOW, name)}
    vane = {
        "displacement_m3_per_rad": VANE.displacement_m3_per_rad,
        "chamber_volume_m3": VANE.chamber_volume_m3,
        "leakage_m3_per_s_pa": VANE.leakage_m3_per_s_pa,
        "travel_rad": 3.0,  # the hinge's range, -1.5 to 1.5 rad
        "coulomb_friction_nm": 0.0,
        "viscous_friction_nm_s_rad": 0.0,
    }
    numbers = [f'<numeric name="hydromj:supply:{k}" data="{v!r}"/>' for k, v in supply.items()]
    numbers += [f'<numeric name="hydromj:valve:vane:{k}" data="{v!r}"/>' for k, v in vane.items()]
    circuit = "\n".join(
        [
            '<text name="hydromj:supply" data="supply ideal_210bar"/>',
            '<text name="hydromj:valve" data="vane sarcos_vane sarcos_jet_pipe"/>',
            *numbers,
        ]
    )
    actuator = (
        '<general name="supply" joint="elbow" gear="0" dyntype="user" gaintype="user" '
        'biastype="user" actdim="1"/>\n<general name="valve" joint="elbow" dyntype="user" '
        'gaintype="user" biastype="user" actdim="11"/>'
    )
    assert declared in text and 'ctrlrange="-1 1"/>' in text
    text = text.replace(declared, circuit)
    start = text.index('<general name="valve"')
    end = text.index("/>", start) + 2
    path = folder / "elbow_circuit.xml"
    path.write_text(text[:start] + actuator + text[end:])
    return str(path)


def test_the_elbow_as_a_one_branch_circuit_runs_as_the_elbow_in_mujoco(tmp_path):
    """The elbow's plant (its own actuator callback) and the same elbow declared as a
    one-branch circuit (the circuit's callback: a jet pipe on an ideal supply, the rotor
    folded), started from one state and driven by one current (a 2 Hz sine of 0.2 A, held
    over each 1 ms tick) for 0.5 s: the link's angle and the chamber pressures agree to
    1e-12 of the swing and of the supply (measured 3e-14 and 2e-14: the right-hand sides
    agree but for the chambers' volumes, which round apart by a few ulps, and the loop is
    stable, so rounding does not grow). The circuit measures the rotor from its travel's end,
    the elbow from its middle. The ground for running the elbow through the circuit's code."""
    from hydromj.sim import RunConfig, Simulation, load_scene
    from tests.utils import OpenLoop

    period_s = 1e-3

    def current(t: float) -> float:
        return 0.2 * math.sin(2 * math.pi * 2.0 * math.floor(t / period_s + 1e-9) * period_s)

    config = RunConfig(duration_s=0.5)
    with Simulation(load_scene("free_space"), OpenLoop(current), config) as sim:
        start = (sim.data.qpos.copy(), sim.data.qvel.copy(), sim.data.act.copy())
        timestep_s = sim.model.opt.timestep
        elbow = sim.run()
    circuit = load_circuit_scene(_elbow_as_one_branch_circuit(tmp_path))
    assert circuit.model.opt.timestep == timestep_s
    plant = CircuitPlant(circuit, timestep_s=timestep_s)
    try:
        d = plant.data
        d.qpos[:], d.qvel[:] = start[0], start[1]
        branch = circuit.circuit.branches[0].member.act_adr
        d.act[branch : branch + len(start[2])] = start[2]
        d.act[branch + JET_BRANCH_STATES] += 1.5  # the rotor from its travel's end
        mujoco.mj_forward(plant.model, d)
        steps = round(period_s / circuit.model.opt.timestep)
        angle, pressure = [], []
        for _ in range(len(elbow["time_s"])):
            plant.set_currents([current(plant.time_s)])
            for _ in range(steps):
                plant.step()
            angle.append(d.qpos[0])
            pressure.append(d.act[branch + CHAMBER1_PRESSURE])
    finally:
        plant.close()
    # the elbow's rows are its ticks' starts: row k + 1 is the state after tick k
    theta = elbow["theta_rad"]
    swing = np.ptp(theta)
    assert swing > 0.2  # it moved: 0.23 rad
    assert np.abs(theta[1:] - angle[:-1]).max() <= 1e-12 * swing
    assert np.abs(elbow["p1_pa"][1:] - pressure[:-1]).max() <= 1e-12 * ELBOW.supply_pressure_pa


def _elbow_scene_as_circuit(folder, scene: str, relays: bool = True) -> str:
    """A shipped elbow scene with its model declared as a one-branch circuit
    (:func:`_elbow_as_one_branch_circuit`), its environment as the scene declares it. Without
    ``relays``: the torque motor's play and the joint's ``frictionloss`` at 0, as the
    elbow's design rule takes them out (they have no linear twin)."""
    from hydromj.resources import SCENES_DIR

    model_path = Path(_elbow_as_one_branch_circuit(folder))
    model = model_path.name
    if not relays:
        text = model_path.read_text()
        assert 'frictionloss="2.0"' in text
        play = '<numeric name="hydromj:valve:valve:hysteresis_half_width_a" data="0.0"/>'
        text = text.replace('frictionloss="2.0"', 'frictionloss="0"')
        model_path.write_text(text.replace("<custom>", f"<custom>\n{play}", 1))
    text = (SCENES_DIR / f"{scene}.xml").read_text()
    text = text.replace("../models/sarcos_elbow/elbow.xml", model)
    path = folder / f"{scene}.xml"
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize(
    "scene", ["free_space", "torsional_wall", "damped_wall", "swaying_pole", "brittle_roof"]
)
def test_the_elbow_as_a_circuit_under_the_papers_controller_runs_as_the_elbow(scene):
    """The paper's impedance controller on the shipped elbow scene read as a one-branch
    circuit (:mod:`hydromj.model.elbow_circuit`; the circuit's plant, loop and controllers)
    and the elbow's own run, each with the shipped
    spec's trajectory, impedance, gains and desired torque, for 2 s: the vane's controller
    believes the elbow's nominal model field for field (its hinge's mechanics read from
    MuJoCo, the jet pipe's flows fitted as the elbow's), both start at the jet pipe's null
    point, and the traces agree: the angle to 1e-9 of its swing, the chamber pressures to
    1e-9 of the supply, the current to 1e-8 A (measured: free 1.5e-12, 1.7e-12, 5e-12 A;
    wall 4e-13, 2e-12, 6e-12 A; damped wall 6.5e-12, 1.8e-10, 1.1e-9 A, its current riding
    the ±1 A limit: the chambers' volumes round apart by a few ulps, as open loop, where the
    angles agree to 3e-14, and a stable loop keeps it small; the gains turn it to amperes).
    The environments that move by a driver run it in both plants, in Python (swaying pole
    2.3e-13 of the swing, 7.7e-13 of the supply, 2.0e-12 A; brittle roof 2e-14, 1.9e-13,
    2e-13 A), the pole's angle the same trace, the roof broken at the same tick. Not on the
    spring paddle, whose run is chaotic: a 1e-13 change of the elbow's own supply pressure
    moves its angle by 6e-3 rad."""
    from hydromj.sim.machine_control import JointImpedance
    from hydromj.spec import RunSpec

    spec = RunSpec(scene=scene).with_changes({"run.duration_s": 2.0})
    with spec.build() as sim:
        c = sim.controller
        believed = c.model
        elbow = sim.run()
    assert elbow.completed
    vane = JointImpedance.like(c)
    circuit_scene = load_circuit_scene(scene)  # the shipped scene, read in the circuit's words
    with MachineRun(circuit_scene, duration_s=2.0, impedance={"valve": vane}) as run:
        driven = sim.plant.driver is not None
        assert run.compiled_loop is not driven
        assert run.controller.controllers[0].model == believed
        circuit = run.run()
    assert circuit.completed
    for name in ("environment/angle_rad", "environment/broken"):
        assert (name in elbow.traces) is (name in circuit.traces)
        if name in elbow.traces:  # the pole's angle: a function of time; the roof's break
            assert np.array_equal(elbow[name], circuit[name])
    if scene == "brittle_roof":
        assert elbow["environment_broken"].any()  # it broke, mid-run
    theta = elbow["theta_rad"]
    assert len(theta) == len(circuit["joint/elbow/actual_rad"]) == 2000
    assert np.ptp(theta) > 0.1  # it moved: 0.12 rad to the wall, 0.30 free
    assert np.abs(theta - circuit["joint/elbow/actual_rad"]).max() <= 1e-9 * np.ptp(theta)
    for side, name in (("p1_pa", "cap_pa"), ("p2_pa", "rod_pa")):
        difference = np.abs(elbow[side] - circuit[f"pressure/valve/{name}"]).max()
        assert difference <= 1e-9 * ELBOW.supply_pressure_pa
    assert np.abs(elbow["current_a"] - circuit["valve/valve/current_a"]).max() <= 1e-8


@pytest.mark.parametrize("scene", ELBOW_SCENES)
def test_an_elbow_scene_declared_as_a_circuit_keeps_its_environment(scene, tmp_path):
    """A circuit's scene reads the environment it was written from as the elbow's does (one
    vocabulary): the same environment as the shipped scene's, checked against what its
    numbers build."""
    from hydromj.sim import load_scene

    circuit = load_circuit_scene(_elbow_scene_as_circuit(tmp_path, scene))
    assert circuit.environment is not None
    assert circuit.environment == load_scene(scene).environment


def test_a_circuit_scene_is_what_its_environments_numbers_build(tmp_path):
    """An edit of an environment's number alone (the wall's stiffness, its contact left as
    it was) is refused in a circuit's scene as in the elbow's, naming what to do."""
    path = Path(_elbow_scene_as_circuit(tmp_path, "torsional_wall"))
    text = path.read_text()
    declared = 'name="hydromj:environment:stiffness_nm_rad" data="112.98482902761668"'
    assert declared in text
    path.write_text(text.replace(declared, declared.replace("112.98482902761668", "300")))
    with pytest.raises(SceneError, match="is not what those numbers build"):
        load_circuit_scene(path)


@pytest.mark.parametrize(
    ("scene", "driver"), [("swaying_pole", "SwayDriver"), ("brittle_roof", "BreakDriver")]
)
def test_an_environment_moved_by_a_driver_runs_it_in_a_circuits_python_loop(
    scene, driver, tmp_path
):
    """A swaying pole's motion and a roof's break are their drivers' (Python, as on the
    elbow's plant): a circuit's run says why its ticks leave the compiled loop, naming the
    driver, and records the environment's own signal under ``environment/``."""
    scene_ = load_circuit_scene(_elbow_scene_as_circuit(tmp_path, scene))
    assert scene_.environment.kind == scene
    with MachineRun(scene_, duration_s=0.01) as run:
        assert run.loop_refusal() == f"the environment's driver ({driver}) runs in Python"
        result = run.run()
    assert result.completed
    assert [n for n in result.traces if n.startswith("environment/")] == [
        "environment/angle_rad" if scene == "swaying_pole" else "environment/broken"
    ]


@pytest.mark.parametrize(
    ("environment", "body"), [("swaying_pole", "pole"), ("brittle_roof", "roof")]
)
def test_a_driver_on_a_model_without_its_bodies_is_refused(environment, body):
    """A moving environment handed to a model that lacks what its driver moves (the boom's,
    given a pole by hand: a loader never builds one) is refused by name before the hub serves
    the model, not run on whatever body index -1 reads."""
    from hydromj.environments.registry import ENVIRONMENTS

    boom = load_circuit_scene("boom_ground")
    scene = dataclasses.replace(boom, environment=ENVIRONMENTS[environment]())
    with pytest.raises(SceneError, match=f"moves the mocap body '{body}', which the model lacks"):
        CircuitPlant(scene)
