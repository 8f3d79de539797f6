"""Studies over many runs: sweep points (grids, Monte Carlo), per-run metrics, a resumable
store keyed by the run description, execution in process or on Dask, maps."""

from hydromj.study.metrics import METRICS, run_metrics
from hydromj.study.points import Sweep, parse_grid, parse_vary
from hydromj.study.sweep import run_sweep

__all__ = ["METRICS", "Sweep", "parse_grid", "parse_vary", "run_metrics", "run_sweep"]
