"""Rewrite the built-in scenes (``scenes/*.xml``) from their environments in
``hydromj.environments.builder.BUILTIN``; a test holds the committed files to that.

    python scripts/write_scenes.py
"""

from __future__ import annotations

from hydromj.environments.builder import write_builtin_scenes

if __name__ == "__main__":
    for path in write_builtin_scenes():
        print(path.name)
