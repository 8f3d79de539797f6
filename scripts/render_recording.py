"""Draw a picture of a recording without the Rerun viewer (which needs a display): the
blueprint's time-series views from the ``.rrd``'s own data, and its 3D content seen from the
side (−y) at a few instants, from the recorded shapes and body poses.

    python scripts/render_recording.py RUN.rrd OUT.png [--times 0.3,0.6,2.5]

It draws an elbow's recording; one of a circuit or an arm (no elbow plots) is refused.
"""

from __future__ import annotations

import matplotlib
from script_help import script_parser

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from hydromj.logging.blueprint import PLOTS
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


def side_view(ax, recording: dict, time_s: float, alpha: float) -> None:
    """Every shape of the recording, posed at ``time_s``, projected on the x-z plane."""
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


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("rrd")
    parser.add_argument("png")
    parser.add_argument("--times", default="0.3,0.6,2.5", help="instants of the side view [s]")
    args = parser.parse_args()
    recording = read_rrd(args.rrd)
    drawn = [e for _, e in PLOTS if any(path.startswith(f"/{e}") for path in recording)]
    if not drawn:  # a circuit's or an arm's recording: its entities are per actuator
        raise SystemExit(
            f"render_recording: {args.rrd} holds none of the elbow's plots "
            f"({', '.join(e for _, e in PLOTS)}): a circuit or arm run; open it with "
            f"`rerun {args.rrd}`"
        )
    fig = plt.figure(figsize=(13, 7))
    grid = fig.add_gridspec(3, 3)
    for n, (title, entity) in enumerate(PLOTS):
        ax = fig.add_subplot(grid[n // 2, n % 2])
        for path, entry in sorted(recording.items()):
            if path.startswith(f"/{entity}") and "Scalars:scalars" in entry:
                label = entry["static"].get("SeriesLines:names", [[path]])[0][0]
                ax.plot(entry["time_s"], entry["Scalars:scalars"][:, 0], label=label, lw=1)
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        ax.set_xlabel("sim_time [s]", fontsize=8)
    ax = fig.add_subplot(grid[:, 2])
    times = [float(t) for t in args.times.split(",")]
    for i, t in enumerate(times):
        side_view(ax, recording, t, alpha=0.25 + 0.75 * (i + 1) / len(times))
    ax.set_aspect("equal")
    ax.set_title(f"3D seen from −y at t = {', '.join(f'{t:g}' for t in times)} s", fontsize=9)
    ax.set_xlim(-0.6, 0.25)
    ax.set_ylim(-0.65, 0.15)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    fig.suptitle(f"{args.rrd.rsplit('/', 1)[-1]}, drawn from the recording's own data", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.png, dpi=100)


if __name__ == "__main__":
    main()
