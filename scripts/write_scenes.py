"""Rewrite the built-in scenes (``scenes/*.xml``) from their environments in
``hydromj.environments.builder.BUILTIN``; a test holds the committed files to that.

    python scripts/write_scenes.py [--check]

``--check`` writes nothing: it rebuilds every scene's text, names each that differs from
the committed file and exits 1 where any does.
"""

from __future__ import annotations

import sys

from script_help import same_files, script_parser

from hydromj.environments.builder import builtin_scene_texts, write_builtin_scenes
from hydromj.resources import SCENES_DIR


def main() -> int:
    parser = script_parser(__doc__)
    parser.add_argument("--check", action="store_true", help="compare, write nothing")
    if parser.parse_args().check:
        return same_files(builtin_scene_texts(), SCENES_DIR)
    for path in write_builtin_scenes():
        print(path.name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
