"""The viewer layout stored in every recording: views that mirror the paper's figures."""

from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb

from hydromj.logging.geometry import WORLD
from hydromj.logging.layout import TRACKING_ERROR, join

PLOTS = (
    ("Angle: θ, θ_I, θ_d (Figs. 4, 8)", "joint/angle"),
    ("Tracking error θ − θ_I (Fig. 5)", TRACKING_ERROR.entity),
    ("Valve current: total, i_ff, i_fb (Figs. 6, 10)", "valve/current"),
    ("Pressures P1, P2, P_L, P_LI", "actuator/pressure"),
    ("Contact torque τ_e (Fig. 9)", "environment"),
)
"""(title, entity below each run's prefix) of the time-series views."""


def blueprint(prefixes: Sequence[str] = ("",)) -> rrb.Blueprint:
    """Time series for each quantity (every run overlaid) beside the 3D view of every run."""
    plots = [
        rrb.TimeSeriesView(
            name=title,
            origin="/",
            contents=[f"+ /{join(p, entity)}/**" for p in prefixes],
        )
        for title, entity in PLOTS
    ]
    scene = rrb.Spatial3DView(
        name="3D: link, vane, environment",
        origin="/",
        contents=[f"+ /{join(p, WORLD)}/**" for p in prefixes],
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Grid(*plots),
            rrb.Vertical(
                scene,
                rrb.TextDocumentView(
                    name="Run", origin="/", contents=[f"+ /{join(p, 'run')}/**" for p in prefixes]
                ),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=False,
    )
