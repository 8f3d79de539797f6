"""The versions a run ran on: hydromj's and those of the dependencies whose last bits move
its numbers. One source for ``hydromj --version``, the recordings' metadata, the paper's
``results.json`` and the scripts' reports."""

from __future__ import annotations

import platform
from importlib import metadata

__version__ = "0.1.0"
"""hydromj's version, the package's ``hydromj.__version__`` (pyproject.toml says the same: a
test reads both)."""

DEPENDENCIES = ("mujoco", "numpy", "scipy", "numba", "rerun-sdk")
"""The distributions whose versions are reported (the numerics and the recording format)."""


def versions() -> dict[str, str]:
    """``{name: version}`` for hydromj, Python and :data:`DEPENDENCIES` (``"missing"`` for a
    distribution that is not installed)."""
    found = {"hydromj": __version__, "python": platform.python_version()}
    for name in DEPENDENCIES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "missing"
    return found


def versions_line() -> str:
    """The versions in one line: ``hydromj 0.1.0, python 3.11.7, mujoco 4.2.0, ...``."""
    return ", ".join(f"{name} {version}" for name, version in versions().items())
