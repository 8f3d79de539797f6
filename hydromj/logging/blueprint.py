"""The viewer layout stored in every recording: views that mirror the paper's figures."""

from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb

from hydromj.logging.geometry import WORLD
from hydromj.logging.layout import join

PLOTS = (
    ("Angle: θ, θ_I, θ_d (Figs. 4, 8)", "joint"),
    ("Tracking error θ − θ_I (Fig. 5)", "tracking"),
    ("Valve current: total, i_ff, i_fb (Figs. 6, 10)", "current"),
    ("Chamber pressures P1, P2 [bar]", "pressure"),
    ("Load pressures P_L, P_LI [bar]", "load_pressure"),
    ("Contact torque τ_e (Fig. 9)", "torque"),
    ("The environment: its face's angle, whether it gave way", "environment"),
)
"""(title, entity below each run's prefix) of the elbow's time-series views: the one
vocabulary's groups (:mod:`hydromj.sim.machine_traces`)."""

CIRCUIT_PLOTS = (
    ("Positions: actual and reference [m, rad]", "position"),
    ("Chamber pressures [bar]", "pressure"),
    ("Valves: current [A], spool [1]", "valve"),
    ("Forces [N] and torques [N·m]", "force"),
    ("Valve flows into the chambers [L/min]", "flow"),
    ("Supply: pressure [bar], pump, relief, drawn flows [L/min]", "supply"),
    ("Energy: pump, relief, its leakage, valves, seals, work, stored [kJ]", "energy"),
    ("MuJoCo sensors (a force/torque sensor's [N], [N·m])", "sensor"),
)
"""The views of a run of a circuit model (:mod:`hydromj.sim.machine_run`)."""

JOINT_PLOTS = (
    ("Joints: desired, impedance, actual [rad]", "joint"),
    ("Tracking error θ − θ_I per joint [rad]", "tracking"),
    ("Load pressures: the feed-forward's reference and the vane's [bar]", "load_pressure"),
    ("Valve currents: feed-forward, feedback, applied [A]", "current"),
)
"""The views of the joints an impedance controller drives (the one vocabulary's ``joint/``,
``load_pressure/``, ``current/``: :mod:`hydromj.sim.machine_traces`)."""

CIRCUIT_IMPEDANCE_PLOTS = (
    *JOINT_PLOTS,
    ("The environment's torque on each joint (Fig. 9) [N·m]", "torque"),
    *CIRCUIT_PLOTS,
)
"""The views of a circuit with the paper's controller on some of its vanes."""

ARM_PLOTS = (
    ("Task point: desired, impedance, actual [m, rad]", "task/pose"),
    ("Wrench on the tool from outside; the force asked [N, N·m]", "task/force"),
    *JOINT_PLOTS,
    ("Chamber pressures [bar]", "pressure"),
    ("Supply: pressure [bar], pump, relief, drawn flows [L/min]", "supply"),
    ("Wrist force/torque sensor [N, N·m]", "sensor"),
)
"""The views of a run of an arm under its impedance controller (:mod:`hydromj.sim.arm_run`)."""

LEGEND_CORNERS = {
    "joint": "LeftTop",
    "tracking": "RightTop",
    "current": "RightTop",
    "pressure": "RightBottom",
    "load_pressure": "RightBottom",
    "torque": "RightTop",
}
"""Where each view's legend sits: the corner the paper's runs leave emptiest (the angle's
curves rise from the bottom left and settle on the right, the torque settles low; the
currents and the pressures keep to a band), so the legend covers as little of the curves as
Rerun's corners allow. A view not named here puts it where Rerun does."""

VIEWS = {
    "elbow": PLOTS,
    "circuit": CIRCUIT_PLOTS,
    "circuit_impedance": CIRCUIT_IMPEDANCE_PLOTS,
    "arm": ARM_PLOTS,
}
"""The views of each run's recording by the name a run gives (its ``recording_views``)."""


def views(plots: str | Sequence[tuple[str, str]]) -> Sequence[tuple[str, str]]:
    """``plots`` as (title, entity) pairs: given so, or by a run's name for them
    (:data:`VIEWS`)."""
    if not isinstance(plots, str):
        return plots
    if plots not in VIEWS:
        raise ValueError(f"plots {plots!r} unknown; known: {', '.join(VIEWS)}")
    return VIEWS[plots]


VIDEO = "video"
"""The entity of a run's rendered video (:mod:`hydromj.logging.video`)."""


def _legend(entity: str) -> rrb.PlotLegend | None:
    corner = LEGEND_CORNERS.get(entity)
    if corner is None:
        return None
    return rrb.PlotLegend(corner=getattr(rrb.components.Corner2D, corner), visible=True)


def blueprint(
    prefixes: Sequence[str] = ("",),
    plots: Sequence[tuple[str, str]] = PLOTS,
    video: bool = False,
    eye: tuple[Sequence[float], Sequence[float], Sequence[float]] | None = None,
) -> rrb.Blueprint:
    """Time series for each quantity (every run overlaid) beside the 3D view of every run
    (and, ``video``, the rendered video above it). ``eye``: the 3D view's camera, its
    position, the point it looks at and its up direction [m] (the scene camera's:
    :func:`~hydromj.logging.geometry.camera_eye`); None: Rerun's own."""
    plots = [
        rrb.TimeSeriesView(
            name=title,
            origin="/",
            contents=[f"+ /{join(p, entity)}/**" for p in prefixes],
            plot_legend=_legend(entity),
        )
        for title, entity in plots
    ]
    controls = None
    if eye is not None:
        position, target, up = eye
        controls = rrb.EyeControls3D(
            position=list(position), look_target=list(target), eye_up=list(up)
        )
    scene = rrb.Spatial3DView(
        name="3D: the model and its environment",
        origin="/",
        contents=[f"+ /{join(p, WORLD)}/**" for p in prefixes],
        eye_controls=controls,
    )
    videos = [
        rrb.Spatial2DView(name=f"Video {p or 'of the run'}", origin=f"/{join(p, VIDEO)}")
        for p in prefixes
        if video
    ]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Grid(*plots, grid_columns=2),  # wide plots: a legend covers less of them
            rrb.Vertical(
                *videos,
                scene,
                rrb.TextDocumentView(
                    name="Run", origin="/", contents=[f"+ /{join(p, 'run')}/**" for p in prefixes]
                ),
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=False,
    )
