"""The scenes shipped in ``scenes/``, and a scene's name or path made a file."""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from pathlib import Path

from hydromj.errors import SceneError, did_you_mean
from hydromj.model.mjcf import is_circuit_scene
from hydromj.resources import SCENES_DIR


@dataclasses.dataclass(frozen=True)
class SceneInfo:
    """A built-in scene: its name, file, one-line description and kind (``"elbow"``: the
    impedance-controlled elbow; ``"circuit"``: a model with a hydraulic circuit)."""

    name: str
    path: Path
    description: str
    kind: str = "elbow"


def _description(path: Path) -> str:
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        return "(malformed XML)"
    for text in root.iter("text"):
        if text.get("name") == "hydromj:description":
            return text.get("data", "")
    return ""


def builtin_scenes(kind: str | None = None) -> list[SceneInfo]:
    """The scenes shipped in ``scenes/``, sorted by name (of one ``kind`` if given)."""
    found = [
        SceneInfo(p.stem, p, _description(p), "circuit" if is_circuit_scene(p) else "elbow")
        for p in sorted(SCENES_DIR.glob("*.xml"))
    ]
    return [s for s in found if kind is None or s.kind == kind]


def resolve_scene(name_or_path: str | Path) -> Path:
    """A built-in scene name or a path to an MJCF file -> an existing file path."""
    candidate = Path(name_or_path)
    if candidate.suffix == "" and (SCENES_DIR / f"{candidate}.xml").is_file():
        return SCENES_DIR / f"{candidate}.xml"
    if candidate.is_file():
        return candidate.resolve()
    names = [s.name for s in builtin_scenes()]
    raise SceneError(
        f"scene {str(name_or_path)!r} not found: not a file, nor a built-in; "
        f"{did_you_mean(str(name_or_path), names)}built-in: {', '.join(names)}"
    )
