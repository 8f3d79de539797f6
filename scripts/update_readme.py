"""Write every number the README ties to ``docs/*.json`` from those files (readme_numbers.py).

python scripts/update_readme.py           # rewrite README.md
python scripts/update_readme.py --check   # list stale numbers, exit 1 if any
"""

from __future__ import annotations

import sys
from pathlib import Path

from readme_numbers import refresh, stale
from script_help import script_parser

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    parser = script_parser(__doc__)
    parser.add_argument("--check", action="store_true", help="only list what is stale")
    args = parser.parse_args()
    readme = ROOT / "README.md"
    text = readme.read_text(encoding="utf-8")
    if args.check:
        lines = stale(text, ROOT / "docs")
        print("\n".join(lines) or "README.md: every tied number is current")
        return 1 if lines else 0
    readme.write_text(refresh(text, ROOT / "docs"), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
