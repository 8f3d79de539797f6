"""The machine's rule beyond its linear loop (:mod:`hydromj.design.machine_kick`): the
currents at the fixed point checked, the settled contact kicked with every relay in place,
as the elbow's rule does, on the elbow read as a one-branch circuit at held-out points whose
plant verdicts ``docs/design_check.json`` holds."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from hydromj.design.kick import KICK_FRACTIONS
from hydromj.design.machine_kick import contact_verdict
from hydromj.design.machine_loop import machine_loop_verdict
from hydromj.errors import InfeasibleError
from hydromj.resources import MODELS_DIR
from hydromj.sim.circuit_scene import load_circuit_scene
from hydromj.sim.machine_control import JointImpedance
from hydromj.sim.machine_run import MachineRun
from hydromj.sim.scene import rebuilt_text

ROOT = Path(__file__).resolve().parents[1]


def _elbow_point(label: str, folder: Path):
    """A run factory of a held-out point of ``scripts/design_check.py``, the elbow as a
    circuit under the controller the elbow's own run makes."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from design_check import specs

    spec = specs((label,))[label]
    with spec.build() as sim:
        c = sim.controller
        duration = sim.config.duration_s
        scene = sim.scene
    path = folder / f"{scene.name}.xml"
    path.write_text(rebuilt_text(spec.environment, scene.name, scene.path), encoding="utf-8")
    vane = JointImpedance.like(c)
    return lambda: MachineRun(
        load_circuit_scene(path), duration_s=duration, impedance={"valve": vane}
    )


def test_a_lightly_damped_wall_the_play_and_friction_hold_is_quiet(tmp_path):
    """K_e 240 N·m/rad, B_d 250: the linear loop finds its contact mode damped under the
    floor (ζ 0.045 measured), the plant holds still, and the kicked contact holds still."""
    fresh = _elbow_point("wall 0.15 rad, K_e 240, B_d 250", tmp_path)
    with fresh() as run:
        assert machine_loop_verdict(run).state == "oscillatory"
    verdict = contact_verdict(fresh)
    assert verdict.kicked and math.isnan(verdict.rings_from_rad_s)
    assert verdict.state == "quiet"


def test_a_wall_the_valve_cannot_hold_is_infeasible_by_its_current(tmp_path):
    """K_e 1000 N·m/rad with no force gain: the plant settles with its current at the
    limit; the linear loop alone calls it smooth, the current check refuses it by name."""
    fresh = _elbow_point("wall 0.15 rad, K_e 1000, K_f 0", tmp_path)
    with fresh() as run:
        assert machine_loop_verdict(run).state == "smooth"
    with pytest.raises(InfeasibleError, match=r"valve of elbow saturates .* \(limit ±1 A\)"):
        contact_verdict(fresh)


def test_a_wall_that_rings_is_measured_ringing(tmp_path):
    """K_e 300 N·m/rad, K_f 80: unstable in the linear loop and oscillating in the plant;
    the kicked contact rings from the small kick."""
    verdict = contact_verdict(_elbow_point("wall 0.12 rad, K_e 300, K_f 80", tmp_path))
    assert verdict.state == "unstable"
    small, large = KICK_FRACTIONS
    assert verdict.rings_from_rad_s == pytest.approx(small / large * verdict.kicked_rad_s)


def test_servos_alone_and_a_vane_in_free_space_are_not_kicked():
    """The boom's servos: the linear loop speaks, as before. The wrist's vane, under the
    paper's controller in free space: no contact to kick, the linear loop speaks too."""
    from hydromj.descriptions import describe

    boom = describe("boom_ground")
    verdict = contact_verdict(boom.build)
    assert not verdict.kicked
    with boom.build() as run:
        linear = machine_loop_verdict(run)
    assert (linear.state, linear.frequency_hz) == (verdict.state, verdict.frequency_hz)
    wrist = describe(
        str(MODELS_DIR / "cylinder_examples" / "jet_pipe_wrist.xml"),
        {"impedance.wrist.trajectory.amplitude_rad": "0.4"},
    )
    assert not contact_verdict(wrist.build).kicked
