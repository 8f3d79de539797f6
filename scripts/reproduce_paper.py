"""Reproduce the paper's §5 on the truth plant: the same code as ``hydromj reproduce``, and
its ``results.json`` kept as ``docs/paper.json`` (the README's numbers: scripts/update_readme.py).

    python scripts/reproduce_paper.py [--out DIR] [--keep FILE] [hydromj reproduce's options]

``--out`` is where ``hydromj reproduce`` writes (default runs/paper), ``--keep`` where its
results are kept without the wall times (default docs/paper.json).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from script_help import script_parser

from hydromj.cli import main as hydromj

DOCS = Path(__file__).resolve().parents[1] / "docs"


def keep(results: Path, kept: Path) -> None:
    """``results.json`` into ``kept``, without the wall times (they vary)."""
    report = json.loads(results.read_text(encoding="utf-8"))
    for experiment in report["experiments"].values():
        experiment.pop("wall_time_s", None)
    kept.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")


def main() -> int:
    parser = script_parser(__doc__)
    parser.add_argument("--out", default="runs/paper", help="where hydromj reproduce writes")
    parser.add_argument("--keep", default=str(DOCS / "paper.json"), help="the kept results")
    args, rest = parser.parse_known_args()
    code = hydromj(["reproduce", "--out", args.out, *rest])
    if code == 0:
        keep(Path(args.out) / "results.json", Path(args.keep))
    return code


if __name__ == "__main__":
    sys.exit(main())
