"""The paper's §5 experiments: definitions, metrics, figures and the reproduction report."""

from hydromj.paper.experiments import EXPERIMENTS, Experiment, run_experiment
from hydromj.paper.reproduce import reproduce

__all__ = ["EXPERIMENTS", "Experiment", "reproduce", "run_experiment"]
