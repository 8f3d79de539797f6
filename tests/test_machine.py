"""The boom: three cylinders between bodies on one pump, in MuJoCo against a continuous-time
BDF reference, its position servos, its scenes, its run from the CLI and its recording."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from hydromj.cli import main
from hydromj.control.waypoints import minimum_jerk
from hydromj.errors import ParameterError, SceneError
from hydromj.logging.readback import read_rrd
from hydromj.machine_spec import MachineSpec
from hydromj.resources import MODELS_DIR
from hydromj.sim import builtin_scenes
from hydromj.sim.circuit_plant import CircuitPlant, sample_open_loop
from hydromj.sim.circuit_reference import simulate_machine
from hydromj.sim.circuit_scene import load_circuit_scene
from hydromj.sim.machine_run import MachineRun

PRESSURES = [0, 3, 4, 7, 8, 11, 12]
"""The circuit's pressure states: the supply, then each branch's cap and rod sides."""


def _valves(t: float) -> list[float]:
    """Smooth open-loop currents for the three valves [A] (a fifth of the rated 10 mA)."""
    return [
        0.002 * math.sin(2 * math.pi * t),
        -0.002 * math.sin(2 * math.pi * 1.5 * t),
        0.002 * math.sin(2 * math.pi * 2 * t),
    ]


def test_the_boom_in_mujoco_converges_to_the_bdf_reference():
    """The boom driven open loop for 1 s (no contact): MuJoCo stepping the callbacks against
    SciPy's BDF on MuJoCo's own rigid-body functions and the circuit's right-hand side in
    continuous time. First order in the step (the rods move at their step-start rates in the
    block, MuJoCo's step of the links is first order in the forces it is handed): the joint
    angles' and the pressures' errors halve with the step (ratios 1.8-2.2; measured 2.03,
    2.02) and stay under 1.5x what was measured at each step (0.85 mrad and 1.69 bar at
    1 ms, 0.21 mrad and 0.45 bar at 0.25 ms)."""
    scene = load_circuit_scene("boom_free_space")
    reference = simulate_machine(scene.model, scene.circuit, _valves, 1.0, samples=201)
    assert np.ptp(reference.qpos, axis=0).min() > 0.05  # every joint moved
    measured = {1e-3: (8.46e-4, 1.69e5), 5e-4: (4.17e-4, 0.87e5), 2.5e-4: (2.07e-4, 0.45e5)}
    errors = []
    for dt, (angle_bound, pressure_bound) in measured.items():
        run = sample_open_loop(scene, _valves, dt, 1.0, 200)
        angle_error = np.abs(run.qpos - reference.qpos[1:]).max()
        pressure_error = np.abs(run.states - reference.states[1:])[:, PRESSURES].max()
        assert angle_error < 1.5 * angle_bound, (dt, angle_error)
        assert pressure_error < 1.5 * pressure_bound, (dt, pressure_error)
        errors.append(angle_error)
    for coarse, fine in itertools.pairwise(errors):
        assert 1.8 < coarse / fine < 2.2


def test_minimum_jerk_joins_the_waypoints_smoothly():
    points = np.array([[0.0, 0.1], [1.0, 0.3], [2.0, 0.2]])
    assert minimum_jerk(points, -1.0) == (0.1, 0.0)
    assert minimum_jerk(points, 0.5) == pytest.approx((0.2, 0.2 * 1.875))
    assert minimum_jerk(points, 1.0) == pytest.approx((0.3, 0.0))
    assert minimum_jerk(points, 5.0) == (0.2, 0.0)


@pytest.fixture(scope="module")
def free_space_run():
    run = MachineRun(load_circuit_scene("boom_free_space"), duration_s=3.0)
    return run, run.run()


def test_boom_servos_reach_their_waypoints_on_one_pump(free_space_run):
    """The lift, reach and curl: every cylinder within 1 mm of its last waypoint by the end
    (a position loop on a velocity source settles without a steady error), none beyond its
    stroke, the pump's relief holding the supply below cracking plus override."""
    run, result = free_space_run
    assert result.completed and len(result) == 3000
    for name in run.cylinders:
        final = run.waypoints[name][-1, 1]
        assert abs(result[f"position/{name}/actual_m"][-1] - final) < 1e-3, name
        assert np.all(np.isfinite(result[f"pressure/{name}/cap_pa"]))
    supply = run.plant.spec.supply
    cap = supply.relief_cracking_pressure_pa + supply.relief_override_pa
    assert result["supply/pressure_pa"].max() < cap
    assert result["supply/relief_flow_m3_s"].max() > 0.0  # the fixed pump spills when idle


def test_boom_energy_terms_close_and_the_pump_pays_for_the_relief(free_space_run):
    """The energies the run integrates, term by term (the circuit's identity on each tick,
    to rounding), and what a fixed pump on an idle boom does: most of its energy is heat in
    the relief valve and the valves, little is work on the rods."""
    _, result = free_space_run
    terms = ("relief", "pump_leak", "valves", "pistons", "work", "stored")
    pump = result["energy/pump_j"][-1]
    assert sum(result[f"energy/{t}_j"][-1] for t in terms) == pytest.approx(pump, rel=1e-9)
    assert result["energy/relief_j"][-1] > 0.3 * pump
    assert abs(result["energy/work_j"][-1]) < 0.1 * pump


def test_boom_presses_its_tool_onto_the_ground():
    """The boom commanded 80 mm past the contact: the tool stops on the slab and the boom
    cylinder pulls it down with the supply's pressure on its rod side (a retracting
    cylinder at stall, near the relief's setting), the contact carrying the push."""
    run = MachineRun(load_circuit_scene("boom_ground"), duration_s=2.5)
    result = run.run()
    data = run.plant.data
    assert data.ncon > 0
    boom = "boom"
    stall = result[f"position/{boom}/actual_m"][-1] - result[f"position/{boom}/reference_m"][-1]
    assert stall > 0.03  # held off its reference by the ground
    rod = result[f"pressure/{boom}/rod_pa"][-1]
    assert rod > 0.9 * run.plant.spec.supply.relief_cracking_pressure_pa
    assert result[f"force/{boom}/rod_n"][-1] < -40e3


def test_the_boom_scenes_are_listed_and_each_runs(tmp_path):
    names = {s.name for s in builtin_scenes("circuit")}
    assert {"boom_free_space", "boom_ground"} <= names
    for name in names:
        result = MachineRun(load_circuit_scene(name), duration_s=0.2).run()
        assert result.completed and all(np.all(np.isfinite(v)) for v in result.traces.values())


def test_hydromj_run_on_a_boom_scene_writes_every_pressure_flow_and_the_supply(tmp_path, capsys):
    out = tmp_path / "boom.rrd"
    code = main(["run", "boom_free_space", "--duration", "0.3", "--out", str(out)])
    assert code == 0
    text = capsys.readouterr().out
    assert "hydraulic circuit" in text and "supply" in text
    recording = read_rrd(out)
    for c in ("boom", "stick", "tool"):
        for entity in (
            f"/position/{c}/actual_m",
            f"/pressure/{c}/cap_pa",
            f"/pressure/{c}/rod_pa",
            f"/valve/{c}/current_a",
            f"/flow/{c}/cap_in_m3_s",
            f"/force/{c}/rod_n",
        ):
            assert len(recording[entity]["time_s"]) == 300, entity
        assert f"/world/{c}" in recording
    for entity in ("/supply/pressure_pa", "/supply/pump_flow_m3_s", "/energy/pump_j"):
        assert len(recording[entity]["time_s"]) == 300


@pytest.mark.parametrize(
    ("sets", "match"),
    [
        (["--set", "foo=1"], "--set foo: unknown"),
        (["--set", "hydraulics.arm.valve.lap_fraction=0.1"], "hydraulics.arm: no such actuator"),
        (
            ["--set", "hydraulics.boom.valve.lap_fraction=0.9"],
            r"SpoolValveParams.lap_fraction = 0.9 is outside the allowed range \[-0.2, 0.5\]",
        ),
        (["--set", "servo.position_gain_a_per_m=-1"], "position_gain_a_per_m = -1.0 is outside"),
        (["--set", "waypoints.boom=1 0.2 0.5 0.3"], "times must start at 0 or later and rise"),
        (["--set", "waypoints.arm=0 0.2"], "waypoints for arm: no such actuator"),
        (
            ["--set", "waypoints.boom=0 0.25 1 0.6"],
            r"waypoints of 'boom': 0.6 m is outside its travel \[0, 0.5\] m",
        ),
        (["--set", "supply.ideal=maybe"], "expected true or false"),
        (["--set", "run.control_rate_hz=3000"], "whole number of MuJoCo steps"),
        (
            ["--set", "run.control_rate_hz=0.5"],
            r"control_rate_hz = 0.5 is outside .* \[1, 1e\+06\]",
        ),
        (
            ["--set", "run.duration_s=0.0025"],
            "not a whole number .at least one. of controller ticks",
        ),
        (["--set", "run.timestep_s=0.01"], "needs a step below"),
        (["--controller", "pd"], "is a hydraulic circuit"),
    ],
)
def test_bad_circuit_runs_are_one_clear_line(tmp_path, capsys, sets, match):
    import re

    code = main(
        ["run", "boom_ground", "--duration", "0.1", "--out", str(tmp_path / "x.rrd"), *sets]
    )
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and err.startswith("hydromj: error:")
    assert re.search(match, err), err


def test_machine_spec_changes_land_where_they_say():
    spec = MachineSpec("boom_ground").with_changes(
        {
            "supply.ideal": "true",
            "supply.supply_pressure_pa": "1.5e7",
            "hydraulics.tool.valve.lap_fraction": "0.05",
            "hydraulics.boom.cylinder.coulomb_friction_n": "800",
        }
    )
    circuit = spec.circuit_scene().circuit
    assert circuit.supply.ideal is True and circuit.supply.supply_pressure_pa == 1.5e7
    branches = {b.member.name: b for b in circuit.branches}
    assert branches["tool"].valve.lap_fraction == 0.05
    assert branches["boom"].actuator.coulomb_friction_n == 800.0
    assert branches["stick"].valve.lap_fraction == 0.0


def test_a_change_that_breaks_the_travel_is_refused():
    spec = MachineSpec("boom_ground").with_changes({"hydraulics.boom.cylinder.stroke_m": "0.1"})
    with pytest.raises(SceneError, match="outside its travel"):
        spec.circuit_scene()


class _Interrupting:
    """A sink that interrupts the run at its second chunk, as Ctrl-C would."""

    def __init__(self) -> None:
        self.chunks = 0

    def open(self, names, metadata) -> None:
        pass

    def write(self, chunk) -> None:
        self.chunks += 1
        if self.chunks == 2:
            raise KeyboardInterrupt

    def close(self, result) -> None:
        self.result = result


def test_an_interrupted_circuit_run_keeps_its_recording(tmp_path):
    from hydromj.logging import RerunSink
    from hydromj.logging.blueprint import CIRCUIT_PLOTS

    run = MachineRun(load_circuit_scene("boom_free_space"), duration_s=1.0)
    out = tmp_path / "cut.rrd"
    sinks = [RerunSink(out, model=run.plant.model, plots=CIRCUIT_PLOTS), _Interrupting()]
    with pytest.raises(KeyboardInterrupt) as caught:
        run.run(sinks)
    result = caught.value.result
    assert not result.completed and len(result) >= 100
    assert len(read_rrd(out)["/supply/pressure_pa"]["time_s"]) >= 100


def test_a_bad_duration_is_refused():
    with pytest.raises(ParameterError, match=r"run\.duration_s"):
        MachineRun(load_circuit_scene("boom_ground"), duration_s=float("nan"))


# --- rotary vanes on any hinge, several on one supply ---------------------------------------

TWO_VANES = MODELS_DIR / "cylinder_examples" / "two_vanes.xml"


def _vane_currents(t: float) -> list[float]:
    """2 % of the rated current: the arm swings about a radian, clear of the vanes' stops."""
    return [2e-4 * math.sin(2 * math.pi * t), -2e-4 * math.sin(2 * math.pi * 1.5 * t)]


def test_two_vanes_on_one_supply_converge_to_the_bdf_reference():
    """The SARCOS vane on two hinges of an arm, one pressure-compensated pump, open loop for
    1 s against SciPy's BDF on MuJoCo's rigid-body functions: first order in the step
    (ratios 1.8-2.2; measured 2.01) under 1.5x what was measured (1.23 mrad and 0.17 bar at
    0.5 ms, 0.61 mrad and 0.086 bar at 0.25 ms)."""
    scene = load_circuit_scene(TWO_VANES)
    assert [b.actuator.kind for b in scene.circuit.branches] == ["vane", "vane"]
    reference = simulate_machine(scene.model, scene.circuit, _vane_currents, 1.0, samples=201)
    assert np.ptp(reference.qpos, axis=0).min() > 0.5
    pressures = [0, 3, 4, 7, 8]
    errors = []
    for dt, (angle_bound, pressure_bound) in {
        5e-4: (1.23e-3, 1.7e4),
        2.5e-4: (6.1e-4, 8.6e3),
    }.items():
        run = sample_open_loop(scene, _vane_currents, dt, 1.0, 200)
        angle_error = np.abs(run.qpos - reference.qpos[1:]).max()
        pressure_error = np.abs(run.states - reference.states[1:])[:, pressures].max()
        assert angle_error < 1.5 * angle_bound and pressure_error < 1.5 * pressure_bound
        errors.append(angle_error)
    assert 1.8 < errors[0] / errors[1] < 2.2


def test_a_vane_turns_its_hinge_by_its_displacement_times_the_load_pressure():
    """Held at an angle with set pressures: the hinge's torque is ``D_v (P1 - P2)`` at the
    step's end pressures (bound 1e-12 relative), with chambers of ``V_0 ± D_v θ``."""
    import mujoco

    from hydromj.hydraulics.circuit_layout import SPOOL_CAP_PRESSURE, SPOOL_ROD_PRESSURE

    scene = load_circuit_scene(TWO_VANES)
    plant = CircuitPlant(scene)
    try:
        m, d = plant.model, plant.data
        elbow = plant.spec.branches[1]
        vane = elbow.actuator
        joint = m.joint("elbow_joint")
        d.qpos[joint.qposadr[0]] = 0.3
        adr = elbow.member.act_adr
        d.act[adr + SPOOL_CAP_PRESSURE], d.act[adr + SPOOL_ROD_PRESSURE] = 12e6, 5e6
        mujoco.mj_forward(m, d)
        dt = m.opt.timestep
        load = (12e6 + dt * d.act_dot[adr + SPOOL_CAP_PRESSURE]) - (
            5e6 + dt * d.act_dot[adr + SPOOL_ROD_PRESSURE]
        )
        torque = d.actuator_force[elbow.member.actuator_id]
        assert torque == pytest.approx(vane.displacement_m3_per_rad * load, rel=1e-12)
        assert d.qfrc_actuator[joint.dofadr[0]] == pytest.approx(torque, rel=1e-12)
        angle = plant.extensions_m()[1]  # along the travel, from one end
        values = vane.branch_values()
        cap = values["cap_dead"] + values["cap_area"] * angle
        assert cap == pytest.approx(vane.chamber_volume_m3 + vane.displacement_m3_per_rad * 0.3)
    finally:
        plant.close()


def test_two_vanes_follow_their_waypoints():
    """The servo on angles: both vanes end within 0.015 rad of their last waypoints (the
    load pressure a proportional loop needs against gravity leaves 0.01 rad; measured 0.010
    and 0.004)."""
    run = MachineRun(load_circuit_scene(TWO_VANES), duration_s=3.0)
    result = run.run()
    for name in run.cylinders:
        final = run.waypoints[name][-1, 1]
        assert abs(result[f"position/{name}/actual_rad"][-1] - final) < 0.015, name
    assert "force/elbow/shaft_nm" in result.traces


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (
            'class="vane" joint="elbow_joint"/>',
            'class="vane" joint="elbow_joint" gear="2"/>',
            "vane 'elbow' must have gear 1",
        ),
        (
            '"hydromj:shoulder:vane:chamber_volume_m3" data="2e-5"',
            '"hydromj:shoulder:vane:chamber_volume_m3" data="1e-5"',
            "chamber_volume_m3 must exceed what half the travel sweeps",
        ),
        (
            '"hydromj:elbow" data="vane sarcos_vane servo_40lpm"',
            '"hydromj:elbow" data="vane sarcos_elbow servo_40lpm"',
            "unknown vane preset 'sarcos_elbow'; known: sarcos_vane",
        ),
        (
            'range="-1.3 1.3" limited="true"/>\n        <geom type="capsule" fromto="0 0 0 0.35',
            'range="-2.5 2.5" limited="true"/>\n        <geom type="capsule" fromto="0 0 0 0.35',
            "vane 'elbow': its joint's range reaches angles",
        ),
    ],
)
def test_vane_declarations_are_checked(tmp_path, old, new, match):
    text = TWO_VANES.read_text()
    old, new = old.replace("\\n", "\n"), new.replace("\\n", "\n")
    assert old in text
    path = tmp_path / "two_vanes.xml"
    path.write_text(text.replace(old, new))
    with pytest.raises(SceneError, match=match):
        load_circuit_scene(path)


@pytest.mark.parametrize("scene", ["boom_free_space", "boom_ground", "two_vanes", "arm_free_space"])
def test_the_compiled_circuit_loop_writes_the_python_loops_rows_bit_for_bit(scene):
    """The same run through the compiled tick loop and through the Python one: every trace
    the same bits (the same functions, called in the same order)."""
    name = TWO_VANES if scene == "two_vanes" else scene
    loaded = load_circuit_scene(name)
    fast = MachineRun(loaded, duration_s=1.0).run()
    plain = MachineRun(loaded, duration_s=1.0, fast_path=False).run()
    assert fast.traces.keys() == plain.traces.keys()
    for trace, values in fast.traces.items():
        assert values.tobytes() == plain[trace].tobytes(), trace


def test_a_bad_control_is_refused_and_a_mujoco_warning_is_named_not_silent():
    """A non-finite current is refused by name; one written past the plant into MuJoCo's
    controls makes MuJoCo warn and reset its state, and the plant stops there, naming the
    warning, instead of running on from the reset."""
    from hydromj.errors import DivergenceError

    plant = CircuitPlant(load_circuit_scene("boom_ground"))
    try:
        with pytest.raises(ParameterError, match="valve current of 'boom' is nan"):
            plant.set_currents([math.nan, 0.0, 0.0])
        plant.data.ctrl[plant.spec.branches[0].member.ctrl_adr] = math.nan
        with pytest.raises(DivergenceError, match="MuJoCo warning mjWARN_BAD"):
            plant.step()
    finally:
        plant.close()


def test_hydromj_run_plain_on_a_circuit_scene(tmp_path, capsys):
    out = tmp_path / "plain.rrd"
    assert main(["run", "boom_ground", "--plain", "--duration", "0.2", "--out", str(out)]) == 0
    assert "Python loop" in capsys.readouterr().out


def test_hydromj_spec_prints_a_circuit_run_and_design_judges_its_servos(capsys):
    import json

    assert main(["spec", "boom_ground", "--set", "supply.ideal=true", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["kind"] == "circuit" and data["supply"] == {"ideal": True}
    assert (
        MachineSpec.from_dict(data).key()
        == MachineSpec("boom_ground").with_changes({"supply.ideal": "true"}).key()
    )
    assert main(["design", "boom_ground"]) == 0  # it refused a circuit; its servos are smooth
    out = capsys.readouterr().out
    assert "held       at 3 s: boom -61168 N" in out and "full loop  smooth" in out
    assert main(["design", "boom_ground", "--stiffness", "4900"]) == 2  # the elbow's flags
    assert "the elbow's design flags" in capsys.readouterr().err
    # a held state the servos leave (the plant limit-cycles about it): a verdict, exit 1
    assert main(["design", "boom_free_space", "--set", "servo.position_gain_a_per_m=2"]) == 1
    assert "full loop  unstable: spectral radius 1.02" in capsys.readouterr().out
    assert main(["design", "boom_ground", "--set", "waypoints.boom=0 0.25 3 0.17"]) == 2
    assert "waypoints of 'boom' move until 3 s, the run's end" in capsys.readouterr().err


# --- the SARCOS-like arm (issue 21's model) ------------------------------------------------

ARM = MODELS_DIR / "sarcos_arm" / "arm.xml"


def test_the_arms_vanes_are_sized_for_its_worst_gravity_torque():
    """Each vane's stall torque at the supply, ``D_v (P_S - P_R)``, against the largest
    gravity torque MuJoCo computes on its joint over the vanes' travel (a 13^3 grid of poses,
    at rest): at least 3x (the elbow card's rule, about a third of the supply at the design
    point), the shoulder's the largest, the wrist's the smallest. Measured 36.4, 11.4 and
    1.10 N·m, as the model card says."""
    import itertools

    import mujoco

    scene = load_circuit_scene(ARM)
    m = scene.model
    d = mujoco.MjData(m)
    worst = np.zeros(m.nv)
    angles = np.linspace(-1.2, 1.2, 13)
    for pose in itertools.product(angles, angles, angles):
        d.qpos[:] = pose
        mujoco.mj_forward(m, d)
        worst = np.maximum(worst, np.abs(d.qfrc_bias))
    supply = scene.circuit.supply
    span = supply.supply_pressure_pa - supply.return_pressure_pa
    stall = {
        b.member.name: b.actuator.displacement_m3_per_rad * span for b in scene.circuit.branches
    }
    for name, card in (("shoulder", 36.4), ("elbow", 11.4), ("wrist", 1.10)):
        gravity = worst[m.joint(name).dofadr[0]]
        assert gravity == pytest.approx(card, rel=0.01), name
        assert stall[name] > 3.0 * gravity, name
    assert stall["shoulder"] > stall["elbow"] > stall["wrist"]


def test_the_arms_wrist_sensor_reads_the_tools_weight_at_rest():
    """Held still by the servos on the shared supply: the force/torque sensor between wrist and
    tool reads the tool's weight (1 kg, MuJoCo's g) within 1e-3, the arm quiet (with the seal
    friction's step check: at a 3.2 ratio the wrist chattered and the sensor read 57 % high)."""
    import mujoco

    run = MachineRun(load_circuit_scene(ARM), duration_s=3.0)
    run.run()
    m, d = run.plant.model, run.plant.data
    force = d.sensordata[:3]
    weight = m.body("tool").mass[0] * abs(m.opt.gravity[2])
    assert np.linalg.norm(force) == pytest.approx(weight, rel=1e-3)
    assert np.abs(d.qacc).max() < 0.1
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, "wrist_torque") >= 0


def test_a_seal_friction_too_stiff_for_the_step_is_refused_unless_the_vane_is_folded(tmp_path):
    """A wrist on its hinge (actdim 4, no rotor): MuJoCo would step its seals' stiff friction
    explicitly, refused. Folded (the arm as it ships), the seals act on the rotor inside the
    implicit block, and the same friction runs."""
    stiff = ARM.read_text().replace(
        '<numeric name="hydromj:wrist:vane:coulomb_friction_nm" data="0.7"/>',
        '<numeric name="hydromj:wrist:vane:coulomb_friction_nm" data="0.7"/>'
        '<numeric name="hydromj:wrist:vane:friction_speed_rad_s" data="0.01"/>',
    )
    rigid = stiff.replace(
        '<general name="wrist" class="vane" joint="wrist"/>',
        '<general name="wrist" class="vane" joint="wrist" actdim="4"/>',
    )
    rigid = "\n".join(line for line in rigid.splitlines() if "hydromj:wrist:rotor:" not in line)
    for name, text in (("rigid", rigid), ("folded", stiff)):
        (tmp_path / f"{name}.xml").write_text(text.replace('file="../', 'file="'))
    with pytest.raises(SceneError, match=r"vane 'wrist': its seal friction .* needs a step below"):
        CircuitPlant(load_circuit_scene(tmp_path / "rigid.xml"))
    plant = CircuitPlant(load_circuit_scene(tmp_path / "folded.xml"))
    try:
        plant.step(400)
    finally:
        plant.close()


def test_the_arm_scene_runs_from_the_cli(tmp_path, capsys):
    out = tmp_path / "arm.rrd"
    assert main(["run", "arm_free_space", "--duration", "0.5", "--out", str(out)]) == 0
    assert "shoulder" in capsys.readouterr().out
    recording = read_rrd(out)
    assert len(recording["/position/wrist/actual_rad"]["time_s"]) == 500
    for k in range(3):  # the wrist's force/torque sensor, every component, beside the plots
        assert len(recording[f"/sensor/wrist_force/{k}"]["time_s"]) == 500
        assert len(recording[f"/sensor/wrist_torque/{k}"]["time_s"]) == 500


WRIST = MODELS_DIR / "cylinder_examples" / "jet_pipe_wrist.xml"


def test_each_actuator_may_have_its_own_servo_gains_declared_or_set():
    """Every actuator's servo is the run's, then what its model declares
    (``hydromj:NAME:servo:FIELD``), then what ``servo.NAME.FIELD`` sets: the jet-pipe wrist
    declares 4 A/rad for its 1 A valve, a ``--set`` of the wrist's overrides it, the run's own
    ``servo.FIELD`` stays every other actuator's. The gains reach the compiled loop (the
    recording's metadata, the loop's gain row)."""
    spec = MachineSpec(scene=str(WRIST)).with_changes(
        {"servo.angle_gain_a_per_rad": "0.01", "servo.boom.position_gain_a_per_m": "0.2"}
    )
    with spec.build() as run:
        servos = run.actuator_servos
        assert servos["wrist"].angle_gain_a_per_rad == 4.0  # the model's, over the run's
        assert servos["boom"].position_gain_a_per_m == 0.2
        assert servos["stick"].position_gain_a_per_m == 0.15
        assert run.controller.servos.gains[0][0] == 0.2
        assert run.controller.servos.gains[2][0] == 4.0
        assert run.metadata()["cylinders"]["boom"]["servo"]["position_gain_a_per_m"] == 0.2
    set_wrist = spec.with_changes({"servo.wrist.angle_gain_a_per_rad": "2"})
    assert set_wrist.value("servo.wrist.angle_gain_a_per_rad") == 2.0
    with set_wrist.build() as run:
        assert run.controller.servos.gains[2][0] == 2.0
    assert MachineSpec.from_json(set_wrist.to_json()) == set_wrist
    text = set_wrist.to_toml()
    assert "[servo.wrist]\nangle_gain_a_per_rad = 2.0  # [A/rad] in [0, 1000]\n" in text


@pytest.mark.parametrize(
    "key, match",
    [
        ("servo.elbow.angle_gain_a_per_rad", "servo.elbow: no such actuator"),
        ("servo.wrist.angle_gain", "unknown parameter 'angle_gain' for CylinderServoParams"),
        ("servo.wrist.angle_gain_a_per_rad", r"outside the allowed range \[0, 1000\]"),
    ],
)
def test_a_bad_actuator_servo_key_is_refused_by_name(key, match):
    value = "5000" if key.endswith("a_per_rad") and "wrist" in key else "1"
    with pytest.raises(ParameterError, match=match):
        MachineSpec(scene=str(WRIST)).with_changes({key: value}).build().close()


def test_a_models_servo_declaration_is_checked_and_an_arm_takes_none(tmp_path):
    text = WRIST.read_text()
    path = tmp_path / "wrist.xml"
    path.write_text(text.replace("wrist:servo:angle_gain_a_per_rad", "wrist:servo:gain"))
    with pytest.raises(ParameterError, match="servo of 'wrist': unknown parameter 'gain'"):
        MachineRun(load_circuit_scene(path), duration_s=0.1)
    from hydromj.resources import SCENES_DIR

    arm = (SCENES_DIR / "arm_reach.xml").read_text().replace("../models/", f"{MODELS_DIR}/")
    assert "</custom>" in arm
    line = '<numeric name="hydromj:shoulder:servo:angle_gain_a_per_rad" data="1"/>'
    (tmp_path / "arm.xml").write_text(arm.replace("</custom>", f"  {line}\n</custom>"))
    with pytest.raises(SceneError, match="names nothing hydromj reads here"):
        load_circuit_scene(tmp_path / "arm.xml")
