"""Rewrite the paper's shipped run descriptions (``hydromj/paper/specs/*.toml``) from their
definitions in ``hydromj.paper.experiments``; a test holds the committed files to that.

    python scripts/write_paper_specs.py [--check]

``--check`` writes nothing: it builds every description's text, names each that differs
from the committed file and exits 1 where any does.
"""

from __future__ import annotations

import sys

from script_help import same_files, script_parser

from hydromj.paper.experiments import EXPERIMENTS, SPECS_DIR, spec_text, write_specs


def main() -> int:
    parser = script_parser(__doc__)
    parser.add_argument("--check", action="store_true", help="compare, write nothing")
    if parser.parse_args().check:
        return same_files({f"{e.name}.toml": spec_text(e) for e in EXPERIMENTS}, SPECS_DIR)
    for path in write_specs():
        print(path.name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
