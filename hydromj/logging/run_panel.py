"""The recording's Run panel: a run's metadata (scene, every parameter set, versions) as
Markdown tables a person reads, one per section, instead of a JSON dump; the run
description a run was built from (``spec``) stays JSON, to copy into ``--spec``."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

LONG_LIST = 8
"""A list longer than this shows its length and ends, not every value (waypoint tables)."""


def _value(value: Any) -> str:
    """One cell: numbers to 6 significant digits, lists compact, text escaped for a table."""
    if isinstance(value, bool) or value is None:
        text = str(value).lower() if isinstance(value, bool) else "—"
    elif isinstance(value, (int, float)):
        text = f"{value:.6g}" if math.isfinite(value) else str(value)
    elif isinstance(value, (list, tuple)):
        items = [_value(v) for v in value]
        if len(items) > LONG_LIST:
            items = [*items[:3], f"… {len(items)} values …", *items[-2:]]
        text = "[" + ", ".join(items) + "]"
    else:
        text = str(value)
    return text.replace("|", "\\|").replace("\n", " ")


def _rows(data: Mapping[str, Any], prefix: str = "") -> list[tuple[str, str]]:
    rows = []
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            rows += _rows(value, f"{name}.")
        else:
            rows.append((name, _value(value)))
    return rows


def _table(rows: list[tuple[str, str]]) -> str:
    lines = ["| parameter | value |", "|---|---|"]
    lines += [f"| {name} | {value} |" for name, value in rows]
    return "\n".join(lines)


def run_panel(metadata: Mapping[str, Any]) -> str:
    """The Markdown of the Run panel: the run's plain facts first, then a table per
    section, the versions in a line, and the run description as JSON."""
    facts = [(k, _value(v)) for k, v in metadata.items() if not isinstance(v, Mapping)]
    parts = ["## Run", _table(facts)] if facts else ["## Run"]
    for key, value in metadata.items():
        if isinstance(value, Mapping) and key not in ("spec", "versions"):
            parts += [f"### {key}", _table(_rows(value))]
    versions = metadata.get("versions")
    if isinstance(versions, Mapping):
        parts.append("Versions: " + ", ".join(f"{k} {v}" for k, v in versions.items()))
    spec = metadata.get("spec")
    if isinstance(spec, Mapping):
        parts += [
            "### The run description (`hydromj run --spec FILE`)",
            "```json\n" + json.dumps(spec, indent=2, default=str) + "\n```",
        ]
    return "\n\n".join(parts) + "\n"
