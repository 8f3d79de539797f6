"""What every script shares: its parser, whose help is the script's whole docstring (not its
first line, which stops mid-sentence) and whose ``--help`` runs nothing; the machine and
versions its numbers were measured on; a line on stderr per part of a long script."""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TypeVar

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
