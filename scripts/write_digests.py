"""Take the paper's bit-for-bit digests on this machine's versions into docs/digests.json
(keyed by those versions; the digests of other versions are kept as they are).

    python scripts/write_digests.py [--json docs/digests.json] [--check]

``--check`` writes nothing: it says whether the file holds this machine's digests and exits 1
where it does not or they differ (the test's way of running it).

Run it when a dependency's version moves (`hydromj --version` says which): the paper's
variant then runs what it runs there, and the tests hold it to that from then on.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from script_help import script_parser

from hydromj.paper.digests import paper_digests, versions_key

DEFAULT = Path(__file__).resolve().parents[1] / "docs" / "digests.json"


def main() -> int:
    parser = script_parser(__doc__)
    parser.add_argument("--json", default=str(DEFAULT), help="the digests file")
    parser.add_argument("--check", action="store_true", help="compare, write nothing")
    args = parser.parse_args()
    path = Path(args.json)
    stored = json.loads(path.read_text()) if path.is_file() else {}
    key = versions_key()
    fresh = paper_digests()
    if args.check:
        same = stored.get(key) == fresh
        print(f"{key}: {'the stored digests' if same else 'digests differ or are missing'}")
        return 0 if same else 1
    stored[key] = fresh
    path.write_text(json.dumps(stored, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    print(f"{key}: {len(fresh)} digests into {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
