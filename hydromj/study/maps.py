"""Maps of a two-field grid sweep: the plant's result in cells, eq. 18's and the full-loop
rule's boundaries drawn over it (PNG, matplotlib)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hydromj.study.points import Sweep

MAPPED = (
    ("oscillating", "plant: oscillating (1) / settled (0)"),
    ("settled_torque_error", "settled torque error vs eq. 19 [1]"),
    ("saturated_fraction", "share of ticks saturated [1]"),
)
CIRCUIT_MAPPED = (
    ("max_tracking_error", "largest tracking error [m or rad]"),
    ("supply_sag_pa", "supply sag [Pa]"),
    ("saturated_fraction", "share of ticks a valve saturated [1]"),
)
"""What a circuit scene's sweep maps (no design-rule boundaries: the rules are the elbow's)."""
ARM_MAPPED = (
    ("oscillating", "plant: pressing force oscillating (1) / settled (0)"),
    ("pressing_ripple_n", "pressing force's ripple [N]"),
    ("max_path_error_m", "largest path error of the task point [m]"),
)
"""What an arm's sweep maps, the arm's design rule's boundaries drawn over it."""


def _grid(rows: list[dict[str, Any]], x: str, y: str, name: str, xs, ys) -> np.ndarray:
    values = np.full((len(ys), len(xs)), np.nan)
    for row in rows:
        value = row.get(name)
        if value is None:
            continue
        i, j = ys.index(row[y]), xs.index(row[x])
        values[i, j] = float(value)
    return values


def _boundary(ax, xs, ys, values: np.ndarray, colour: str, style: str, label: str) -> None:
    """The 0.5 contour of a 0/1 field: where a rule's verdict changes."""
    if np.all(np.isnan(values)) or np.nanmin(values) == np.nanmax(values):
        return
    ax.contour(xs, ys, values, levels=[0.5], colors=colour, linewidths=2, linestyles=style)
    ax.plot([], [], color=colour, linewidth=2, linestyle=style, label=label)  # for the legend


def write_maps(sweep: Sweep, rows: list[dict[str, Any]], folder: Path) -> list[Path]:
    """One PNG per mapped metric for a sweep of exactly two grids (no Monte Carlo):
    ``folder/map_<metric>.png``; none otherwise, or without matplotlib."""
    if len(sweep.grids) != 2 or sweep.samples:
        return []
    (x, _), (y, _) = sweep.grids
    return draw_maps(rows, x, y, folder)


def draw_maps(
    rows: list[dict[str, Any]], x: str, y: str, folder: Path, stem: str = "map"
) -> list[Path]:
    """The maps of a two-field grid's table ``rows`` (swept fields ``x`` and ``y``):
    ``folder/<stem>_<metric>.png`` each (none without matplotlib, or for fields that are
    not numbers)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    xs = sorted({row[x] for row in rows})
    ys = sorted({row[y] for row in rows})
    if any(isinstance(v, str) for v in xs + ys):
        return []
    paths = []
    arm = bool(rows) and "pressing_force_n" in rows[0]
    circuit = not arm and bool(rows) and "supply_sag_pa" in rows[0]
    eq18 = _grid(rows, x, y, "eq18_holds", xs, ys)
    settles = _grid(rows, x, y, "rule_smooth" if arm else "full_loop_settles", xs, ys)
    stable = _grid(rows, x, y, "rule_stable" if arm else "full_loop_stable", xs, ys)
    mapped = ARM_MAPPED if arm else CIRCUIT_MAPPED if circuit else MAPPED
    for name, title in mapped:
        values = _grid(rows, x, y, name, xs, ys)
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        mesh = ax.pcolormesh(xs, ys, values, shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=title)
        _boundary(ax, xs, ys, eq18, "magenta", "dashed", "eq. 18 holds / fails")
        _boundary(ax, xs, ys, settles, "red", "solid", "full loop: settles / rings")
        _boundary(ax, xs, ys, stable, "orange", "solid", "full loop: stable / unstable")
        ax.set(xlabel=x, ylabel=y, title=f"{title}\n{len(rows)} runs")
        if all(v > 0 for v in xs) and max(xs) / min(xs) >= 5:
            ax.set_xscale("log")
        if all(v > 0 for v in ys) and max(ys) / min(ys) >= 5:
            ax.set_yscale("log")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="lower left", fontsize=8, framealpha=0.7)
        fig.tight_layout()
        path = folder / f"{stem}_{name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
