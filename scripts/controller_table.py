"""The controller's README claims measured on the plant (hydromj.paper.controller_checks):
every number into docs/controller.json.

    python scripts/controller_table.py [--json docs/controller.json]
"""

from __future__ import annotations

import json
from pathlib import Path

from script_help import script_parser

from hydromj.paper.controller_checks import damping_table, robust_checks


def main() -> None:
    parser = script_parser(__doc__)
    default = Path(__file__).resolve().parents[1] / "docs" / "controller.json"
    parser.add_argument("--json", default=str(default), help="where to write the numbers")
    args = parser.parse_args()
    report = {"damping": damping_table(), "robust": robust_checks()}
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
    for row in report["damping"]:
        print(row)
    print(json.dumps(report["robust"], indent=1))


if __name__ == "__main__":
    main()
