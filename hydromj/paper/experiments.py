"""The paper's simulation experiments (§5.1 step, §5.2 contact), in SI units, plus the plain
PD servo into the same wall for comparison."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

from hydromj.control import (
    Cycloid,
    FeedbackGains,
    ImpedanceController,
    ImpedanceParams,
    PDGains,
    PDServo,
    Step,
    Trajectory,
)
from hydromj.control.base import Controller
from hydromj.params import replace_checked
from hydromj.sim import Result, RunConfig, Scene, Simulation, Sink, load_scene
from hydromj.sim.mechanics import nominal_reduced_model
from hydromj.units import per_psi_to_per_pa

STEP_NATURAL_FREQUENCY_RAD_S = 10.0
"""§5.1: desired natural frequency of the step response."""
STEP_DAMPING_RATIOS = (0.6, 1.0, 1.6)
"""§5.1: desired damping ratios."""
STEP_GAINS = FeedbackGains(kpl_a_per_pa=per_psi_to_per_pa(0.001))
"""§5.1: K_p = 7, K_v = 0.2, K_pl = 0.001 A/psi."""
CONTACT_GAINS = FeedbackGains()
"""§5.2: K_p = 7, K_v = 0.2, K_pl = 0.0003 A/psi (the defaults)."""
PD_GAINS = PDGains()
"""The plain PD servo of the comparison: K_p = 7, K_v = 0.2 (the paper's feedback gains)."""
CONTACT_IMPEDANCE = ImpedanceParams()
"""§5.2: M_d = 1, B_d = 700, K_d = 4900 (lb-in units), K_f = 50, B_f = 0 (the defaults)."""

PAPER_REPORTS = {
    "step_max_error_rad": 0.012,
    "step_settled_error_rad": 0.006,
    "contact_torque_nm": 2.5,
}
"""What the paper states in §5: step tracking error 'on the order of 0.012 rad', dropping to
0.006 rad in the steady state; a contact torque 'just over 2.5 N·m' with no oscillation."""


@dataclasses.dataclass(frozen=True)
class Experiment:
    """One run of the reproduction: a scene, a trajectory and a controller set-up."""

    name: str
    title: str
    scene: str
    trajectory: Trajectory
    duration_s: float
    impedance: ImpedanceParams | None = None  # None: the plain PD servo
    gains: FeedbackGains = CONTACT_GAINS
    pd_gains: PDGains = PD_GAINS

    def controller(
        self, scene: Scene, model_changes: Mapping[str, float] | None = None
    ) -> Controller:
        """The controller, with its reduced model matched to the scene's nominal plant and
        then changed by ``model_changes`` (field -> value; to study model mismatch)."""
        if self.impedance is None:
            return PDServo(self.trajectory, self.pd_gains)
        model = replace_checked(nominal_reduced_model(scene), model_changes or {})
        return ImpedanceController(self.trajectory, model, self.impedance, self.gains)


def _step(zeta: float) -> Experiment:
    return Experiment(
        name=f"step_zeta_{zeta:.1f}",
        title=f"§5.1 step 0.4 rad, ω_n = 10 rad/s, ζ_d = {zeta:.1f}",
        scene="free_space",
        trajectory=Step(),
        duration_s=2.0,
        impedance=ImpedanceParams.free_space(STEP_NATURAL_FREQUENCY_RAD_S, zeta),
        gains=STEP_GAINS,
    )


def _contact(name: str, title: str, impedance: ImpedanceParams | None) -> Experiment:
    return Experiment(name, title, "torsional_wall", Cycloid(), 3.0, impedance, CONTACT_GAINS)


EXPERIMENTS: tuple[Experiment, ...] = (
    *(_step(z) for z in STEP_DAMPING_RATIOS),
    _contact(
        "contact_cycloid",
        "§5.2 cycloid 0 → 0.3 rad in 1 s into the wall at 0.1 rad, impedance control",
        CONTACT_IMPEDANCE,
    ),
    _contact(
        "contact_cycloid_pd",
        "the same cycloid into the same wall under the plain PD servo (K_p 7, K_v 0.2)",
        None,
    ),
)
"""Every run of the reproduction, in order."""


def experiment(name: str) -> Experiment:
    """The experiment of this name."""
    for exp in EXPERIMENTS:
        if exp.name == name:
            return exp
    raise KeyError(name)


def run_experiment(
    exp: Experiment,
    sinks: Sequence[Sink] = (),
    duration_s: float | None = None,
    model_changes: Mapping[str, float] | None = None,
    scene: Scene | None = None,
) -> Result:
    """Run one experiment on the truth plant; ``duration_s`` shortens it (tests, previews),
    ``model_changes`` edits the controller's reduced model; ``scene`` is ``exp.scene``
    already loaded."""
    scene = scene or load_scene(exp.scene)
    config = RunConfig(duration_s=exp.duration_s if duration_s is None else duration_s)
    return Simulation(scene, exp.controller(scene, model_changes), config).run(sinks)
