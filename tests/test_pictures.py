"""The README's pictures are made by the project (scripts/make_pictures.py): the script still
runs, at small size, and what it writes is pictures, not blank files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")  # the test extra carries it
from matplotlib import image as mpimg  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _vulkan() -> None:
    """The Rerun viewer's screenshot needs a Vulkan driver (Debian's mesa-vulkan-drivers); in
    CI (HYDROMJ_CI set by .ci/run) a missing one fails the test instead of skipping it."""
    icds = [Path(p) for p in ("/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d")]
    if any(folder.is_dir() and any(folder.glob("*.json")) for folder in icds):
        return
    why = "no Vulkan driver (Debian: apt-get install mesa-vulkan-drivers libvulkan1)"
    if os.environ.get("HYDROMJ_CI"):
        pytest.fail(f"CI must run the pictures' test: {why}")
    pytest.skip(why)


def test_the_pictures_script_runs_and_draws_pictures(tmp_path):
    _vulkan()
    out, maps = tmp_path / "pictures", tmp_path / "study"
    command = [sys.executable, str(ROOT / "scripts" / "make_pictures.py"), "--small"]
    done = subprocess.run(
        [*command, "--out", str(out), "--maps", str(maps)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    for name in ("strip_torsional_wall.png", "scenes.png", "rerun_torsional_wall.png"):
        picture = mpimg.imread(out / name)[..., :3]
        assert picture.shape[0] > 100 and picture.shape[1] > 300, name
        assert picture.std() > 0.05, f"{name} is blank"  # [0, 1] floats
    # The viewer's screenshot is the viewer's: its dark theme, and colour where it plots.
    shot = mpimg.imread(out / "rerun_torsional_wall.png")[..., :3]
    assert np.median(shot) < 0.2
    assert (np.ptp(shot, axis=2) > 0.3).mean() > 0.002
    assert len(list(maps.glob("*.png"))) == 12  # three metrics of each of the four maps
