"""TOML and JSON text of run descriptions, any machine's: a value written so it reads back
exactly (floats as their shortest exact repr), a field's comment from its
:func:`~hydromj.params.param` metadata (unit, allowed range, source), nested tables, and
the parses with their errors named as a run description's."""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from hydromj.errors import ParameterError
from hydromj.params import field_info

Comment = Callable[[tuple[str, ...], str], str]
"""``(table path, field name) -> "  # ..."`` (or ``""``): a value's comment."""


def toml_value(value: Any) -> str:
    """One TOML value: a bool, a float (exact), a string, or an array of those."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        if not math.isfinite(value):
            raise ParameterError(f"cannot write the non-finite value {value!r}")
        return repr(float(value))
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return json.dumps(str(value))  # a TOML basic string: JSON's escapes are TOML's


def field_comment(cls: type | None, name: str, source: bool = True) -> str:
    """The comment of field ``name`` of a parameter class: ``[unit] in range: source``
    (without the source where it speaks of another machine's default)."""
    info = field_info(cls).get(name) if cls is not None else None
    if info is None:
        return ""
    if info.is_flag:
        return f"  # {info.source}"
    said = f": {info.source}" if source else ""
    return f"  # [{info.unit}] in {info.allowed}{said}"


def _key(name: str) -> str:
    """A bare TOML key where it may be one, else quoted."""
    bare = name and all(c.isalnum() or c in "_-" for c in name)
    return name if bare else json.dumps(name)


def toml_tables(
    data: Mapping[str, Any], comment: Comment, header: tuple[str, ...] = ()
) -> list[str]:
    """The lines of ``data`` as TOML: its plain values, then each sub-mapping as a table
    ``[a.b]`` (a ``None`` value is left out: TOML has none; the reader takes the default).
    An empty mapping is written as its table header alone, so the file shows it."""
    lines = []
    path = ".".join(_key(h) for h in header)
    plain = {k: v for k, v in data.items() if not isinstance(v, Mapping) and v is not None}
    tables = {k: v for k, v in data.items() if isinstance(v, Mapping)}
    if header and (plain or not tables):
        lines += ["", f"[{path}]"]
    for name, value in plain.items():
        lines.append(f"{_key(name)} = {toml_value(value)}{comment(header, name)}")
    for name, table in tables.items():
        lines += toml_tables(table, comment, (*header, name))
    return lines


def parse_toml(text: str) -> dict[str, Any]:
    """A run description's TOML text as data; a parse error named as one."""
    try:
        return tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError) as exc:  # a 5000-digit integer too
        raise ParameterError(f"not valid TOML: {exc}") from None
    except RecursionError:
        raise ParameterError("not a run description: nested too deeply") from None


def parse_json(text: str) -> Any:
    """A run description's JSON text as data; a parse error named as one."""
    try:
        data = json.loads(text)
    except ValueError as exc:  # malformed, or a 5000-digit integer
        raise ParameterError(f"not a JSON run description: {exc}") from None
    except RecursionError:
        raise ParameterError("not a JSON run description: nested too deeply") from None
    if not isinstance(data, Mapping):
        raise ParameterError("a JSON run description is an object of groups")
    return data


def read_description(path: Path) -> str:
    """A run description file's text; an unreadable or non-UTF-8 file named as one."""
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"cannot read run description {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ParameterError(f"run description {path} is not UTF-8 text") from None
