"""The paper's simulation experiments (§5.1 step, §5.2 contact), in SI units, as RunSpecs,
plus the plain PD servo into the same wall for comparison.

Each is shipped as a TOML file in ``hydromj/paper/specs/`` (``hydromj run --spec FILE``
runs it alone); :func:`write_specs` writes them from the definitions here, and a test holds
the committed files equal to what it writes now.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path

from hydromj.control import FeedbackGains, ImpedanceParams, PDGains, Step, Trajectory
from hydromj.control.base import Controller
from hydromj.sim import Result, Scene, Sink
from hydromj.spec import RunSpec
from hydromj.units import per_psi_to_per_pa

SPECS_DIR = Path(__file__).resolve().parent / "specs"
"""The shipped TOML file of every experiment."""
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
    """One run of the reproduction: its name, a title, and the run itself."""

    name: str
    title: str
    spec: RunSpec

    @property
    def scene(self) -> str:
        return self.spec.scene

    @property
    def trajectory(self) -> Trajectory:
        return self.spec.trajectory

    @property
    def duration_s(self) -> float:
        assert self.spec.run is not None
        return self.spec.run.duration_s

    @property
    def impedance(self) -> ImpedanceParams | None:
        """The impedance, or None for the plain PD servo."""
        return self.spec.impedance if self.spec.controller == "impedance" else None

    @property
    def current_limit_a(self) -> float:
        s = self.spec
        return s.feedback.current_limit_a if s.controller == "impedance" else s.pd.current_limit_a

    def controller(
        self, scene: Scene | None = None, model_changes: Mapping[str, float] | None = None
    ) -> Controller:
        """The controller, with its reduced model matched to the plant's nominal one and
        then changed by ``model_changes`` (field -> value; to study model mismatch)."""
        changes = {f"model.{k}": v for k, v in (model_changes or {}).items()}
        return self.spec.with_changes(changes).make_controller(scene)

    @property
    def spec_path(self) -> Path:
        return SPECS_DIR / f"{self.name}.toml"


def _step(zeta: float) -> Experiment:
    spec = RunSpec(
        scene="free_space",
        trajectory=Step(),
        impedance=ImpedanceParams.free_space(STEP_NATURAL_FREQUENCY_RAD_S, zeta),
        feedback=STEP_GAINS,
    )
    return Experiment(
        name=f"step_zeta_{zeta:.1f}",
        title=f"§5.1 step 0.4 rad, ω_n = 10 rad/s, ζ_d = {zeta:.1f}",
        spec=spec.with_changes({"run.duration_s": 2.0}),
    )


def _contact(name: str, title: str, controller: str) -> Experiment:
    spec = RunSpec(
        scene="torsional_wall",
        controller=controller,
        impedance=CONTACT_IMPEDANCE,
        feedback=CONTACT_GAINS,
        pd=PD_GAINS,
    )
    return Experiment(name, title, spec.with_changes({"run.duration_s": 3.0}))


EXPERIMENTS: tuple[Experiment, ...] = (
    *(_step(z) for z in STEP_DAMPING_RATIOS),
    _contact(
        "contact_cycloid",
        "§5.2 cycloid 0 → 0.3 rad in 1 s into the wall at 0.1 rad, impedance control",
        "impedance",
    ),
    _contact(
        "contact_cycloid_pd",
        "the same cycloid into the same wall under the plain PD servo (K_p 7, K_v 0.2)",
        "pd",
    ),
)
"""Every run of the reproduction, in order."""


def experiment(name: str) -> Experiment:
    """The experiment of this name."""
    for exp in EXPERIMENTS:
        if exp.name == name:
            return exp
    raise KeyError(name)


def spec_text(exp: Experiment) -> str:
    """The TOML file of an experiment: a title line, then the whole spec."""
    return f"# {exp.title}\n{exp.spec.to_toml()}"


def write_specs(folder: Path = SPECS_DIR) -> list[Path]:
    """Write every experiment's TOML file into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for exp in EXPERIMENTS:
        path = folder / f"{exp.name}.toml"
        path.write_text(spec_text(exp), encoding="utf-8")
        paths.append(path)
    return paths


def run_experiment(
    exp: Experiment,
    sinks: Sequence[Sink] = (),
    duration_s: float | None = None,
    model_changes: Mapping[str, float] | None = None,
) -> Result:
    """Run one experiment on the truth plant; ``duration_s`` shortens it (tests, previews),
    ``model_changes`` edits the controller's reduced model."""
    changes: dict[str, float] = {f"model.{k}": v for k, v in (model_changes or {}).items()}
    if duration_s is not None:
        changes["run.duration_s"] = duration_s
    with exp.spec.with_changes(changes).build() as sim:
        return sim.run(sinks)
