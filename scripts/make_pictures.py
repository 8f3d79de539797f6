"""The README's pictures, made by the project from real runs: a strip of frames of the default
run, every shipped scene as its camera sees it, the Rerun viewer on the default run's
recording (headless, on Mesa's Vulkan), and the study's stability maps redrawn from its
tables.

    python scripts/make_pictures.py [--out docs/pictures] [--maps docs/study] [--small]

``--small`` (the test's): small frames, a 0.6 s run, a small viewer window.
"""

from __future__ import annotations

import os

from script_help import script_parser

import hydromj  # noqa: F401  (first, before mujoco: it picks the GL backend)

# isort: split

import socket
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import mujoco
import numpy as np

from hydromj.logging import RerunSink
from hydromj.logging.video import FrameRenderer, VideoSettings, pixel_of
from hydromj.model.camera import default_camera
from hydromj.sim.circuit_plant import CircuitPlant
from hydromj.sim.circuit_scene import load_circuit_scene
from hydromj.sim.scene import load_scene
from hydromj.spec import RunSpec
from hydromj.study.maps import draw_maps

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study_summary import MAPS, STUDY, rows  # the study's tables, one place

ROOT = Path(__file__).resolve().parents[1]
STRIP_TIMES_S = (0.0, 0.3, 0.45, 1.0, 3.0)
"""The default run's instants in the strip: hanging, rising, meeting the wall at θ_e, pressed
as the cycloid tops out, settled."""
ELBOW_SCENES = ("free_space", "torsional_wall", "spring_paddle", "swaying_pole", "brittle_roof")
CIRCUIT_SCENES = ("boom_ground", "arm_wall_press", "arm_table_wipe")
VIEWER_TIME_S = 1.0
"""Where the Rerun viewer's time cursor stands in its screenshot [s]."""


def _grid(images, titles, columns: int, path: Path, scale: float) -> Path:
    """The images in a grid of ``columns``, each under its title, at 100 px an inch."""
    rows_ = -(-len(images) // columns)
    height, width = images[0].shape[:2]
    lines = max(title.count("\n") + 1 for title in titles)
    fig, axes = plt.subplots(
        rows_,
        columns,
        figsize=(scale * columns * width / 100, rows_ * (scale * height / 100 + 0.3 * lines)),
        layout="constrained",
    )
    for ax in np.atleast_1d(axes).ravel():
        ax.axis("off")
    for ax, image, title in zip(np.atleast_1d(axes).ravel(), images, titles, strict=False):
        ax.imshow(image)
        ax.set_title(title, fontsize=9)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def strip(out: Path, size: tuple[int, int], duration_s: float) -> tuple[Path, Path]:
    """The default run (the paper's §5.2 contact) recorded, and its frames at
    :data:`STRIP_TIMES_S` through the scene's camera, each cropped around the link (the last
    tick at or before each time); the strip's path and the recording's."""
    spec = RunSpec().with_changes({"run.duration_s": str(duration_s)})
    rrd = Path(tempfile.mkdtemp()) / "torsional_wall.rrd"
    with spec.build() as sim:
        result = sim.run([RerunSink(rrd, model=sim.model)])
        model = sim.model
        qpos = np.column_stack([result[n] for n in sim.qpos_names])
        times = result["time_s"]
        wide = (2 * size[0], 2 * size[1])  # rendered twice as large, then cropped to size
        images, titles = [], []
        with FrameRenderer(model, VideoSettings(width_px=wide[0], height_px=wide[1])) as r:
            camera = default_camera(model)
            for t in STRIP_TIMES_S:
                if t > duration_s + 1e-9:
                    continue
                k = min(int(np.searchsorted(times, t + 1e-9)) - 1, len(times) - 1)
                k = max(k, 0)
                image = r.render(qpos[k])
                hinge = pixel_of(model, r.data, camera, r.data.xanchor[0], wide)
                tip = pixel_of(model, r.data, camera, r.data.geom("tip").xpos, wide)
                left, top = (0.5 * (hinge + tip) - 0.5 * np.array(size)).astype(int)
                left = min(max(left, 0), wide[0] - size[0])
                top = min(max(top, 0), wide[1] - size[1])
                images.append(image[top : top + size[1], left : left + size[0]])
                theta = result["theta_rad"][k]
                torque = round(-result["contact_torque_nm"][k], 2) + 0.0  # no "-0.00"
                titles.append(f"t = {t:.2f} s\nθ {theta:.3f} rad, on the wall {torque:.2f} N·m")
    path = _grid(images, titles, len(images), out / "strip_torsional_wall.png", 1.0)
    return path, rrd


def _start(name: str) -> tuple[mujoco.MjModel, np.ndarray]:
    if name in ELBOW_SCENES:
        model = load_scene(name).model
        return model, model.qpos0.copy()
    plant = CircuitPlant(load_circuit_scene(name))
    try:
        return plant.model, plant.data.qpos.copy()  # where its runs start
    finally:
        plant.close()


def scenes(out: Path, size: tuple[int, int]) -> Path:
    """Every shipped scene family at its start, through its ``scene`` camera."""
    images, titles = [], []
    for name in ELBOW_SCENES + CIRCUIT_SCENES:
        model, qpos = _start(name)
        with FrameRenderer(model, VideoSettings(width_px=size[0], height_px=size[1])) as r:
            images.append(r.render(qpos))
        titles.append(name)
    return _grid(images, titles, 4, out / "scenes.png", 1.0)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def viewer_screenshot(rrd: Path, out: Path, window: tuple[int, int]) -> Path:
    """The Rerun viewer, headless (Mesa's llvmpipe through Vulkan), on the recording ``rrd``
    with its stored blueprint, paused at :data:`VIEWER_TIME_S`."""
    import rerun as rr

    path = out / "rerun_torsional_wall.png"
    try:
        viewer = rr.Viewer.spawn(
            headless=True,
            port=_free_port(),
            hide_welcome_screen=True,
            extra_args=["--window-size", f"{window[0]}x{window[1]}"],
        )
    except Exception as exc:  # no Vulkan: say what to install
        raise SystemExit(
            f"the Rerun viewer did not start headless ({exc}); install Debian's "
            "mesa-vulkan-drivers and libvulkan1"
        ) from None
    try:
        viewer.open(str(rrd))
        deadline = time.monotonic() + 30.0
        while viewer.get_state().loading and time.monotonic() < deadline:
            time.sleep(0.2)
        viewer.set_time("sim_time", duration=VIEWER_TIME_S, play_state="paused")
        time.sleep(1.0)  # a few frames: the plots lay out, the 3D view draws
        viewer.save_screenshot(str(path))
    finally:
        viewer.quit()
    return path


def maps(folder: Path) -> list[Path]:
    """The study's maps, redrawn from its tables (``docs/study/NAME.csv``, written by its
    sweeps): ``NAME_<metric>.png`` each."""
    folder.mkdir(parents=True, exist_ok=True)
    drawn: list[Path] = []
    for name, (across, along) in MAPS.items():
        scene = "torsional_wall (robust variant)" if name.startswith("robust") else "torsional_wall"
        drawn += draw_maps(rows(name), across, along, folder, stem=name, scene=scene)
    return drawn


ICD_FOLDERS = ("/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d", "/usr/share/vulkan/icd.d")
"""Where the Vulkan loader looks for drivers' manifests (besides the XDG folders)."""


def vulkan_drivers() -> list[Path]:
    """The Vulkan drivers' manifests the loader would find: those ``VK_DRIVER_FILES`` (or
    the older ``VK_ICD_FILENAMES``) names where set, as the loader itself honours them, else
    every ``*.json`` in its folders."""
    named = os.environ.get("VK_DRIVER_FILES") or os.environ.get("VK_ICD_FILENAMES")
    if named:
        return [Path(p) for p in named.split(os.pathsep) if Path(p).is_file()]
    folders = [Path(f) for f in ICD_FOLDERS]
    for variable in ("XDG_CONFIG_DIRS", "XDG_DATA_DIRS"):
        folders += [
            Path(f) / "vulkan" / "icd.d" for f in os.environ.get(variable, "").split(":") if f
        ]
    return [path for folder in folders if folder.is_dir() for path in sorted(folder.glob("*.json"))]


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("--out", default=str(ROOT / "docs" / "pictures"))
    parser.add_argument("--maps", default=str(STUDY))
    parser.add_argument("--small", action="store_true", help="small and quick (the test's)")
    args = parser.parse_args()
    if not vulkan_drivers():  # the viewer's screenshot needs one: refuse before any picture
        raise SystemExit(
            "make_pictures: no Vulkan driver for the Rerun viewer's headless screenshot "
            "(Debian: apt-get install mesa-vulkan-drivers libvulkan1); nothing written"
        )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    size = (160, 120) if args.small else (480, 360)
    picture, rrd = strip(out, size, 0.6 if args.small else 3.0)
    print(f"written    {picture}")
    print(f"written    {scenes(out, size)}")
    shot = viewer_screenshot(rrd, out, (960, 540) if args.small else (1600, 900))
    print(f"written    {shot}")
    drawn = maps(Path(args.maps))
    print(f"written    {len(drawn)} maps into {args.maps}")


if __name__ == "__main__":
    main()
