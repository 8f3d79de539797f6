"""The paper's §5.2 controller in every built-in environment (and a stiffer wall): the
README's table, measured. Prints it as Markdown; ``--json FILE`` keeps every number.

    python scripts/environment_table.py [--json FILE]
"""

from __future__ import annotations

import json
from pathlib import Path

from script_help import script_parser

from hydromj.paper.environments import environment_table, table_markdown


def main() -> None:
    parser = script_parser(__doc__)
    parser.add_argument("--json", help="also write every number here")
    args = parser.parse_args()
    rows = environment_table(progress=lambda line: print(f"ran {line}", flush=True))
    print(table_markdown(rows))
    for row in rows:
        if row.get("ripple_amplitude_nm") is not None:
            print(
                f"{row['scene']}: torque ripple at the sway frequency "
                f"{row['ripple_amplitude_nm']:.4f} N·m, linear model "
                f"{row['predicted_ripple_amplitude_nm']:.4f} N·m; mean "
                f"{row['mean_torque_nm']:.4f} N·m"
            )
        if row["break"] is not None:
            print(f"{row['scene']}: after the break {row['break']}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
