"""Write every number the README and the guide (docs/guide/*.md) tie to ``docs/*.json`` from
those files (readme_numbers.py), and the guide's CLI reference from the parser
(cli_reference.py).

python scripts/update_readme.py           # rewrite README.md and the guide's pages
python scripts/update_readme.py --check   # list what is stale, exit 1 if anything
"""

from __future__ import annotations

import sys
from pathlib import Path

from cli_reference import refresh_reference
from readme_numbers import refresh, stale
from script_help import script_parser

ROOT = Path(__file__).resolve().parents[1]


def pages(root: Path = ROOT) -> list[Path]:
    """The pages a reader reads: the README, then the guide's, by name."""
    return [root / "README.md", *sorted((root / "docs" / "guide").glob("*.md"))]


def regenerated(text: str, root: Path = ROOT) -> str:
    """``text`` with its tied numbers and its CLI reference written afresh."""
    return refresh_reference(refresh(text, root / "docs"))


def main() -> int:
    parser = script_parser(__doc__)
    parser.add_argument("--check", action="store_true", help="only list what is stale")
    args = parser.parse_args()
    problems = []
    for page in pages():
        text = page.read_text(encoding="utf-8")
        name = page.relative_to(ROOT).as_posix()
        if args.check:
            problems += [f"{name}: {line}" for line in stale(text, ROOT / "docs")]
            if refresh_reference(text) != text:
                problems.append(f"{name}: the CLI reference is not the parser's")
        else:
            page.write_text(regenerated(text), encoding="utf-8")
    if args.check:
        print("\n".join(problems) or "every tied number and the CLI reference are current")
        return 1 if problems else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
