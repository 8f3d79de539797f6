"""The ground under a tool's edge from its physical parameters: Winkler's spring and
Gazetas's dashpot by hand, the scenes that name a ground, the refusals (a ground unknown,
two sources for one contact, a field out of range) and the step's resolution of a contact
it cannot follow."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from hydromj.arm_spec import ArmSpec
from hydromj.environments.ground import GROUNDS, Ground
from hydromj.errors import ParameterError, SceneError
from hydromj.resources import SCENES_DIR
from hydromj.sim.arm_scene import load_arm_scene


def test_the_ground_is_winklers_spring_and_gazetass_dashpot_by_hand():
    """Compacted soil, 80 MN/m³ under 0.025 m² of edge: K = 2e6 N/m; 1900 kg/m³ and
    V_s = 200 m/s at ν = 0.3: V_La = 3.4·200/(π·0.7) = 309.2 m/s, B = 1900·309.2·0.025 =
    1.469e4 N·s/m (to 1e-12: arithmetic only)."""
    ground = GROUNDS["compacted_soil"]
    assert ground.stiffness_n_m() == pytest.approx(2e6, rel=1e-12)
    assert ground.analog_wave_speed_m_s() == pytest.approx(680.0 / (math.pi * 0.7), rel=1e-12)
    assert ground.damping_n_s_m() == pytest.approx(1900 * 680 / (math.pi * 0.7) * 0.025, rel=1e-12)
    surface = ground.surface()
    assert (surface.stiffness_n_m, surface.damping_n_s_m) == (
        ground.stiffness_n_m(),
        ground.damping_n_s_m(),
    )


def test_the_three_grounds_order_as_soil_does():
    """Loose soil, compacted soil and a concrete slab: each stiffer and more damped than the
    one before; the design check's three stiffnesses (2.5e5, 2e6, 1e8 N/m)."""
    grounds = [GROUNDS[n] for n in ("loose_soil", "compacted_soil", "concrete_slab")]
    assert [g.stiffness_n_m() for g in grounds] == pytest.approx([2.5e5, 2e6, 1e8], rel=1e-12)
    dampings = [g.damping_n_s_m() for g in grounds]
    assert dampings == sorted(dampings)


@pytest.mark.parametrize(
    ("field", "value"),
    [("density_kg_m3", float("nan")), ("poisson_ratio", 0.5), ("bearing_area_m2", -1.0)],
)
def test_a_ground_out_of_range_is_refused_by_field(field, value):
    with pytest.raises(ParameterError, match=field):
        Ground(**{field: value})


@pytest.mark.parametrize(
    ("scene", "ground"),
    [
        ("boom_press", "compacted_soil"),
        ("boom_grade", "compacted_soil"),
        ("boom_taps", "compacted_soil"),
        ("boom_press_loose", "loose_soil"),
        ("boom_press_slab", "concrete_slab"),
    ],
)
def test_the_boom_scenes_take_their_contact_from_their_ground(scene, ground):
    arm = load_arm_scene(scene)
    assert arm.ground == GROUNDS[ground]
    assert arm.surface == GROUNDS[ground].surface()


def _with(tmp_path: Path, old: str, new: str) -> Path:
    text = (SCENES_DIR / "boom_press.xml").read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "boom_press.xml"
    path.write_text(text.replace(old, new).replace("../models", str(SCENES_DIR.parent / "models")))
    return path


GROUND_LINE = '<text name="hydromj:ground" data="compacted_soil"/>'


def test_a_scene_sets_a_grounds_field(tmp_path):
    path = _with(
        tmp_path,
        GROUND_LINE,
        GROUND_LINE + '\n    <numeric name="hydromj:ground:bearing_area_m2" data="0.05"/>',
    )
    assert load_arm_scene(path).surface.stiffness_n_m == pytest.approx(4e6, rel=1e-12)


@pytest.mark.parametrize(
    ("new", "says"),
    [
        ('<text name="hydromj:ground" data="compacted_sol"/>', "did you mean compacted_soil"),
        (
            GROUND_LINE + '\n    <numeric name="hydromj:surface:stiffness_n_m" data="3e6"/>',
            "both set the surface's contact",
        ),
        (
            GROUND_LINE + '\n    <numeric name="hydromj:ground:poisson_ratio" data="0.7"/>',
            "poisson_ratio",
        ),
        (
            GROUND_LINE + '\n    <numeric name="hydromj:ground:density" data="2000"/>',
            "unknown parameter 'density'",
        ),
    ],
)
def test_a_scenes_ground_that_cannot_be_is_refused_by_name(tmp_path, new, says):
    path = _with(tmp_path, GROUND_LINE, new)
    with pytest.raises(SceneError, match=says):
        load_arm_scene(path)


def test_a_ground_without_a_surface_geom_is_refused(tmp_path):
    path = _with(tmp_path, '<text name="hydromj:surface" data="ground"/>', "")
    with pytest.raises(SceneError, match="without hydromj:surface"):
        load_arm_scene(path)


def test_a_contact_the_step_cannot_resolve_is_refused_and_a_shorter_step_takes_it():
    """The slab's dashpot (2.029e5 N·s/m) on the bucket's edge (A = 9.07e-3 /kg): at the
    scene's 0.5 ms step ``B A h`` is 0.92, over the 1/2 the step resolves; refused naming
    the field and the most it takes (1.103e5 N·s/m); at 0.25 ms (0.46) it runs."""
    slab = GROUNDS["concrete_slab"].surface()
    changes = {"surface.damping_n_s_m": repr(slab.damping_n_s_m), "run.duration_s": "0.01"}
    spec = ArmSpec.of_scene("boom_press").with_changes(changes)
    refusal = r"surface\.damping_n_s_m = 2\.029e\+05 N·s/m .* 0\.5 ms .* at most 1\.103e\+05"
    with pytest.raises(ParameterError, match=refusal):
        spec.build()
    with spec.with_changes({"run.timestep_s": "0.00025"}).build() as run:
        run.run()
