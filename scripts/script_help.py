"""What every script shares: its parser, whose help is the script's whole docstring (not its
first line, which stops mid-sentence), and whose ``--help`` runs nothing."""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from pathlib import Path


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
