"""Folded vanes in a circuit: the rotor and the flexible shaft inside the circuit's implicit
block (hydromj.hydraulics.circuit_rotor), checked against an analytic mode, SciPy's BDF on
the whole arm, a static balance, the compiled twin, and the declarations a scene may get
wrong."""

from __future__ import annotations

import copy
import dataclasses
import math

import mujoco
import numpy as np
import pytest

from hydromj.circuit_params import VaneParams
from hydromj.errors import SceneError
from hydromj.hydraulics.circuit_layout import (
    SPOOL_CAP_PRESSURE,
    SPOOL_ROD_PRESSURE,
    SPOOL_ROTOR_POSITION,
    SPOOL_ROTOR_RATE,
    block_scale,
    block_size,
    pack_circuit,
    rotor_slot,
)
from hydromj.hydraulics.circuit_step import circuit_readings, readings_size, step_circuit
from hydromj.hydraulics.compiled import compiled_circuit_readings, compiled_step_circuit
from hydromj.hydraulics.fluid import bulk_modulus
from hydromj.hydraulics.integrator import advance
from hydromj.params import RotorParams
from hydromj.presets import SUPPLY_PRESETS, VALVE_PRESETS, VANE_PRESETS
from hydromj.resources import MODELS_DIR
from hydromj.sim.circuit_plant import CircuitPlant, sample_open_loop
from hydromj.sim.circuit_reference import simulate_machine
from hydromj.sim.circuit_scene import load_circuit_scene

ARM = MODELS_DIR / "sarcos_arm" / "arm.xml"
LEVER = MODELS_DIR / "cylinder_examples" / "lever.xml"


def _retracted(spec) -> np.ndarray:
    return np.array([b.actuator.branch_values()["retracted_length"] for b in spec.branches])


def test_the_arm_declares_every_vane_folded():
    spec = load_circuit_scene("arm_free_space").circuit
    assert [b.rotor is not None for b in spec.branches] == [True, True, True]
    assert [b.states for b in spec.branches] == [6, 6, 6]


def test_a_folded_rotor_against_a_held_link_rings_at_its_shaft_and_oil_columns_mode():
    """The block alone, the valve closed (no Coulomb friction), the link held at mid-travel,
    the rotor kicked: it rings at ``sqrt((K_s + K_h) / J_v)`` with ``K_h = beta D^2 (1/V1 +
    1/V2)``, damped by ``(b + c_s) / (2 sqrt((K_s + K_h) J_v))``. Bounds: the frequency
    within 0.1 % (SDIRK2's phase error at omega h = 0.04 is ~1e-4; measured 2.5e-4, with the
    bulk modulus's pressure slope), the decay at least the viscous terms' and within 5 % of
    them (the valve's closed lands leak, which only adds: measured +3 %)."""
    vane = dataclasses.replace(VANE_PRESETS["sarcos_vane"], coulomb_friction_nm=0.0)
    supply = SUPPLY_PRESETS["sarcos_3000psi"]
    rotor = RotorParams(2e-3, 0.0, 2.5e4, 0.3)
    p = pack_circuit(supply, [(VALVE_PRESETS["servo_4lpm"], vane)], [rotor])
    mid = vane.travel_rad / 2.0
    level = 0.5 * (supply.supply_pressure_pa + supply.return_pressure_pa)
    y = np.zeros(block_size(p))
    y[0] = supply.supply_pressure_pa
    y[1 + SPOOL_CAP_PRESSURE] = y[1 + SPOOL_ROD_PRESSURE] = level
    slot = rotor_slot(p, 0)
    y[5], y[slot], y[slot + 1] = mid, 0.01, mid  # rotor, its rate [rad/s], the link
    u = np.array([0.0, mid, 0.0])
    h = 1e-5
    rates = []
    out = np.empty_like(y)
    for _ in range(2000):
        assert advance(y, u, p, block_scale(p), h, h, out)
        y[:] = out
        rates.append(y[slot])
    rates = np.array(rates)
    t = h * np.arange(1, len(rates) + 1)
    down = [i for i in range(len(rates) - 1) if rates[i] > 0.0 >= rates[i + 1]]
    crossings = [t[i] - rates[i] * h / (rates[i + 1] - rates[i]) for i in down]
    assert len(crossings) >= 10
    beta = bulk_modulus(level, supply.bulk_modulus_pa, supply.entrained_air_fraction)
    d_v, volume = vane.displacement_m3_per_rad, vane.chamber_volume_m3
    stiffness = rotor.shaft_stiffness_nm_rad + beta * d_v * d_v * 2.0 / volume
    omega = math.sqrt(stiffness / rotor.inertia_kg_m2)
    zeta = (vane.viscous_friction_nm_s_rad + rotor.shaft_damping_nm_s_rad) / (
        2.0 * math.sqrt(stiffness * rotor.inertia_kg_m2)
    )
    measured = 2.0 * math.pi / np.diff(crossings).mean()
    assert measured == pytest.approx(omega * math.sqrt(1.0 - zeta**2), rel=1e-3)
    peaks = [rates[i] for i in range(1, len(rates) - 1) if rates[i - 1] < rates[i] > rates[i + 1]]
    decrement = math.log(peaks[0] / peaks[3]) / (3 * 2.0 * math.pi)
    assert zeta <= decrement < 1.05 * zeta


def _arm_without_gravity():
    scene = load_circuit_scene("arm_free_space")
    model = copy.copy(scene.model)
    model.opt.gravity[:] = 0.0
    return dataclasses.replace(scene, model=model)


def _arm_currents(t: float) -> list[float]:
    """10 % of the rated currents: the joints swing 0.3-0.9 rad in 1 s, clear of the stops."""
    return [
        1e-3 * math.sin(2 * math.pi * t),
        -1e-3 * math.sin(2 * math.pi * 1.5 * t),
        1e-3 * math.sin(2 * math.pi * 2 * t),
    ]


def test_the_folded_arm_converges_to_the_bdf_reference():
    """The arm's three folded vanes, open loop for 1 s (gravity off: it would drop from
    equal chambers) against SciPy's BDF on MuJoCo's rigid-body functions with the same block
    right-hand side: first order in the step (ratio 1.8-2.4; measured 2.25) under 1.5x what
    was measured at the arm's 0.25 ms and at 0.125 ms (joints 0.89 and 0.39 mrad, chambers
    0.147 and 0.074 bar, shafts' twist 3.2 and 1.5 µrad against twists up to 0.67 mrad)."""
    scene = _arm_without_gravity()
    reference = simulate_machine(scene.model, scene.circuit, _arm_currents, 1.0, samples=201)
    assert np.ptp(reference.qpos, axis=0).min() > 0.3
    retracted = _retracted(scene.circuit)
    twist_reference = reference.rotors[1:, 0::2] - (reference.qpos[1:] - retracted)
    assert np.abs(twist_reference).max() > 5e-4  # the shafts carry the motion
    chambers = [1 + 4 * k + i for k in range(3) for i in (SPOOL_CAP_PRESSURE, SPOOL_ROD_PRESSURE)]
    rotor_adrs = [b.member.act_adr + SPOOL_ROTOR_POSITION for b in scene.circuit.branches]
    errors = []
    for dt, (angle_bound, pressure_bound, twist_bound) in {
        2.5e-4: (8.9e-4, 1.47e4, 3.2e-6),
        1.25e-4: (3.95e-4, 7.4e3, 1.55e-6),
    }.items():
        run = sample_open_loop(scene, _arm_currents, dt, 1.0, 200)
        assert np.allclose(run.time_s, reference.time_s[1:], rtol=0.0, atol=1e-9)
        angle_error = np.abs(run.qpos - reference.qpos[1:]).max()
        pressure_error = np.abs(run.states - reference.states[1:])[:, chambers].max()
        twists = run.act[:, rotor_adrs] - (run.qpos - retracted)
        twist_error = np.abs(twists - twist_reference).max()
        assert angle_error < 1.5 * angle_bound
        assert pressure_error < 1.5 * pressure_bound
        assert twist_error < 1.5 * twist_bound
        errors.append(angle_error)
    assert 1.8 < errors[0] / errors[1] < 2.4


def test_a_folded_arm_held_by_its_chambers_rests_on_its_wound_shafts():
    """At the home pose, each chamber pair at ``g(q) / D_v`` and each shaft wound by
    ``g(q) / K_s`` (what an arm run starts from): the shafts' torques on the links are
    gravity's (bound 1e-9 relative: the sum's rounding) and every joint is at rest
    (accelerations under 1e-6 rad/s^2 against gravity's ~1e2)."""
    scene = load_circuit_scene("arm_reach")
    plant = CircuitPlant(scene)
    try:
        m, d = plant.model, plant.data
        gravity = d.qfrc_bias.copy()  # at rest: gravity alone
        links = d.qpos - _retracted(plant.spec)
        for k, b in enumerate(plant.spec.branches):
            adr = b.member.act_adr
            load = gravity[k] / b.actuator.displacement_m3_per_rad
            level = d.act[adr + SPOOL_CAP_PRESSURE]
            d.act[adr + SPOOL_CAP_PRESSURE] = level + 0.5 * load
            d.act[adr + SPOOL_ROD_PRESSURE] = level - 0.5 * load
            d.act[adr + SPOOL_ROTOR_POSITION] = (
                links[k] + gravity[k] / b.rotor.shaft_stiffness_nm_rad
            )
        mujoco.mj_forward(m, d)
        forces = d.actuator_force[[b.member.actuator_id for b in plant.spec.branches]]
        assert np.abs(gravity).min() > 1.0
        assert np.allclose(forces, gravity, rtol=1e-9, atol=0.0)
        assert np.abs(d.qacc).max() < 1e-6
    finally:
        plant.close()


def test_the_compiled_folded_circuit_step_is_bit_identical_to_the_plain_one():
    """The step the callback runs on the folded arm, compiled and in plain Python, on the
    arrays of a running model: the same bits, the same as what MuJoCo got, and the same for
    what a run records."""
    scene = _arm_without_gravity()
    plant = CircuitPlant(scene)
    try:
        plant.set_currents([1e-3, -1e-3, 1e-3])
        plant.step(400)
        m, d = plant.model, plant.data
        spec = plant.spec
        mujoco.mj_forward(m, d)
        args = (
            np.array([b.member.act_adr for b in spec.branches], dtype=np.int64),
            np.array([b.member.ctrl_adr for b in spec.branches], dtype=np.int64),
            np.array([b.member.actuator_id for b in spec.branches], dtype=np.int64),
            spec.packed(),
            m.opt.timestep,
            plant.max_substep_s,
        )
        supply = spec.supply_member.act_adr
        plain, fast = np.zeros(m.na), np.zeros(m.na)
        arrays = (d.act, d.ctrl, d.actuator_length, d.actuator_velocity)
        assert step_circuit(d.act, plain, *arrays[1:], supply, *args)
        assert compiled_step_circuit()(d.act, fast, *arrays[1:], supply, *args)
        assert plain.tobytes() == fast.tobytes()
        assert plain.tobytes() == d.act_dot.tobytes()
        assert np.abs(plain[args[0] + SPOOL_ROTOR_RATE]).max() > 0.0  # the rotors move
        plain_row, fast_row = np.empty(readings_size(3)), np.empty(readings_size(3))
        circuit_readings(*arrays, supply, *args[:4], plain_row)
        compiled_circuit_readings()(*arrays, supply, *args[:4], fast_row)
        assert plain_row.tobytes() == fast_row.tobytes()
        links = d.actuator_length[args[2]] - _retracted(spec)
        assert np.array_equal(plain_row[0::7][:3], links)  # the link's angle, not the rotor's
    finally:
        plant.close()


def _edited(tmp_path, source, old: str, new: str):
    text = source.read_text()
    assert old in text
    path = tmp_path / source.name
    path.write_text(text.replace(old, new).replace('file="../', 'file="'))
    return path


WRIST_ACTUATOR = '<general name="wrist" class="vane" joint="wrist"/>'


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (
            WRIST_ACTUATOR,
            '<general name="wrist" class="vane" joint="wrist" actdim="4"/>',
            r"actuator 'wrist' declares a rotor .* but has actdim=4: a folded actuator carries "
            r"its rotor in actdim=6",
        ),
        (
            WRIST_ACTUATOR,
            '<general name="wrist" class="vane" joint="wrist" actdim="5"/>',
            r"actuator 'wrist' has actdim=5, the hydraulic model needs actdim=4 \(on the vane\) "
            r"or 6 \(folded",
        ),
        (
            '<numeric name="hydromj:wrist:rotor:shaft_damping_nm_s_rad" data="0.066"/>',
            "",
            r"must declare its rotor .* missing shaft_damping_nm_s_rad",
        ),
        (
            '<numeric name="hydromj:wrist:rotor:inertia_kg_m2" data="3.2e-4"/>',
            '<numeric name="hydromj:wrist:rotor:inertia_kg_m2" data="-3.2e-4"/>',
            r"actuator 'wrist': RotorParams.inertia_kg_m2",
        ),
        (
            '<numeric name="hydromj:wrist:rotor:shaft_damping_nm_s_rad" data="0.066"/>',
            '<numeric name="hydromj:wrist:rotor:shaft_damping_nm_s_rad" data="0.066"/>'
            '<numeric name="hydromj:wrist:rotor:shaft_length_m" data="0.05"/>',
            r"must declare its rotor .* unknown shaft_length_m",
        ),
    ],
)
def test_folded_vane_declarations_are_checked(tmp_path, old, new, match):
    with pytest.raises(SceneError, match=match):
        load_circuit_scene(_edited(tmp_path, ARM, old, new))


def test_a_cylinder_declaring_a_rotor_is_refused(tmp_path):
    path = _edited(
        tmp_path,
        LEVER,
        "</custom>",
        '<numeric name="hydromj:ram:rotor:inertia_kg_m2" data="1e-3"/></custom>',
    )
    with pytest.raises(SceneError, match=r"cylinder 'ram' declares a rotor.*only a vane folds"):
        load_circuit_scene(path)


def test_a_shaft_too_stiff_for_the_step_is_refused(tmp_path):
    """A shaft 100x stiffer on the wrist: ``sqrt(K_s / J) dt`` is past the folded elbow's
    bound at the arm's step, named with the step it needs."""
    path = _edited(
        tmp_path,
        ARM,
        '<numeric name="hydromj:wrist:rotor:shaft_stiffness_nm_rad" data="8.5e3"/>',
        '<numeric name="hydromj:wrist:rotor:shaft_stiffness_nm_rad" data="8.5e5"/>',
    )
    scene = load_circuit_scene(path)
    with pytest.raises(SceneError, match=r"vane 'wrist': its shaft .* needs a step below"):
        CircuitPlant(scene)


def test_pack_circuit_refuses_a_rotor_on_a_cylinder_and_a_short_rotor_list():
    from hydromj.presets import CYLINDER_PRESETS

    supply = SUPPLY_PRESETS["sarcos_3000psi"]
    valve = VALVE_PRESETS["servo_4lpm"]
    rotor = RotorParams(2e-3, 0.0, 2.5e4, 0.3)
    cylinder = next(iter(CYLINDER_PRESETS.values()))
    with pytest.raises(ValueError, match="only a vane folds"):
        pack_circuit(supply, [(valve, cylinder)], [rotor])
    with pytest.raises(ValueError, match="2 branches need 2 rotors"):
        pack_circuit(supply, [(valve, VaneParams()), (valve, VaneParams())], [rotor])


def test_a_folded_vanes_rotor_is_set_like_any_hydraulic_field():
    """``--set hydraulics.NAME.rotor.FIELD`` changes a folded vane's rotor (and survives the
    run description's JSON); on an actuator that folds none, or out of range, it is refused
    by name."""
    from hydromj.errors import ParameterError
    from hydromj.machine_spec import MachineSpec

    spec = MachineSpec("arm_free_space").with_changes(
        {"hydraulics.wrist.rotor.shaft_stiffness_nm_rad": "9e3"}
    )
    again = MachineSpec.from_json(spec.to_json())
    for each in (spec, again):
        wrist = each.circuit_scene().circuit.branches[2]
        assert wrist.rotor.shaft_stiffness_nm_rad == 9e3
        assert wrist.rotor.inertia_kg_m2 == 3.2e-4  # the rest as the scene declares
    with pytest.raises(ParameterError, match="'boom' is not a folded vane"):
        MachineSpec("boom_ground").with_changes(
            {"hydraulics.boom.rotor.inertia_kg_m2": "1e-3"}
        ).circuit_scene()
    with pytest.raises(ParameterError, match=r"RotorParams.inertia_kg_m2"):
        MachineSpec("arm_free_space").with_changes({"hydraulics.wrist.rotor.inertia_kg_m2": "-1"})
