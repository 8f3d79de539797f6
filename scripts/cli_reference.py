"""The CLI reference the guide shows (docs/guide/cli.md, between its markers), generated from
the parser itself: each command's usage and flags as ``hydromj COMMAND --help`` prints them at
100 columns; and the table of the units a person reads, from :mod:`hydromj.display`.
``update_readme.py`` writes both with the tied numbers; a test fails when the page and the
parser (or the units) disagree.

    from cli_reference import cli_reference   # the Markdown between the markers
"""

from __future__ import annotations

import argparse
import os
import re

BEGIN = "<!-- cli:reference -->"
END = "<!-- /cli -->"
UNITS_BEGIN = "<!-- units:table -->"
UNITS_END = "<!-- /units -->"
WIDTH = "100"


def _commands(parser: argparse.ArgumentParser) -> list[tuple[str, argparse.ArgumentParser]]:
    """Every (sub)command's name and parser, depth first: ``run``, ..., ``scene new``."""
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found.append((name, sub))
                found += [(f"{name} {n}", p) for n, p in _commands(sub)]
    return found


def cli_reference() -> str:
    """The generated reference: the top level's help, then each command's, in text blocks."""
    from hydromj.cli import build_parser

    before = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH  # argparse wraps at the terminal's width: fix it
    try:
        parser = build_parser()
        parts = ["```text", parser.format_help().rstrip(), "```"]
        for name, sub in _commands(parser):
            parts += ["", f"### hydromj {name}", "", "```text", sub.format_help().rstrip(), "```"]
    finally:
        if before is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = before
    return "\n".join(parts)


def units_table() -> str:
    """Each quantity's display unit and the SI unit files, traces and parameters keep."""
    from hydromj.display import DISPLAY_UNITS

    rows = ["| quantity | shown in | kept (files, traces, `--set`) in |", "|---|---|---|"]
    rows += [f"| {q} | {u.unit} | {u.si_unit} |" for q, u in DISPLAY_UNITS.items()]
    return "\n".join(rows)


def _between(text: str, begin: str, end: str, body: str) -> str:
    pattern = re.compile(re.escape(begin) + r"\n.*?" + re.escape(end), re.S)
    return pattern.sub(lambda _: f"{begin}\n{body}\n{end}", text)


def refresh_reference(text: str) -> str:
    """``text`` with the reference and the units table between their markers regenerated
    (unchanged without them)."""
    text = _between(text, UNITS_BEGIN, UNITS_END, units_table()) if UNITS_BEGIN in text else text
    return _between(text, BEGIN, END, cli_reference()) if BEGIN in text else text
