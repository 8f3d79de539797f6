"""Where the shipped MJCF lives: ``scenes/`` and ``models/``.

In the repository they sit at the top level; a wheel carries them inside the package
(``hydromj/scenes``, ``hydromj/models``: see ``pyproject.toml``), found through
``importlib.resources``. Scenes include models by the relative path ``../models/...``, which
holds in both layouts.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def _shipped(name: str) -> Path:
    installed = Path(str(resources.files("hydromj").joinpath(name)))
    if installed.is_dir():
        return installed
    return Path(__file__).resolve().parents[1] / name  # a checkout (editable install)


SCENES_DIR = _shipped("scenes")
"""The built-in scenes."""
MODELS_DIR = _shipped("models")
"""The built-in models (robots with their hydraulic actuators)."""
