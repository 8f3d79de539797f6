"""Draw a picture of a recording without the Rerun viewer (which needs a display): the
blueprint's time-series views from the ``.rrd``'s own data, and its 3D content seen from the
side (−y) at a few instants, from the recorded shapes and body poses.

    python scripts/render_recording.py RUN.rrd OUT.png [--times 0.3,0.6,2.5]

Any machine's recording: the elbow's views (angle, tracking error, current, pressures,
contact torque), a circuit's (positions, pressures, valves, forces, flows, supply, energy,
sensors) or an arm's (task pose and wrench, joints, load pressures, currents, pressures,
supply, sensor), whichever the recording holds, in its display units. A recording that
holds none of them is refused in one line.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
from script_help import script_parser

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from hydromj.logging.blueprint import ARM_PLOTS, CIRCUIT_IMPEDANCE_PLOTS, CIRCUIT_PLOTS, PLOTS
from hydromj.logging.readback import read_rrd


def _outline(kind: str, shape: dict) -> np.ndarray:
    """Points on a shape's surface in its entity frame."""
    first = lambda key: np.asarray(shape[key][0][0], dtype=float)  # noqa: E731
    circle = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    if kind == "Boxes3D":
        half = first("Boxes3D:half_sizes")
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
        return _place(corners, shape, "Boxes3D:centers", "Boxes3D:quaternions")
    if kind == "Ellipsoids3D":
        half = first("Ellipsoids3D:half_sizes")
        u, v = np.meshgrid(circle, np.linspace(0, np.pi, 12))
        unit = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], -1)
        return _place(
            unit.reshape(-1, 3) * half, shape, "Ellipsoids3D:centers", "Ellipsoids3D:quaternions"
        )
    if kind == "Capsules3D":
        r, length = shape["Capsules3D:radii"][0][0], shape["Capsules3D:lengths"][0][0]
        u, v = np.meshgrid(circle, np.linspace(0, np.pi, 12))
        ball = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], -1) * r
        ball = ball.reshape(-1, 3)
        points = np.vstack([ball, ball + np.array([0.0, 0.0, length])])
        return _place(points, shape, "Capsules3D:translations", "Capsules3D:quaternions")
    if kind == "Cylinders3D":
        r, length = shape["Cylinders3D:radii"][0][0], shape["Cylinders3D:lengths"][0][0]
        rim = np.stack([np.cos(circle) * r, np.sin(circle) * r, np.zeros_like(circle)], -1)
        points = np.vstack([rim - [0, 0, length / 2], rim + np.array([0.0, 0.0, length / 2])])
        return _place(points, shape, "Cylinders3D:centers", "Cylinders3D:quaternions")
    return np.empty((0, 3))


def _place(points: np.ndarray, shape: dict, centre_key: str, quat_key: str) -> np.ndarray:
    quat = shape.get(quat_key, [[[0, 0, 0, 1]]])[0][0]
    centre = shape.get(centre_key, [[[0, 0, 0]]])[0][0]
    return Rotation.from_quat(quat).apply(points) + np.asarray(centre)


def _pose_at(entry: dict, time_s: float) -> tuple[np.ndarray, np.ndarray]:
    k = int(np.clip(np.searchsorted(entry["time_s"], time_s), 0, len(entry["time_s"]) - 1))
    return entry["Transform3D:translation"][k], entry["Transform3D:quaternion"][k]


def side_view(ax, recording: dict, time_s: float, alpha: float) -> np.ndarray:
    """Every shape of the recording, posed at ``time_s``, projected on the x-z plane; the
    projected points (for the axes' limits)."""
    drawn = [np.empty((0, 2))]
    for entity, entry in recording.items():
        if "/world/" not in entity or not entry.get("static"):
            continue
        kinds = {name.split(":")[0] for name in entry["static"]}
        for kind in kinds & {"Boxes3D", "Ellipsoids3D", "Capsules3D", "Cylinders3D"}:
            points = _outline(kind, entry["static"])
            body = entity.rsplit("/", 1)[0]
            if body in recording and "Transform3D:quaternion" in recording[body]:
                translation, quat = _pose_at(recording[body], time_s)
                points = Rotation.from_quat(quat).apply(points) + translation
            colour = np.asarray(entry["static"][f"{kind}:colors"][0][0], dtype=np.uint32)
            rgba = [(int(colour) >> s & 255) / 255 for s in (24, 16, 8, 0)]
            xz = points[:, [0, 2]]
            hull = ConvexHull(xz)
            ax.fill(*xz[hull.vertices].T, color=rgba[:3], alpha=alpha * rgba[3], lw=0)
            drawn.append(xz)
    return np.vstack(drawn)


MACHINES = (
    ("an arm's", ARM_PLOTS, ("/task/pose",)),
    (
        "a circuit's with the paper's controller on a vane",
        CIRCUIT_IMPEDANCE_PLOTS,
        ("/position/", "/joint/"),
    ),
    ("a circuit's", CIRCUIT_PLOTS, ("/position/",)),
    ("an elbow's", PLOTS, ("/joint/",)),
)
"""Each machine's views and the entities only its recordings hold, each one's first (an
arm's recording holds a circuit's entities too, a circuit's and an arm's an elbow's
``joint/``)."""
MAX_LEGEND = 8
"""Series in a view beyond which its legend is left out (a model's sensors, say)."""


def views_of(recording: dict) -> tuple[str, tuple]:
    """Which machine's recording it is and the views to draw."""
    for name, plots, markers in MACHINES:
        if all(any(path.startswith(m) for path in recording) for m in markers):
            return name, plots
    raise SystemExit(
        "render_recording: the recording holds none of an elbow's, a circuit's or an arm's "
        "views (joint/, position/, task/pose)"
    )


def _series(recording: dict, entity: str):
    """The scalar series under ``/entity``, by path."""
    for path, entry in sorted(recording.items()):
        if path.startswith(f"/{entity}") and "Scalars:scalars" in entry:
            yield path, entry


def draw_view(ax, recording: dict, title: str, entity: str) -> None:
    """One time-series view: every scalar series under ``/entity`` as the recording holds it
    (in the units every output shows: pressures in bar), its numbers written whole (no
    offset or exponent over the axis), its legend beside the plot, off the curves."""
    count = 0
    for path, entry in _series(recording, entity):
        label = entry["static"].get("SeriesLines:names", [[path]])[0][0]
        ax.plot(entry["time_s"], entry["Scalars:scalars"][:, 0], label=label, lw=1)
        count += 1
    ax.set_title(title, fontsize=9)
    ax.ticklabel_format(axis="y", style="plain", useOffset=False)
    if 0 < count <= MAX_LEGEND:
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    ax.grid(alpha=0.3)
    ax.set_xlabel("simulated time [s]", fontsize=8)


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("rrd")
    parser.add_argument("png")
    parser.add_argument("--times", default="0.3,0.6,2.5", help="instants of the side view [s]")
    args = parser.parse_args()
    try:
        recording = read_rrd(args.rrd)
    except Exception as exc:  # rerun's reader: a missing, truncated or foreign file
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SystemExit(
            f"render_recording: {args.rrd} is not a readable recording ({first})"
        ) from None
    machine, plots = views_of(recording)
    plots = [(title, e) for title, e in plots if any(_series(recording, e))]  # none empty
    rows = (len(plots) + 1) // 2
    fig = plt.figure(figsize=(16, 2.4 * rows + 1))
    grid = fig.add_gridspec(rows, 3)
    for n, (title, entity) in enumerate(plots):
        draw_view(fig.add_subplot(grid[n // 2, n % 2]), recording, title, entity)
    ax = fig.add_subplot(grid[:, 2])
    times = [float(t) for t in args.times.split(",")]
    points = [
        side_view(ax, recording, t, alpha=0.25 + 0.75 * (i + 1) / len(times))
        for i, t in enumerate(times)
    ]
    shown = np.vstack(points)
    ax.set_aspect("equal")
    ax.set_title(f"3D seen from −y at t = {', '.join(f'{t:g}' for t in times)} s", fontsize=9)
    if len(shown):
        low, high = shown.min(axis=0), shown.max(axis=0)
        margin = 0.05 * max(high - low)
        ax.set_xlim(low[0] - margin, high[0] + margin)
        ax.set_ylim(low[1] - margin, high[1] + margin)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    scene = Path(args.rrd).stem  # a run's recording is named after its scene
    fig.suptitle(f"{scene}: {machine} run, drawn from its recording's data", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.png, dpi=100)


if __name__ == "__main__":
    main()
