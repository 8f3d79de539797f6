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
