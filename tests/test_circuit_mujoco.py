"""Circuits inside MuJoCo: cylinders on slide joints and between bodies, one supply, against
SciPy's BDF on the same equations, MuJoCo's own moment, and the contract's refusals."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from hydromj.bridge import blocks
from hydromj.bridge.circuit_blocks import C_PARAMS
from hydromj.errors import DivergenceError, SceneError
from hydromj.hydraulics.circuit import branch_force
from hydromj.hydraulics.circuit_layout import (
    B_CAP_AREA,
    SPOOL_CAP_PRESSURE,
    SPOOL_ROD_PRESSURE,
    param_base,
)
from hydromj.hydraulics.circuit_step import circuit_readings, readings_size, step_circuit
from hydromj.hydraulics.compiled import compiled_circuit_readings, compiled_step_circuit
from hydromj.resources import MODELS_DIR
from hydromj.sim.circuit_plant import CircuitPlant
from hydromj.sim.circuit_reference import RodLoad, simulate_circuit
from hydromj.sim.circuit_scene import load_circuit_scene

EXAMPLES = MODELS_DIR / "cylinder_examples"
SLIDE = EXAMPLES / "slide.xml"
LEVER = EXAMPLES / "lever.xml"


def _currents(t: float) -> list[float]:
    return [0.004 * math.sin(2 * math.pi * 2 * t) + 0.002]


def _run(plant: CircuitPlant, currents, duration_s: float, sample_s: float):
    """Step ``plant`` with ``currents(t)`` set every step; the extensions and branch states
    sampled every ``sample_s``."""
    per_sample = round(sample_s / plant.model.opt.timestep)
    xs, states, supply = [], [], []
    for _ in range(round(duration_s / sample_s)):
        for _ in range(per_sample):
            plant.set_currents(currents(plant.time_s))
            plant.step()
        xs.append(plant.extensions_m())
        states.append(plant.branch_states())
        supply.append(plant.supply_pressure_pa)
    return np.array(xs), np.array(states), np.array(supply)


@pytest.fixture(scope="module")
def slide_reference():
    scene = load_circuit_scene(SLIDE)
    branch = scene.circuit.branches[0]
    level = 0.5 * (
        scene.circuit.supply.supply_pressure_pa + scene.circuit.supply.return_pressure_pa
    )
    trace = simulate_circuit(
        scene.circuit.supply,
        [(branch.valve, branch.actuator)],
        [RodLoad(0.1, 200.0)],
        _currents,
        0.5,
        np.array([scene.circuit.supply.supply_pressure_pa, 0.0, 0.0, level, level]),
        samples=501,
        rtol=1e-10,
    )
    return scene, trace


def test_slide_cylinder_in_mujoco_converges_to_the_bdf_reference(slide_reference):
    """The sled pushed by a sine-modulated current for 0.5 s: MuJoCo's run against SciPy's
    BDF on the same equations (the rod a 200 kg mass), at 1, 0.5 and 0.25 ms. First order in
    the step (each rod moves at its step-start rate inside the block, MuJoCo's step of the
    mass is first order in the force it is handed): the errors halve with the step (ratios
    1.8-2.2; measured 2.01, 2.01) and stay under 1.5x what was measured (1.09e-4 m and
    0.51 MPa at 1 ms) at each step."""
    scene, trace = slide_reference
    measured = {1e-3: (1.09e-4, 5.1e5), 5e-4: (5.43e-5, 2.53e5), 2.5e-4: (2.71e-5, 1.28e5)}
    errors = []
    for dt, (x_bound, p_bound) in measured.items():
        plant = CircuitPlant(scene, timestep_s=dt)
        try:
            xs, states, _ = _run(plant, _currents, 0.5, 1e-3)
        finally:
            plant.close()
        ex = np.abs(xs[:, 0] - trace.extension_m[1:, 0]).max()
        ep = np.abs(states[:, 0, 2:] - trace.states[1:, 3:5]).max()
        assert ex < 1.5 * x_bound and ep < 1.5 * p_bound, (dt, ex, ep)
        errors.append(ex)
    assert np.ptp(trace.extension_m) > 0.05  # it moved
    for coarse, fine in itertools.pairwise(errors):
        assert 1.8 < coarse / fine < 2.2


def test_compiled_circuit_step_is_bit_identical_to_the_plain_one_on_mujocos_arrays():
    """The step the callback runs, compiled, and the same function in plain Python, on the
    arrays of a running model: the same bits (and the same for what a run records each
    tick); and MuJoCo's Euler update lands on them."""
    scene = load_circuit_scene(LEVER)
    plant = CircuitPlant(scene)
    try:
        plant.set_currents([0.004])
        plant.step(300)
        m, d = plant.model, plant.data
        spec = plant.spec
        mujoco.mj_forward(m, d)
        args = (
            np.array([spec.branches[0].member.act_adr], dtype=np.int64),
            np.array([spec.branches[0].member.ctrl_adr], dtype=np.int64),
            np.array([spec.branches[0].member.actuator_id], dtype=np.int64),
            spec.packed(),
            m.opt.timestep,
            plant.max_substep_s,
        )
        plain = np.zeros(m.na)
        fast = np.zeros(m.na)
        supply = spec.supply_member.act_adr
        assert step_circuit(
            d.act, plain, d.ctrl, d.actuator_length, d.actuator_velocity, supply, *args
        )
        assert compiled_step_circuit()(
            d.act, fast, d.ctrl, d.actuator_length, d.actuator_velocity, supply, *args
        )
        assert plain.tobytes() == fast.tobytes()
        assert plain.tobytes() == d.act_dot.tobytes()  # what the callback handed MuJoCo
        expected = d.act + m.opt.timestep * plain
        readings = (d.act, d.ctrl, d.actuator_length, d.actuator_velocity, supply, *args[:4])
        plain_row = np.empty(readings_size(1))
        fast_row = np.empty(readings_size(1))
        circuit_readings(*readings, plain_row)
        compiled_circuit_readings()(*readings, fast_row)
        assert plain_row.tobytes() == fast_row.tobytes()
        mujoco.mj_step(m, d)
        assert d.act.tobytes() == expected.tobytes()
    finally:
        plant.close()


@pytest.mark.parametrize("angle", [-0.3, -0.1, 0.0, 0.25, 0.55])
def test_cylinder_between_two_bodies_gives_the_torque_of_its_lever_arm(angle):
    """The lever held at an angle: the hinge's torque is the cylinder's force along the line
    between the sites times the geometric lever arm (the hinge's axis against the line's
    moment about it), and that force is the step-end pressures' (bound 1e-9 relative)."""
    scene = load_circuit_scene(LEVER)
    plant = CircuitPlant(scene)
    try:
        m, d = plant.model, plant.data
        d.qpos[0] = angle
        cap, rod = 15e6, 4e6
        adr = plant.spec.branches[0].member.act_adr
        d.act[adr + SPOOL_CAP_PRESSURE] = cap
        d.act[adr + SPOOL_ROD_PRESSURE] = rod
        mujoco.mj_forward(m, d)
        base = d.site("base").xpos.copy()
        eye = d.site("eye").xpos.copy()
        axis = d.xaxis[m.joint("hinge").id]
        line = (eye - base) / np.linalg.norm(eye - base)
        force = d.actuator_force[plant.spec.branches[0].member.actuator_id]
        torque = np.dot(np.cross(eye - d.xanchor[0], force * line), axis)
        assert d.qfrc_actuator[0] == pytest.approx(torque, rel=1e-9)
        dt = m.opt.timestep
        end_cap = cap + dt * d.act_dot[adr + SPOOL_CAP_PRESSURE]
        end_rod = rod + dt * d.act_dot[adr + SPOOL_ROD_PRESSURE]
        packed = plant.spec.packed()
        ext = np.linalg.norm(eye - base) - plant.spec.branches[0].actuator.retracted_length_m
        assert plant.extensions_m()[0] == pytest.approx(ext, rel=1e-12)
        expected = branch_force(end_cap, end_rod, ext, 0.0, packed, param_base(0))
        assert force == pytest.approx(expected, rel=1e-12)
        assert force > 0.9 * (cap * packed[param_base(0) + B_CAP_AREA] - 6e4)  # it pushes
    finally:
        plant.close()


TWO_SLEDS = """<mujoco model="two sleds">
  <compiler angle="radian"/>
  <option timestep="0.00025" gravity="0 0 0"/>
  <worldbody>
    <body name="a"><joint name="a" type="slide" axis="1 0 0"/><geom size=".1" mass="300"/></body>
    <body name="b" pos="0 1 0"><joint name="b" type="slide" axis="1 0 0"/>
      <geom size=".1" mass="150"/></body>
  </worldbody>
  <actuator>
    <general name="boom" joint="a" dyntype="user" gaintype="user" biastype="user" actdim="4"/>
    <general name="supply" joint="a" gear="0" dyntype="user" gaintype="user" biastype="user"
             actdim="1"/>
    <general name="stick" joint="b" dyntype="user" gaintype="user" biastype="user" actdim="4"/>
  </actuator>
  <custom>
    <text name="hydromj:supply" data="supply excavator_pump"/>
    <text name="hydromj:boom" data="cylinder boom_70_40 proportional_60lpm"/>
    <text name="hydromj:stick" data="cylinder stick_63_35 proportional_60lpm"/>
    <numeric name="hydromj:boom:cylinder:retracted_length_m" data="-0.1"/>
    <numeric name="hydromj:stick:cylinder:retracted_length_m" data="-0.1"/>
  </custom>
</mujoco>
"""


def _write(tmp_path: Path, text: str, name: str = "model.xml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _two_currents(t: float) -> list[float]:
    """Smooth (a step would land a step late or early with the float clock)."""
    return [0.003 * math.sin(2 * math.pi * 2.5 * t) + 0.001, 0.004 * math.sin(2 * math.pi * 3 * t)]


def test_two_cylinders_share_the_pumped_supply_as_the_reference_does(tmp_path):
    """Two sleds on one pump with its relief valve and accumulator (the supply actuator
    declared between the cylinders: the circuit's last actuator integrates it whatever the
    order): the supply's sag and the rods against SciPy's BDF (bounds 1.5x measured at
    0.25 ms: 5.9 kPa and 3.2e-5 m, first order: 23.7 kPa and 1.36e-4 m at 1 ms), the sag
    itself more than 20 bar (28.7 measured)."""
    scene = load_circuit_scene(_write(tmp_path, TWO_SLEDS))
    spec = scene.circuit
    assert spec.leader == 2 and spec.supply_member.actuator_id == 1
    s = spec.supply
    level = 0.5 * (s.supply_pressure_pa + s.return_pressure_pa)
    y0 = np.array([s.supply_pressure_pa, 0, 0, level, level, 0, 0, level, level])
    trace = simulate_circuit(
        s,
        [(b.valve, b.actuator) for b in spec.branches],
        [RodLoad(0.1, 300.0), RodLoad(0.1, 150.0)],
        _two_currents,
        0.4,
        y0,
        samples=401,
        rtol=1e-10,
    )
    plant = CircuitPlant(scene)
    try:
        xs, _, supply = _run(plant, _two_currents, 0.4, 1e-3)
    finally:
        plant.close()
    sag = s.supply_pressure_pa - trace.states[:, 0].min()
    assert sag > 2e6
    assert np.abs(supply - trace.states[1:, 0]).max() < 1.5 * 5.9e3
    assert np.abs(xs - trace.extension_m[1:]).max() < 1.5 * 3.2e-5


def test_rod_driven_home_rests_on_its_end_stop_in_mujoco():
    """Full command out: the sled runs to the end of the stroke and rests on the cushion,
    pressed in by the pressures' push over its stiffness (bound 1e-4 relative: the step's
    lag in the rest), both chambers positive."""
    scene = load_circuit_scene(SLIDE)
    plant = CircuitPlant(scene)
    try:
        valve = plant.spec.branches[0].valve
        cylinder = plant.spec.branches[0].actuator
        plant.set_currents([valve.rated_current_a])
        plant.step(round(3.0 / plant.model.opt.timestep))
        depth = plant.extensions_m()[0] - cylinder.stroke_m
        force = plant.forces_n()[0]
        push = force + cylinder.end_stop_stiffness_n_m * depth
        assert abs(plant.data.qvel[0]) < 1e-6
        assert force == pytest.approx(0.0, abs=1e-4 * push)
        assert 0.0 < depth < 0.01
        assert np.all(plant.branch_states()[0, 2:] > 0.0)
    finally:
        plant.close()


# --- what fails, fails loudly -------------------------------------------------------------


def test_an_unserved_circuit_answers_nan():
    """The scene's own compiled model is never served: stepped directly, NaN, not a silent
    zero force."""
    scene = load_circuit_scene(SLIDE)
    d = mujoco.MjData(scene.model)
    mujoco.mj_step(scene.model, d)
    assert np.isnan(d.act).any() or np.isnan(d.qacc).any()


def test_a_tampered_member_block_answers_nan_and_the_plant_says_so():
    scene = load_circuit_scene(SLIDE)
    plant = CircuitPlant(scene)
    try:
        block = blocks.parameter_block(plant.model, plant.spec.branches[0].member.actuator_id)
        block[C_PARAMS] *= 1.0 + 1e-12  # a parameter edited without its checksum? still ours
        plant.step()  # parameters are not checksummed: the step still runs
        block[1] += 1.0  # the checksum broken
        with pytest.raises(DivergenceError, match="not finite"):
            plant.step()
    finally:
        plant.close()


def test_a_step_too_long_for_the_oil_column_is_refused():
    scene = load_circuit_scene(SLIDE)
    with pytest.raises(SceneError, match=r"cylinder 'ram': its oil column .* needs a step below"):
        CircuitPlant(scene, timestep_s=2e-3)


def _slide(
    actuator: str = 'joint="sled"',
    supply: str = '<text name="hydromj:supply" data="supply ideal_210bar"/>',
    ram: str = "cylinder boom_70_40 proportional_60lpm",
    extra: str = '<numeric name="hydromj:ram:cylinder:retracted_length_m" data="-0.1"/>',
    ram_attrs: str = 'actdim="4"',
    joint: str = 'type="slide"',
    option: str = "",
) -> str:
    text = SLIDE.read_text()
    text = text.replace('<joint name="sled" type="slide"', f'<joint name="sled" {joint}')
    text = text.replace(
        '<general name="ram" joint="sled"\n             dyntype="user" gaintype="user" '
        'biastype="user" actdim="4"/>',
        f'<general name="ram" {actuator} dyntype="user" gaintype="user" biastype="user" '
        f"{ram_attrs}/>",
    )
    text = text.replace('<text name="hydromj:supply" data="supply ideal_210bar"/>', supply)
    text = text.replace("cylinder boom_70_40 proportional_60lpm", ram)
    text = text.replace(
        '<numeric name="hydromj:ram:cylinder:retracted_length_m" data="-0.1"/>', extra
    )
    return text.replace('<option timestep="0.00025"', f'<option timestep="0.00025" {option}')


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"supply": ""}, "actuator 'supply' .dyntype user. names no hydraulic kind"),
        (
            {"supply": '<text name="hydromj:supply" data="cylinder boom_70_40 servo_40lpm"/>'},
            r'\(cylinder\) needs actdim="4", has 1',
        ),
        ({"ram": "cylinder arm_70 proportional_60lpm"}, "unknown cylinder preset 'arm_70'"),
        ({"ram": "cylinder boom_70_40 valve_9"}, "unknown valve preset 'valve_9'"),
        ({"ram": "piston boom_70_40"}, "expected .supply PRESET., .cylinder"),
        ({"ram_attrs": 'actdim="9"'}, r'\(cylinder\) needs actdim="4", has 9'),
        ({"joint": 'type="hinge"'}, "drives a joint that is not a slide"),
        ({"ram_attrs": 'actdim="4" gear="0"'}, "has gear 0"),
        (
            {"extra": '<numeric name="hydromj:ram:cylinder:stroke_m" data="-1"/>'},
            r"actuator 'ram': CylinderParams.stroke_m = -1.0 is outside",
        ),
        (
            {"extra": '<numeric name="hydromj:ram:valve:spool_mass" data="1"/>'},
            "unknown parameter 'spool_mass' for SpoolValveParams",
        ),
        (
            {"extra": '<numeric name="hydromj:ram:cylinder:retracted_length_m" data="0.2"/>'},
            r"starts at extension -0.2 m, outside its travel",
        ),
        ({"ram_attrs": 'actdim="4" actearly="true"'}, "actearly"),
        (
            {"ram_attrs": 'actdim="4" ctrllimited="true" ctrlrange="-0.001 0.001"'},
            "narrower than the valve's rated current",
        ),
        ({"option": 'integrator="RK4"'}, 'under "RK4"'),
        (  # dropped in silence, where a misspelled field is refused
            {"extra": '<numeric name="hydromj:waypoints:Ram" data="0 0 1 0.1"/>'},
            'name="hydromj:waypoints:Ram"> names nothing hydromj reads here',
        ),
        (
            {"extra": '<numeric name="hydromj:ram:cylnder:bore_m" data="0.1"/>'},
            'name="hydromj:ram:cylnder:bore_m"> names nothing hydromj reads here',
        ),
        (  # the first was kept, the second dropped
            {"extra": '<numeric name="hydromj:ram:cylinder:bore_m" data="0.1 0.2"/>'},
            'name="hydromj:ram:cylinder:bore_m"> holds 2 values where one number is meant',
        ),
        ({"option": 'actuatorgroupdisable="0"'}, "actuatorgroupdisable covers its group 0"),
        (
            {"joint": 'type="slide" limited="true" range="-0.2 0.6"'},
            "a chamber's volume would not stay positive",
        ),
    ],
)
def test_the_circuit_contract_refuses_by_name(tmp_path, changes, match):
    with pytest.raises(SceneError, match=match):
        load_circuit_scene(_write(tmp_path, _slide(**changes)))


def test_a_supply_in_a_disabled_actuator_group_is_refused(tmp_path):
    """A pumped supply whose actuator sat in a disabled group froze at its start and acted
    as an ideal one ("210.0 to 210.0 bar" instead of 37.4 to 226.3) with exit 0."""
    text = _slide(option='actuatorgroupdisable="3"').replace(
        '<general name="supply" joint="sled" gear="0"',
        '<general name="supply" joint="sled" gear="0" group="3"',
    )
    with pytest.raises(
        SceneError, match="actuator 'supply': actuatorgroupdisable covers its group 3"
    ):
        load_circuit_scene(_write(tmp_path, text))


def test_a_supply_override_of_its_flag_must_be_0_or_1(tmp_path):
    supply = (
        '<text name="hydromj:supply" data="supply ideal_210bar"/>'
        '<numeric name="hydromj:supply:ideal" data="0.5"/>'
    )
    with pytest.raises(SceneError, match=r"SupplyParams.ideal must be 0 or 1"):
        load_circuit_scene(_write(tmp_path, _slide(supply=supply)))
    pumped = supply.replace('data="0.5"', 'data="0"')
    scene = load_circuit_scene(_write(tmp_path, _slide(supply=pumped), "pumped.xml"))
    assert scene.circuit.supply.ideal is False


def test_the_example_models_declare_what_their_cards_say():
    """Each example's circuit as its README describes it: the kinds, the supply, the presets'
    numbers packed where the callbacks read them."""
    from hydromj.hydraulics.circuit_layout import (
        B_CAP_AREA,
        N_BRANCH_PARAMS,
        N_SUPPLY_PARAMS,
        S_IDEAL,
    )

    expected = {
        SLIDE: (["cylinder"], True),
        LEVER: (["cylinder"], False),
        EXAMPLES / "two_vanes.xml": (["vane", "vane"], False),
        EXAMPLES / "jet_pipe_wrist.xml": (["cylinder", "cylinder", "vane"], False),
    }
    for path, (kinds, ideal) in expected.items():
        spec = load_circuit_scene(path).circuit
        assert [b.actuator.kind for b in spec.branches] == kinds
        packed = spec.packed()
        assert len(packed) == N_SUPPLY_PARAMS + len(kinds) * N_BRANCH_PARAMS
        assert bool(packed[S_IDEAL] == 1.0) is ideal
        for k, b in enumerate(spec.branches):
            area = b.actuator.branch_values()["cap_area"]
            assert packed[param_base(k) + B_CAP_AREA] == area


@pytest.mark.parametrize(
    ("page", "heading"),
    [("docs/guide/circuits.md", "## Cylinders on your own model"), ("README.md", "own model")],
)
def test_the_pages_show_the_example_file_as_it_is(page, heading):
    """The guide's section on cylinders and the README quote
    models/cylinder_examples/slide.xml: each of their quoted lines is in the file (the file a
    test runs)."""
    text = (Path(__file__).resolve().parents[1] / page).read_text(encoding="utf-8")
    section = text[text.index(heading) :]
    snippet = section[section.index("```xml") + len("```xml") : section.index("```\n\n")]
    model = SLIDE.read_text()
    lines = [line for line in snippet.strip("\n").splitlines() if line.strip()]
    assert len(lines) > 8
    for line in lines:
        assert line in model, line


def test_an_activation_reset_to_zeros_is_named_not_run_on():
    """``mj_resetData`` by hand zeroes the activation: the ideal supply still feeds the valves
    its setting, and the zero chamber pressures stop the run with a hint, not a silent
    vacuum."""
    scene = load_circuit_scene(SLIDE)
    plant = CircuitPlant(scene)
    try:
        mujoco.mj_resetData(plant.model, plant.data)
        assert plant.supply_pressure_pa == scene.circuit.supply.supply_pressure_pa
        with pytest.raises(DivergenceError, match=r"is exactly 0 Pa: .*mj_resetData.*reset\(\)"):
            plant.step()
        plant.reset()
        plant.step(10)
    finally:
        plant.close()


def test_a_pressure_past_a_parts_proof_pressure_stops_the_run_naming_the_part():
    """``supply.pump_flow_m3_s = 1`` (inside its range) drove the supply to 15 193 bar and
    the boom's cylinder to 19 103 bar and 4.8 MN with exit 0. Each part has a proof
    pressure now (1.5 x its rating: an estimate, stated in its parameter's source); past
    the lowest one a pressure loads, the run stops and names that part. At 0.01 m^3/s the
    supply passes the pump's 345 bar at the end of the 38th tick: both tick loops keep the
    38 rows (each a tick's start, t = 0 to 0.037 s) and say the same."""
    from hydromj.machine_spec import MachineSpec

    found = []
    for fast in ("true", "false"):
        spec = MachineSpec("boom_ground").with_changes(
            {"supply.pump_flow_m3_s": "0.01", "run.fast_path": fast}
        )
        with pytest.raises(DivergenceError) as info:
            spec.build().run()
        found.append((str(info.value), len(info.value.result)))
    assert found[0] == found[1]
    message, kept = found[0]
    assert kept == 38 and "simulation diverged at t = 0.038 s" in message
    assert "passes the 345.0 bar proof pressure of the supply 'supply'" in message


def test_a_divergence_after_mujocos_reset_is_timed_by_the_run_not_the_reset():
    """MuJoCo answers a bad acceleration by resetting the data, its time too: the message
    said "diverged at t = 0.002 s" for a run that had reached 0.288 s."""
    plant = CircuitPlant(load_circuit_scene(SLIDE))
    try:
        plant.step(100)
        reached = plant.time_s
        plant.data.qfrc_applied[:] = 1e30  # an acceleration past MuJoCo's limit
        with pytest.raises(
            DivergenceError, match=f"at t = {reached + plant.model.opt.timestep:.6g} s"
        ):
            plant.step()
        assert plant.data.time < reached  # MuJoCo did reset it
    finally:
        plant.close()


def test_each_pressure_is_held_to_the_lowest_proof_pressure_it_loads():
    from hydromj.sim.circuit_plant import proof_pressures

    scene = load_circuit_scene("boom_ground")
    proofs = proof_pressures(scene.circuit)
    spec = scene.circuit
    lowest = min(
        [spec.supply.proof_pressure_pa] + [b.valve.proof_pressure_pa for b in spec.branches]
    )
    assert proofs[0][0] == lowest and "supply.proof_pressure_pa" in proofs[0][1]
    for k, b in enumerate(spec.branches):
        lowest = min(b.valve.proof_pressure_pa, b.actuator.proof_pressure_pa)
        assert proofs[1 + 2 * k][0] == proofs[2 + 2 * k][0] == lowest
    assert len(proofs) == 1 + 2 * len(spec.branches)
