"""Reproduce the paper's §5 on the truth plant: the same code as ``hydromj reproduce``.

python scripts/reproduce_paper.py [--out DIR]      (default runs/paper)
"""

from __future__ import annotations

import sys

from hydromj.cli import main

if __name__ == "__main__":
    sys.exit(main(["reproduce", *sys.argv[1:]]))
