"""Every built-in scene compiles, runs, and the model folder is complete (Menagerie style)."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from hydromj.control import Cycloid, PDServo
from hydromj.sim import RunConfig, Simulation, builtin_scenes, load_scene

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", [s.name for s in builtin_scenes()])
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
