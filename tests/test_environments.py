"""Environments: the stiffness asked for is the stiffness the link feels (the wall, the
paddle with its mass on and off the axis), contact settles where eq. 19 says under the
impedance controller, the swaying pole follows the linear model, the roof breaks at its
torque, and bad environment input fails in one line."""

import math

import mujoco
import numpy as np
import pytest

from hydromj import read_traces
from hydromj.cli import EXIT_ERROR, main
from hydromj.control import ImpedanceParams
from hydromj.control.design import contact_torque_response, settled_contact_torque
from hydromj.environments import SpringPaddle, Wall, contact_inverse_weight, find_tip
from hydromj.environments.builder import BUILTIN, scene_text
from hydromj.errors import ParameterError, SceneError
from hydromj.paper.environments import measure
from hydromj.resources import SCENES_DIR
from hydromj.sim import builtin_scenes, load_scene
from hydromj.spec import RunSpec


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_each_committed_scene_is_what_its_builder_writes(name):
    committed = (SCENES_DIR / f"{name}.xml").read_text(encoding="utf-8")
    written = scene_text(BUILTIN[name], name, "../models/sarcos_elbow/elbow.xml", SCENES_DIR)
    assert committed == written, "run: python scripts/write_scenes.py"
    assert load_scene(name).environment == BUILTIN[name]


def test_builtin_scenes_are_listed_with_one_line_each(capsys):
    assert {s.name for s in builtin_scenes()} >= set(BUILTIN)
    assert main(["scenes"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == len(builtin_scenes()) and all(len(x.split()) > 2 for x in lines)


@pytest.mark.parametrize("offset_m", [0.0, 0.5])
def test_the_contact_weight_is_both_bodies_as_mujoco_uses_it(offset_m):
    """A paddle whose mass sits off its axis weighs in the contact: the weight the builder
    uses is MuJoCo's own diagonal for the contact row, read in contact. That diagonal is
    the explicit integrators' one: the discrete integrator (the default) folds the springs'
    implicit terms into the row (a paddle's face came out 0.3-2.6 % stiffer, settled; a wall
    of the world body 0.04 %)."""
    spec = RunSpec(scene="spring_paddle").with_changes({"environment.mass_offset_m": offset_m})
    with spec.build() as sim:
        m, d = sim.model, sim.data
        m.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
        d.qpos[sim.scene.elbow_qpos_adr] = spec.environment.angle_rad + 0.01
        mujoco.mj_forward(m, d)
        row = next(
            i
            for i in range(d.nefc)
            if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS
        )
        paddle = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "paddle")
        weight = contact_inverse_weight(m, find_tip(m).body, paddle)
        np.testing.assert_allclose(d.efc_diagA[row], weight, rtol=1e-12)
        link_only = m.body_invweight0[find_tip(m).body, 0]
        if offset_m > 0:
            assert weight > 2 * link_only  # the old recipe would have made it much softer


def pressed_stiffness(result, angle_rad):
    """K_e from the settled traces of a PD servo pressing into a flat face: τ = (K_e/2)
    sin 2δ at penetration δ (the face is flat, met at a lever)."""
    delta = result["theta_rad"][-1] - angle_rad
    return -result["contact_torque_nm"][-1] / (0.5 * math.sin(2 * delta))


def test_a_new_wall_scene_has_the_stiffness_asked_for(tmp_path, capsys):
    """Done-when: `scene new wall` at 300 N·m/rad, 0.15 rad, pressed by the PD servo."""
    scene = tmp_path / "w.xml"
    argv = ["scene", "new", "wall", "--set", "environment.stiffness_nm_rad=300"]
    assert main([*argv, "--set", "environment.angle_rad=0.15", "--out", str(scene)]) == 0
    npz = tmp_path / "w.npz"
    argv = ["run", str(scene), "--controller", "pd", "--duration", "2", "--traces", str(npz)]
    assert main([*argv, "--out", str(tmp_path / "w.rrd")]) == 0
    traces = read_traces(npz)
    delta = traces["theta_rad"][-1] - 0.15
    assert delta > 0.05  # pressed well in
    stiffness = -traces["contact_torque_nm"][-1] / (0.5 * math.sin(2 * delta))
    assert stiffness == pytest.approx(300.0, rel=0.02)  # measured: 300.03
    # Read back, the written scene names its environment for the run description.
    assert load_scene(scene).environment == Wall(stiffness_nm_rad=300.0, angle_rad=0.15)


@pytest.mark.parametrize("offset_m", [0.0, 0.5])
def test_the_paddle_gives_the_series_stiffness(offset_m):
    """K_c in series with the spring K plus the pendulum m g c: within 2 % (measured
    within 0.01 %), the mass on the axis and 0.5 m off it (0.5 kg, K_c = 30000)."""
    changes = {
        "environment.mass_offset_m": offset_m,
        "environment.contact_stiffness_nm_rad": 30000.0,
        "environment.stiffness_nm_rad": 300.0,
        "controller": "pd",
        "run.duration_s": 2.0,
    }
    spec = RunSpec(scene="spring_paddle").with_changes(changes)
    paddle = spec.environment
    gravity = -RunSpec(scene="spring_paddle").load_scene().model.opt.gravity[2]
    expected = 30000.0 * (300.0 + 0.5 * gravity * offset_m) / (30300.0 + 0.5 * gravity * offset_m)
    assert paddle.stiffness_felt_nm_rad(gravity) == pytest.approx(expected, rel=1e-12)
    with spec.build() as sim:
        result = sim.run()
    felt = -result["contact_torque_nm"][-1] / (result["theta_rad"][-1] - paddle.angle_rad)
    assert felt == pytest.approx(expected, rel=0.02)


@pytest.mark.parametrize(
    ("scene", "changes"),
    [
        ("torsional_wall", {}),
        ("torsional_wall", {"environment.stiffness_nm_rad": 150.0}),
        ("torsional_wall", {"desired_torque.torque_nm": 0.5}),
        ("damped_wall", {"environment.damping_nm_s_rad": 1.0}),
        ("spring_paddle", {"environment.contact_stiffness_nm_rad": 150.0}),
    ],
)
def test_settled_contact_torque_is_eq19s(scene, changes):
    """Where contact settles under the paper's §5.2 controller, the torque is
    K_e (K_d (θ_d − θ_e) + K_f τ_d) / (K_d + K_f K_e) within 2 % (K_e: what the link feels;
    measured within 0.7 %)."""
    row = measure(RunSpec(scene=scene).with_changes(changes))
    assert row["settles"], row
    settled = row["contact"]["settled_torque_nm"]
    assert settled == pytest.approx(row["analytic_settled_torque_nm"], rel=0.02)


def test_the_swaying_pole_ripple_is_the_linear_model_s():
    """The pole sways ±0.01 rad at 1 Hz: the contact torque's component at 1 Hz against
    τ_e/φ of eq. 19 with perfect tracking, within 10 % (the joint tracks θ_I within
    2.4 mrad, a quarter of the sway at worst; measured 2.3 % low), and its mean the
    settled torque of a still wall within 2 % (measured 0.03 %)."""
    row = measure(RunSpec(scene="swaying_pole"))
    predicted = 0.01 * abs(contact_torque_response(ImpedanceParams(), 112.98482902761668, 1.0))
    assert row["predicted_ripple_amplitude_nm"] == pytest.approx(predicted, rel=1e-12)
    assert row["ripple_amplitude_nm"] == pytest.approx(predicted, rel=0.10)
    assert row["mean_torque_nm"] == pytest.approx(row["analytic_settled_torque_nm"], rel=0.02)
    assert row["contact"]["bounces"] == 0  # it keeps pressing while the pole moves


def test_the_linear_contact_response_at_zero_frequency_is_the_felt_stiffness():
    p = ImpedanceParams()
    k_e = 300.0
    static = contact_torque_response(p, k_e, 0.0)
    assert static.real == pytest.approx(
        k_e * p.stiffness_nm_rad / (p.stiffness_nm_rad + p.torque_gain * k_e), rel=1e-12
    )
    # The same as the settled torque per radian of θ_d past the wall.
    assert static.real * 0.2 == pytest.approx(settled_contact_torque(p, k_e, 0.1, 0.3), rel=1e-12)


def test_the_roof_breaks_at_its_torque_within_one_tick():
    spec = RunSpec(scene="brittle_roof")
    row = measure(spec)
    brk = row["break"]
    threshold = spec.environment.break_torque_nm
    assert brk["torque_tick_before_nm"] < threshold <= brk["torque_at_break_nm"]
    # One tick of the torque's rise: the pressing rate at the break is about 13 N·m/s.
    assert brk["torque_at_break_nm"] - threshold < 0.05
    with spec.build() as sim:
        result = sim.run()
    k = int(np.argmax(result["environment_broken"] > 0))
    assert np.all(result["contact_torque_nm"][k + 1 :] == 0.0)  # it touches nothing after
    assert result["theta_rad"][-1] > spec.environment.angle_rad + 0.1  # the joint went on
    assert brk["time_to_stop_s"] is not None and brk["peak_current_after_a"] > 0.1


def test_in_out_leaves_and_remakes_contact(tmp_path):
    """Done-when: `--trajectory in_out` leaves contact and makes it again at least twice."""
    npz = tmp_path / "io.npz"
    argv = ["run", "torsional_wall", "--trajectory", "in_out", "--traces", str(npz)]
    assert main([*argv, "--out", str(tmp_path / "io.rrd")]) == 0
    touching = read_traces(npz)["contact_torque_nm"] < -1e-6
    makes = np.count_nonzero(np.diff(touching.astype(int)) == 1)
    leaves = np.count_nonzero(np.diff(touching.astype(int)) == -1)
    assert makes >= 3 and leaves >= 3  # the first contact, then two more


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_every_builtin_scene_runs_under_the_impedance_controller(tmp_path, name):
    argv = ["run", name, "--duration", "0.8", "--out", str(tmp_path / f"{name}.rrd")]
    assert main(argv) == 0


def test_params_shows_the_environment_group(capsys):
    assert main(["params", "spring_paddle"]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith("mass_offset_m"))
    assert line.split()[1:4] == ["0.25", "m", "[0,"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", "--set", "environment.stiffness_nm_rad=-5"], "[0.001, 1e+06] N·m/rad"),
        (["run", "free_space", "--set", "environment.angle_rad=0.2"], "for FreeSpace"),
        (["run", "--set", "environment.mass_kg=1"], "unknown parameter 'mass_kg' for Wall"),
        (
            ["scene", "new", "wall", "--set", "environment.angle_rad=2", "--out", "{tmp}/w.xml"],
            "angle_rad = 2.0 is outside the allowed range [0.001, 1.5] rad",
        ),
        (
            ["scene", "new", "wall", "--set", "impedance.torque_gain=1", "--out", "{tmp}/w.xml"],
            "a new scene takes environment.* only",
        ),
    ],
)
def test_bad_environment_input_is_one_line(tmp_path, capsys, argv, message):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert (
        main([*argv, *([] if argv[0] == "scene" else ["--out", str(tmp_path / "r.rrd")])])
        == EXIT_ERROR
    )
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines


def test_a_hand_made_scene_has_no_settable_environment(tmp_path):
    from tests.test_scenes import scene_xml

    path = tmp_path / "mine.xml"
    path.write_text(scene_xml())
    with pytest.raises(ParameterError, match="no settable environment"):
        RunSpec(scene=str(path)).with_changes({"environment.stiffness_nm_rad": 1.0})


def test_a_face_that_misses_the_tip_is_refused():
    class Elsewhere(Wall):
        """A wall whose face is built a whole radian past where it says it stands."""

        def bodies(self, tip, solref, solimp):
            return Wall(angle_rad=self.angle_rad + 1.0).bodies(tip, solref, solimp)

    with pytest.raises(SceneError, match=r"does not meet the link's tip at angle_rad = 0\.1"):
        scene_text(Elsewhere(), "elsewhere")


def test_environment_parameters_are_validated():
    with pytest.raises(ParameterError, match=r"SpringPaddle\.mass_kg = 0\.0 is outside"):
        SpringPaddle(mass_kg=0.0)


def test_a_one_hinge_elbow_counts_its_inertia_once(tmp_path):
    """The nominal model of the rigid elbow (vane and link on one hinge) took the hinge's
    inertia twice, as the vane's and as the link's: a feed-forward for twice the inertia.
    The SciPy reference integrates one hinge or a vane and a link joined by the shaft; a
    vane and a link with no shaft between them it refuses in one line."""
    from hydromj.cli import model_file
    from hydromj.environments.builder import write_scene
    from hydromj.sim import load_scene
    from hydromj.sim.mechanics import nominal_reduced_model

    flexible = load_scene("torsional_wall")
    path = write_scene(
        flexible.environment, tmp_path / "rigid.xml", model=model_file("elbow_rigid")
    )
    rigid = load_scene(path)
    full = np.zeros((rigid.model.nv, rigid.model.nv))
    data = mujoco.MjData(rigid.model)
    mujoco.mj_forward(rigid.model, data)
    mujoco.mj_fullM(rigid.model, data, full)
    model = nominal_reduced_model(rigid)
    assert model.inertia_kg_m2 == pytest.approx(full[0, 0], rel=1e-12)
    # the same vane and link as the flexible elbow's, so the same nominal model
    assert model.inertia_kg_m2 == pytest.approx(nominal_reduced_model(flexible).inertia_kg_m2)
    assert model.damping_nm_s_rad == nominal_reduced_model(flexible).damping_nm_s_rad
    from hydromj.sim.reference import PlantODE
    from tests.utils import modified_scene

    assert PlantODE(rigid).rigid and not PlantODE(flexible).rigid
    tendon = load_scene(
        write_scene(flexible.environment, tmp_path / "tendon.xml", model=model_file("elbow_tendon"))
    )
    assert not PlantODE(tendon).rigid
    loose = modified_scene(tendon, lambda model: model.tendon_stiffness.fill(0.0))
    with pytest.raises(SceneError, match="shaft tendon"):
        PlantODE(loose)
