"""Reproduce the paper's §5 on the truth plant: the same code as ``hydromj reproduce``, and
its ``results.json`` kept as ``docs/paper.json`` (the README's numbers: scripts/update_readme.py).

python scripts/reproduce_paper.py [--out DIR]      (default runs/paper)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from hydromj.cli import main

DOCS = Path(__file__).resolve().parents[1] / "docs"


def keep(results: Path) -> None:
    """``results.json`` into ``docs/paper.json``, without the wall times (they vary)."""
    report = json.loads(results.read_text(encoding="utf-8"))
    for experiment in report["experiments"].values():
        experiment.pop("wall_time_s", None)
    (DOCS / "paper.json").write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    args = sys.argv[1:]
    code = main(["reproduce", *args])
    out = Path(args[args.index("--out") + 1]) if "--out" in args else Path("runs/paper")
    if code == 0:
        keep(out / "results.json")
    sys.exit(code)
