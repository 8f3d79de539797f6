"""Maps of a two-field grid sweep: the plant's result in cells, eq. 18's and the full-loop
rule's boundaries drawn over it (PNG, matplotlib)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hydromj.display import parameter_label, scale
from hydromj.study.points import Sweep

MAPPED = (
    ("oscillating", "does the plant settle?"),
    ("settled_torque_error", "settled torque against eq. 19's, relative error [1]"),
    ("saturated_fraction", "share of ticks the current saturated [1]"),
)
CIRCUIT_MAPPED = (
    ("max_tracking_error", "largest tracking error [m or rad]"),
    ("supply_sag_pa", "supply sag [bar]"),
    ("saturated_fraction", "share of ticks a valve saturated [1]"),
)
"""What a circuit scene's sweep maps (no design-rule boundaries: the rules are the elbow's)."""
ARM_MAPPED = (
    ("oscillating", "does the pressing force settle?"),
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


YES_NO = {"oscillating"}
"""Metrics that are a yes or a no: drawn in two colours with a legend, not a colour bar."""
YES_NO_COLOURS = ("#4c9f70", "#d1495b")
"""Settled (0) and oscillating (1)."""


def _boundary(ax, xs, ys, values: np.ndarray, style: dict, label: str) -> Any:
    """The 0.5 contour of a 0/1 field (where a rule's verdict changes) and its legend handle;
    None where the verdict does not change over the map."""
    from matplotlib.lines import Line2D

    if np.all(np.isnan(values)) or np.nanmin(values) == np.nanmax(values):
        return None
    ax.contour(xs, ys, values, levels=[0.5], **style)
    return Line2D(
        [],
        [],
        color=style["colors"],
        linewidth=style["linewidths"],
        linestyle=style["linestyles"],
        label=label,
    )


BOUNDARIES = (
    (
        "settles",
        {"colors": "black", "linewidths": 3.5, "linestyles": "solid"},
        "full loop: settles | rings",
    ),
    (
        "stable",
        {"colors": "orange", "linewidths": 2.5, "linestyles": "solid"},
        "full loop: stable | unstable",
    ),
    (
        "eq18",
        {"colors": "#1f4e9e", "linewidths": 1.8, "linestyles": "dashed"},
        "eq. 18: holds | fails",
    ),
)
"""The rules' lines, widest first so a narrower one drawn on top stays visible where two
coincide: the full loop's verdicts, then eq. 18's dashes over them."""


def write_maps(sweep: Sweep, rows: list[dict[str, Any]], folder: Path) -> list[Path]:
    """One PNG per mapped metric for a sweep of exactly two grids (no Monte Carlo):
    ``folder/map_<metric>.png``; none otherwise, or without matplotlib."""
    if len(sweep.grids) != 2 or sweep.samples:
        return []
    (x, _), (y, _) = sweep.grids
    return draw_maps(rows, x, y, folder, scene=Path(str(sweep.base.scene)).stem)


def draw_maps(
    rows: list[dict[str, Any]],
    x: str,
    y: str,
    folder: Path,
    stem: str = "map",
    scene: str = "",
) -> list[Path]:
    """The maps of a two-field grid's table ``rows`` (swept fields ``x`` and ``y``) of
    ``scene``: ``folder/<stem>_<metric>.png`` each (none without matplotlib, or for fields
    that are not numbers). Axes in words with their units, a yes/no metric in two colours,
    the rules' lines and the legend beside the map, not on it."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.colors import ListedColormap
        from matplotlib.patches import Patch
        from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter
    except ImportError:
        return []
    xs = sorted({row[x] for row in rows})
    ys = sorted({row[y] for row in rows})
    if any(isinstance(v, str) for v in xs + ys):
        return []
    (x_label, x_scale), (y_label, y_scale) = parameter_label(x), parameter_label(y)
    shown_xs, shown_ys = [v * x_scale for v in xs], [v * y_scale for v in ys]
    paths = []
    arm = bool(rows) and "pressing_force_n" in rows[0]
    circuit = not arm and bool(rows) and "supply_sag_pa" in rows[0]
    verdicts = {
        "eq18": _grid(rows, x, y, "eq18_holds", xs, ys),
        "settles": _grid(rows, x, y, "rule_smooth" if arm else "full_loop_settles", xs, ys),
        "stable": _grid(rows, x, y, "rule_stable" if arm else "full_loop_stable", xs, ys),
    }
    mapped = ARM_MAPPED if arm else CIRCUIT_MAPPED if circuit else MAPPED
    for name, title in mapped:
        values = _grid(rows, x, y, name, xs, ys)
        if name.endswith("_pa"):  # a pressure: shown in bar, as everywhere
            values = values * scale("pressure")
        fig, ax = plt.subplots(figsize=(8.4, 4.8), layout="constrained")
        handles = []
        if name in YES_NO:
            colours = ListedColormap(YES_NO_COLOURS)
            ax.pcolormesh(
                shown_xs, shown_ys, values, shading="nearest", cmap=colours, vmin=0, vmax=1
            )
            handles += [
                Patch(color=YES_NO_COLOURS[0], label="plant settles"),
                Patch(color=YES_NO_COLOURS[1], label="plant oscillates"),
            ]
            if np.isnan(values).any():
                handles.append(Patch(color="white", label="run failed", ec="grey"))
        else:
            mesh = ax.pcolormesh(shown_xs, shown_ys, values, shading="nearest", cmap="viridis")
            fig.colorbar(mesh, ax=ax, label=title, location="left", pad=0.12)
        for key, style, label in BOUNDARIES:
            handle = _boundary(ax, shown_xs, shown_ys, verdicts[key], style, label)
            handles += [handle] if handle is not None else []
        where = f"{scene}: " if scene else ""
        ax.set(xlabel=x_label, ylabel=y_label, title=f"{where}{title} ({len(rows)} runs)")
        for set_scale, axis, values_shown in (
            (ax.set_xscale, ax.xaxis, shown_xs),
            (ax.set_yscale, ax.yaxis, shown_ys),
        ):
            if all(v > 0 for v in values_shown) and max(values_shown) / min(values_shown) >= 5:
                set_scale("log")  # ticks at 1, 2, 5 of each decade, written 20, not 2 × 10^1
                axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
                axis.set_major_formatter(ScalarFormatter())
                axis.set_minor_formatter(NullFormatter())
        if handles:
            ax.set_facecolor("#eeeeee")
            fig.legend(handles=handles, loc="outside right center", fontsize=8)
        path = folder / f"{stem}_{name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
