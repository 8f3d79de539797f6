"""Output paths: checked before a run starts, so no simulation is wasted on them."""

from __future__ import annotations

from pathlib import Path

from hydromj.errors import OutputError


def check_writable(path: Path) -> Path:
    """Fail early, before a run, if ``path`` cannot be created; returns the path."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(
            f"cannot create folder {parent} for {path.name}: {exc.strerror}"
        ) from None
    if path.is_dir():
        raise OutputError(f"output path {path} is a folder, not a file")
    existed = path.exists()
    try:  # access() says yes to root everywhere; only opening the file tells
        with open(path, "ab"):
            pass
    except OSError as exc:
        raise OutputError(f"output path {path} is not writable: {exc.strerror}") from None
    if not existed:
        path.unlink()
    return path
