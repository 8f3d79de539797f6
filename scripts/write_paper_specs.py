"""Rewrite the paper's shipped run descriptions (``hydromj/paper/specs/*.toml``) from their
definitions in ``hydromj.paper.experiments``; a test holds the committed files to that.

    python scripts/write_paper_specs.py
"""

from __future__ import annotations

from hydromj.paper.experiments import write_specs

if __name__ == "__main__":
    for path in write_specs():
        print(path.name)
