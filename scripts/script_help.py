"""What every script shares: its parser, whose help is the script's whole docstring (not its
first line, which stops mid-sentence) and whose ``--help`` runs nothing; the machine and
versions its numbers were measured on; a line on stderr per part of a long script; the table
it ends with."""

from __future__ import annotations

import argparse
import numbers
import os
import platform
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


def script_parser(doc: str | None) -> argparse.ArgumentParser:
    """An argument parser for a script whose module docstring is ``doc``: ``--help`` prints
    that docstring whole, as written, then the options."""
    return argparse.ArgumentParser(
        description=(doc or "").strip(), formatter_class=argparse.RawDescriptionHelpFormatter
    )


def same_files(texts: Mapping[str, str], committed: Path) -> int:
    """Compare each ``{file name: text}`` of ``texts`` with its namesake in ``committed``:
    prints each that differs, returns 0 when none does, else 1 (writes nothing)."""
    differing = [
        name
        for name, text in texts.items()
        if not (committed / name).is_file()
        or (committed / name).read_text(encoding="utf-8") != text
    ]
    for name in differing:
        print(f"{name}: differs from {committed / name}")
    if not differing:
        print(f"every file in {committed} is what its definition writes")
    return 1 if differing else 0


def cpu_name() -> str:
    """The processor's model name (Linux's ``/proc/cpuinfo``), else what Python knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict:
    """The machine a script measured on: CPU, cores, and the versions of hydromj, Python and
    the dependencies that move its numbers (:func:`hydromj.versions.versions`)."""
    from hydromj.versions import versions

    return {"cpu": cpu_name(), "cores": os.cpu_count(), **versions()}


def said(name: str, part: Callable[[], T]) -> T:
    """Run one part of a long script, saying on stderr what it runs and, when done, how long
    it took [s], so a run of minutes is never silent."""
    print(f"{name} ...", file=sys.stderr, flush=True)
    start = time.perf_counter()
    result = part()
    print(f"{name} done in {time.perf_counter() - start:.1f} s", file=sys.stderr, flush=True)
    return result


def _flat(value: Any, prefix: str = "") -> dict[str, Any]:
    """A nested dict's leaves under ``a/b`` keys (a list's items under their index)."""
    if isinstance(value, Mapping):
        items = value.items()
    elif isinstance(value, list | tuple) and any(isinstance(v, Mapping | list) for v in value):
        items = enumerate(value)
    else:
        return {prefix: value}
    flat: dict[str, Any] = {}
    for key, inner in items:
        flat |= _flat(inner, f"{prefix}/{key}" if prefix else str(key))
    return flat


def _cell(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value).lower()
    if isinstance(value, numbers.Real):
        return f"{float(value):.4g}"
    if isinstance(value, list | tuple):
        return ", ".join(_cell(v) for v in value)
    return str(value)


def table(title: str, rows: Any) -> str:
    """What a script ends with, for a person: ``rows`` (a list of dicts, nested dicts
    flattened to ``a/b`` columns; or one dict, a line per field) as an aligned text table
    under ``title``, numbers as numbers to four figures (never a raw ``np.float64(...)``)."""
    if isinstance(rows, Mapping):  # one record: a line per field
        flat_one = _flat(rows)
        width = max((len(k) for k in flat_one), default=0)
        lines = [title] + [f"  {k.ljust(width)}  {_cell(v)}" for k, v in flat_one.items()]
        return "\n".join(lines)
    flat = [_flat(row) for row in rows]
    columns = list(dict.fromkeys(key for row in flat for key in row))
    cells = [[_cell(row.get(c, "")) for c in columns] for row in flat]
    widths = [max(len(c), *(len(r[k]) for r in cells)) for k, c in enumerate(columns)]
    lines = [title, "  ".join(c.ljust(w) for c, w in zip(columns, widths, strict=True))]
    lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)) for r in cells]
    return "\n".join(line.rstrip() for line in lines)
