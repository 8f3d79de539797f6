"""Every built-in scene compiles, runs, and the model folder is complete (Menagerie style)."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from hydromj.control import Cycloid, PDServo
from hydromj.sim import RunConfig, Simulation, builtin_scenes, load_scene

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", [s.name for s in builtin_scenes("elbow")])
def test_scene_runs_one_second_without_warning_or_nan(name):
    sim = Simulation(name, PDServo(Cycloid()), RunConfig(duration_s=1.0))
    result = sim.run()
    assert result.completed
    assert len(result) == 1000
    for trace, values in result.traces.items():
        assert np.all(np.isfinite(values)), trace
    assert all(w.number == 0 for w in sim.data.warning)


def test_builtin_scenes_have_descriptions():
    names = {s.name: s.description for s in builtin_scenes()}
    assert {"free_space", "torsional_wall"} <= set(names)
    assert all(names.values())


def test_model_folder_has_model_card_and_keyframe():
    folder = ROOT / "models" / "sarcos_elbow"
    assert (folder / "elbow.xml").is_file()
    card = (folder / "README.md").read_text()
    scene = load_scene("free_space")
    assert mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_KEY, "home") >= 0
    for name in scene.actuator.params.__dataclass_fields__:
        assert name in card, f"model card misses {name}"


ELBOW = ROOT / "models" / "sarcos_elbow" / "elbow.xml"
HINGE = '<joint name="elbow" type="hinge" axis="0 1 0"/>'
VANE = '<joint name="vane" type="hinge" axis="0 1 0" range="-1.5 1.5"/>'
PRESET = '<custom><text name="hydromj:valve" data="sarcos_elbow"/></custom>'
VALVE = (
    '<general name="valve" joint="vane" dyntype="user" gaintype="user" biastype="user" actdim="9"/>'
)


ROTOR_NUMBER = '<numeric name="hydromj:valve:rotor:{}" data="{}"/>'
ROTOR = (
    ("inertia_kg_m2", 0.002),
    ("damping_nm_s_rad", 1.0),
    ("shaft_stiffness_nm_rad", 2.5e4),
    ("shaft_damping_nm_s_rad", 0.3),
)


def rotor(fields: int) -> str:
    """The preset and the first ``fields`` of a folded actuator's rotor numbers."""
    numbers = "".join(ROTOR_NUMBER.format(name, value) for name, value in ROTOR[:fields])
    return PRESET.replace("</custom>", f"{numbers}</custom>")


def scene_xml(
    elbow=HINGE, vane=VANE, actuator=VALVE, custom=PRESET, option='<option timestep="1e-4"/>'
):
    """A small scene with each part of the contract replaceable."""
    return (
        f'<mujoco><compiler angle="radian"/>{option}{custom}<worldbody>'
        f'<body name="link">{elbow}<geom type="sphere" size="0.05" mass="1" pos="0 0 -0.3"/></body>'
        f'<body name="vane">{vane}<geom type="sphere" size="0.02" mass="0.1"/></body>'
        f"</worldbody><actuator>{actuator}</actuator></mujoco>"
    )


def test_the_small_scene_satisfies_the_contract(tmp_path):
    path = tmp_path / "ok.xml"
    path.write_text(scene_xml())
    assert load_scene(path).actuator.name == "valve"
    assert load_scene(path).actuator.rotor is None
    folded = tmp_path / "folded.xml"
    # folded: the actuator on the link itself, the rotor in its block
    valve = VALVE.replace('actdim="9"', 'actdim="11"').replace('joint="vane"', 'joint="elbow"')
    link = HINGE.replace("/>", ' range="-1.5 1.5"/>')
    folded.write_text(scene_xml(elbow=link, actuator=valve, custom=rotor(4)))
    assert load_scene(folded).actuator.rotor.shaft_stiffness_nm_rad == 2.5e4


@pytest.mark.parametrize(
    ("xml", "message"),
    [
        ("<mujoco><worldbody/></mujoco>", 'missing <compiler angle="radian"/>'),
        ('<mujoco><compiler angle="degree"/></mujoco>', '<compiler angle="degree"> found'),
        ('<mujoco><compiler angle="radian"/><worldbody></mujoco>', "not well-formed"),
        (scene_xml(elbow='<joint name="knee" type="hinge"/>'), "no hinge joint named 'elbow'"),
        (scene_xml(elbow='<joint name="elbow" type="slide"/>'), "no hinge joint named 'elbow'"),
        (scene_xml(actuator=""), "exactly one hydraulic actuator"),
        (scene_xml(actuator=VALVE + VALVE.replace('"valve"', '"two"')), "found 2"),
        (
            scene_xml(actuator=VALVE.replace('gaintype="user"', 'gaintype="fixed"')),
            'needs gaintype="user" and biastype="user"',
        ),
        (
            scene_xml(actuator=VALVE.replace('biastype="user"', 'biastype="affine"')),
            'needs gaintype="user" and biastype="user"',
        ),
        (scene_xml(actuator=VALVE.replace('actdim="9"', 'actdim="3"')), "needs actdim=9"),
        # A folded actuator (its rotor and shaft in the block): every field declared, valid.
        (
            scene_xml(actuator=VALVE.replace('actdim="9"', 'actdim="11"')),
            'must declare its rotor by <numeric name="hydromj:valve:rotor:FIELD"',
        ),
        (
            scene_xml(actuator=VALVE.replace('actdim="9"', 'actdim="11"'), custom=rotor(3)),
            "missing shaft_damping_nm_s_rad",
        ),
        (
            scene_xml(
                actuator=VALVE.replace('actdim="9"', 'actdim="11"'),
                custom=rotor(4).replace(
                    "</custom>", f"{ROTOR_NUMBER.format('mass_kg', 1)}</custom>"
                ),
            ),
            "unknown mass_kg",
        ),
        (
            scene_xml(
                actuator=VALVE.replace('actdim="9"', 'actdim="11"'),
                custom=rotor(4).replace('inertia_kg_m2" data="0.002"', 'inertia_kg_m2" data="-1"'),
            ),
            "RotorParams.inertia_kg_m2 = -1.0 is outside the allowed range",
        ),
        (scene_xml(custom=rotor(4)), "declares a rotor"),
        (
            scene_xml(actuator=VALVE.replace('actdim="9"', 'actdim="11"'), custom=rotor(4)),
            "is folded (its rotor declared) but drives joint 'vane'",
        ),
        (
            scene_xml(vane='<joint name="vane" type="slide" range="-0.1 0.1"/>'),
            "must drive a hinge joint",
        ),
        (scene_xml(actuator=VALVE.replace("/>", ' gear="2"/>')), "must have gear 1"),
        (
            scene_xml(vane='<joint name="vane" type="hinge" axis="0 1 0"/>'),
            "must be limited within ±2 rad, where a chamber volume",
        ),
        (
            scene_xml(vane='<joint name="vane" type="hinge" axis="0 1 0"/>'),
            "the joint is not limited",
        ),
        (
            scene_xml(vane='<joint name="vane" type="hinge" axis="0 1 0" range="-2.5 2.5"/>'),
            "the joint's range reaches ±2.5 rad",
        ),
        (scene_xml(custom=""), "names no parameter preset"),
        (
            scene_xml(custom=PRESET.replace("sarcos_elbow", "nonesuch")),
            "unknown hydraulic preset 'nonesuch'",
        ),
        (
            scene_xml(
                custom=PRESET.replace(
                    "</custom>",
                    '<numeric name="hydromj:valve:bulk_modulus_pa" data="-1"/></custom>',
                )
            ),
            "actuator 'valve': HydraulicParams.bulk_modulus_pa = -1.0 is outside",
        ),
        (scene_xml().replace("<worldbody>", "<worldbody><bad/>"), "does not compile"),
        # Valve settings the callbacks would ignore (each ran to "success" before).
        (
            scene_xml(actuator=VALVE.replace("/>", ' ctrlrange="-0.5 0.5"/>')),
            'ctrlrange="-0.5 0.5" is narrower than the valve\'s rated current ±1 A',
        ),
        (
            scene_xml(actuator=VALVE.replace("/>", ' actlimited="true" actrange="0 1e8"/>')),
            "actlimited",
        ),
        (scene_xml(actuator=VALVE.replace("/>", ' actearly="true"/>')), "actearly"),
        (scene_xml(actuator=VALVE.replace("/>", ' delay="0.002" nsample="3"/>')), "delay/nsample"),
        (
            scene_xml(actuator=VALVE.replace("/>", ' forcelimited="true" forcerange="-5 5"/>')),
            "forcelimited",
        ),
        (
            scene_xml(option='<option timestep="1e-4"><flag actuation="disable"/></option>'),
            '<flag actuation="disable"/>',
        ),
    ],
)
def test_each_contract_check_has_its_message(tmp_path, xml, message):
    from hydromj.errors import SceneError

    path = tmp_path / "scene.xml"
    path.write_text(xml)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert message in str(info.value), str(info.value)


def test_the_scene_timestep_is_honoured_or_refused(tmp_path):
    from hydromj.errors import SceneError
    from tests.utils import OpenLoop

    path = tmp_path / "coarse.xml"
    path.write_text(scene_xml(option='<option timestep="2e-4"/>'))
    with Simulation(str(path), OpenLoop(lambda t: 0.0), RunConfig(duration_s=0.01)) as sim:
        assert sim.config.timestep_s == sim.model.opt.timestep == 2e-4
        assert sim.config.steps_per_tick == 5
    config = RunConfig(duration_s=0.01, timestep_s=5e-5)
    with Simulation(str(path), OpenLoop(lambda t: 0.0), config) as sim:
        assert sim.model.opt.timestep == 5e-5  # the run's own step wins
    bare = tmp_path / "bare.xml"
    bare.write_text(scene_xml(option=""))
    with pytest.raises(SceneError, match="declares no <option timestep>"):
        Simulation(str(bare), OpenLoop(lambda t: 0.0), RunConfig(duration_s=0.01))
    odd = tmp_path / "odd.xml"
    odd.write_text(scene_xml(option='<option timestep="3e-4"/>'))
    with pytest.raises(Exception, match=r"whole number of MuJoCo steps of 0\.0003 s"):
        Simulation(str(odd), OpenLoop(lambda t: 0.0), RunConfig(duration_s=0.01))


def test_hydraulic_overrides_meet_the_same_vane_check():
    from hydromj.errors import SceneError
    from hydromj.params import HydraulicParams

    small = HydraulicParams(chamber_volume_m3=1e-6)  # travel 0.2 rad, the vane's range 1.5
    with pytest.raises(SceneError, match=r"limited within ±0.2 rad.*chamber_volume_m3 = 1e-06"):
        Simulation("free_space", PDServo(Cycloid()), RunConfig(duration_s=0.01), small)


DUMMY_BODY = (
    '<worldbody><body name="dummy" pos="2 0 0"><joint name="dummy" axis="0 1 0"/>'
    '<geom size="0.05" mass="0.1" contype="0" conaffinity="0"/></body></worldbody>'
)
NO_CONTROL = '<dcmotor joint="dummy" input="none" resistance="1" motorconst="0.1"/>'
BEFORE_THE_VALVE = {  # actuators before the valve, and after it
    "a motor with no control": (NO_CONTROL, ""),
    "a pid with two controls": ('<pid joint="dummy" kp="0"/>', ""),
    "two motors": ('<motor joint="dummy" gear="0"/><motor joint="dummy" gear="0"/>', ""),
    # The valve's current went into the elbow motor's slot: it pushed the elbow (0.2 mrad
    # off over the §5.2 run, exit 0); now the motor's slot stays 0.
    "no control before, an elbow motor after": (NO_CONTROL, '<motor joint="elbow"/>'),
}


def _wall_with_actuators_first(tmp_path, before: str, after: str) -> Path:
    """The torsional wall with ``before`` (on a body the link never meets) defined before
    the model's valve and ``after`` after it, so the valve's actuator id and its control
    slot differ."""
    text = (ROOT / "scenes" / "torsional_wall.xml").read_text()
    text = text.replace(
        '<include file="../models/sarcos_elbow/elbow.xml"/>',
        f'{DUMMY_BODY}<actuator>{before}</actuator><include file="{ELBOW}"/>'
        + (f"<actuator>{after}</actuator>" if after else ""),
    )
    path = tmp_path / "first.xml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("case", list(BEFORE_THE_VALVE))
def test_the_valve_is_driven_through_its_own_control_slot(tmp_path, case):
    """MuJoCo 4 actuators take 0 or several controls. With such an actuator before the valve,
    its current went to ctrl[actuator id], another actuator's slot: the elbow ended 7.7 mrad
    off and the run said success (a pid there made the contract raise IndexError). Now the
    valve's slot is MuJoCo's actuator_ctrladr, on both paths: the run matches the wall without
    the extra actuators to 1e-9 rad (measured: bit for bit; the dummy body shares no contact,
    only the size of MuJoCo's systems differs)."""
    import hydromj

    path = _wall_with_actuators_first(tmp_path, *BEFORE_THE_VALVE[case])
    scene = load_scene(path)
    assert scene.actuator.actuator_id != scene.actuator.ctrl_adr or case == "two motors"
    base = hydromj.RunSpec().with_changes({"run.duration_s": 0.4})
    plain = base.build().run()["theta_rad"]
    for fast in (True, False):
        spec = hydromj.RunSpec(scene=str(path)).with_changes(
            {"run.duration_s": 0.4, "run.fast_path": fast}
        )
        with spec.build() as sim:
            theta = sim.run()["theta_rad"]
        assert np.max(np.abs(theta - plain)) < 1e-9, (case, fast)


def test_nested_includes_are_checked_where_mujoco_finds_them(tmp_path):
    """MuJoCo resolves every include relative to the main file's folder. The contract read
    nested ones relative to the including file, so a nested include MuJoCo loads from
    elsewhere could switch the model to degrees while the check read radians."""
    from hydromj.errors import SceneError

    (tmp_path / "sub").mkdir()
    main = tmp_path / "main.xml"
    main.write_text(scene_xml().replace("<worldbody>", '<include file="sub/a.xml"/><worldbody>'))
    (tmp_path / "sub" / "a.xml").write_text(
        '<mujoco><compiler angle="radian"/><include file="b.xml"/></mujoco>'
    )
    (tmp_path / "sub" / "b.xml").write_text('<mujoco><compiler angle="radian"/></mujoco>')
    (tmp_path / "b.xml").write_text('<mujoco><compiler angle="degree"/></mujoco>')  # MuJoCo's
    with pytest.raises(SceneError, match="degree"):
        load_scene(main)
    (tmp_path / "b.xml").write_text('<mujoco><compiler angle="radian"/></mujoco>')
    (tmp_path / "sub" / "b.xml").write_text('<mujoco><compiler angle="degree"/></mujoco>')
    assert load_scene(main).model.jnt_range[1, 1] == 1.5  # the file MuJoCo never reads


def test_what_mujoco_compiled_in_degrees_is_refused(tmp_path):
    """The compiler's setting is global: whichever file says degrees last, MuJoCo compiles
    the whole model in degrees; the check asks MuJoCo's own spec."""
    from hydromj.errors import SceneError
    from hydromj.model.mjcf import compile_model

    path = tmp_path / "deg.xml"
    path.write_text(scene_xml().replace('<compiler angle="radian"/>', ""))
    with pytest.raises(SceneError, match="MuJoCo compiles it in degrees"):
        compile_model(path)


def test_an_edited_environment_number_is_refused(tmp_path):
    """Editing hydromj:environment:stiffness_nm_rad in a written scene changed what spec,
    design and the metrics believed (1000) but not the contact's solref (still 113). Now the
    scene is rebuilt from its numbers on load and a disagreement is refused by name."""
    from hydromj.environments.builder import write_scene
    from hydromj.environments.wall import Wall
    from hydromj.errors import SceneError

    path = write_scene(Wall(), tmp_path / "wall.xml")
    assert load_scene(path).environment == Wall()
    text = path.read_text()
    edited = text.replace(
        'stiffness_nm_rad" data="112.98482902761668"', 'stiffness_nm_rad" data="1000"'
    )
    assert edited != text
    path.write_text(edited)
    with pytest.raises(SceneError, match=r"geom_solref.*hydromj scene new wall"):
        load_scene(path)
    moved = text.replace('angle_rad" data="0.1"', 'angle_rad" data="0.2"')
    path.write_text(moved)
    with pytest.raises(SceneError, match="not what those numbers build"):
        load_scene(path)


FACE = 'name="face" type="box"'


@pytest.mark.parametrize(
    ("edit", "named"),
    [
        (('priority="1"', 'priority="0"'), "geom_priority"),  # settled at 8.29 N·m, not 2.0
        ((FACE, f'{FACE} margin="0.01"'), "geom_margin|does not meet"),  # touched at 0.080 rad
        ((FACE, f'{FACE} gap="0.001"'), "geom_gap"),
        ((FACE, f'{FACE} friction="0.5 0.005 0.0001"'), "geom_friction"),
        ((FACE, f'{FACE} contype="2"'), "geom_contype"),
        ((FACE, f'{FACE} conaffinity="2"'), "geom_conaffinity"),
        (
            ("</worldbody>", '</worldbody><contact><exclude body1="wall" body2="link"/></contact>'),
            "exclude",
        ),
        (
            (
                '<compiler angle="radian"/>',
                '<compiler angle="radian"/><option><flag contact="disable"/></option>',
            ),
            "switches contacts off",
        ),
        (
            (
                '<compiler angle="radian"/>',
                '<compiler angle="radian"/><option o_margin="0.01">'
                '<flag override="enable"/></option>',
            ),
            "overrides the contacts",
        ),
    ],
)
def test_an_edited_contact_attribute_of_a_written_scene_is_refused(edit, named, tmp_path):
    """Only the numbers of the environment's bodies were compared: an edit of how the face
    touches (priority, margin, gap, friction, contype, conaffinity), an exclusion or a
    model-wide override passed and changed the physics with exit 0."""
    from hydromj.environments.builder import write_scene
    from hydromj.environments.wall import Wall
    from hydromj.errors import SceneError

    path = write_scene(Wall(), tmp_path / "wall.xml")
    text = path.read_text()
    assert text.count(edit[0]) >= 1
    head, _, tail = text.rpartition(edit[0])  # the last: the wall's, after the model's
    path.write_text(head + edit[1] + tail)
    with pytest.raises(SceneError, match=named):
        load_scene(path)


def test_a_sub_model_loaded_for_an_attach_is_part_of_the_scenes_digest(tmp_path):
    """The study key missed a sub-model (``<asset><model file=...>`` with ``<attach>``): the
    attached sled's mass 200 -> 400 kg and a resumed sweep answered from its store."""
    import mujoco

    from hydromj.model.mjcf import scene_digest, scene_files

    sled = tmp_path / "parts" / "sled.xml"
    sled.parent.mkdir()
    sled.write_text(
        '<mujoco model="sled"><compiler angle="radian"/><worldbody><body name="sled" '
        'pos="0 0 1"><freejoint/><geom type="box" size=".1 .1 .1" mass="200"/></body>'
        "</worldbody></mujoco>"
    )
    main = tmp_path / "main.xml"
    main.write_text(
        '<mujoco model="main"><compiler angle="radian"/><asset><model name="sled" '
        'file="parts/sled.xml"/></asset><worldbody><attach model="sled" body="sled" '
        'prefix="a_"/></worldbody></mujoco>'
    )
    assert mujoco.MjModel.from_xml_path(str(main)).body_mass[1] == 200.0  # MuJoCo loads it
    assert sled.resolve() in scene_files(main)
    before = scene_digest(main)
    sled.write_text(sled.read_text().replace('mass="200"', 'mass="400"'))
    assert scene_digest(main) != before


@pytest.mark.parametrize(
    ("entry", "match"),
    [
        ('<numeric name="hydromj:valv:leakage_m3_per_s_pa" data="1e-13"/>', "names nothing"),
        ('<text name="hydromj:enviroment" data="wall"/>', "names nothing"),
        ('<numeric name="hydromj:valve:leakage_m3_per_s_pa" data="1e-13 2e-13"/>', "holds 2"),
    ],
)
def test_a_custom_entry_the_elbows_loader_does_not_read_is_refused(entry, match, tmp_path):
    """A misspelled field was refused, a misspelled name dropped in silence."""
    from hydromj.environments.builder import write_scene
    from hydromj.environments.wall import Wall
    from hydromj.errors import SceneError

    path = write_scene(Wall(), tmp_path / "wall.xml")
    text = path.read_text()
    head, _, tail = text.rpartition("</custom>")
    path.write_text(head + entry + "</custom>" + tail)
    with pytest.raises(SceneError, match=match):
        load_scene(path)
