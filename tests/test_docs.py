"""Every docs/*.json the README's numbers come from is what its script writes now (the
benchmark's timings excepted: they are measured, not recomputed). A stale file fails here;
`python scripts/NAME.py` and `python scripts/update_readme.py` bring both up to date."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.utils import json_numbers

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = {  # docs file: the script that writes it, with its output flag
    "full_loop.json": ("full_loop_table.py", "--json"),
    "controller.json": ("controller_table.py", "--json"),
    "ablation.json": ("reduced_model_ablation.py", "--json"),
    "environments.json": ("environment_table.py", "--json"),
    "relays.json": ("relay_check.py", "--json"),
    "splitting.json": ("splitting_study.py", "--json"),
}


@pytest.mark.parametrize("name", list(SCRIPTS))
def test_the_docs_file_is_what_its_script_writes(name, tmp_path):
    """rtol 1e-6: room for another CPU's last bits, far below the figures the README shows."""
    script, flag = SCRIPTS[name]
    out = tmp_path / name
    subprocess.run(
        [sys.executable, str(ROOT / "scripts" / script), flag, str(out)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    fresh = dict(json_numbers(json.loads(out.read_text())))
    stored = dict(json_numbers(json.loads((ROOT / "docs" / name).read_text())))
    assert set(fresh) == set(stored)
    for path, value in stored.items():
        if isinstance(value, float):
            assert fresh[path] == pytest.approx(value, rel=1e-6, abs=1e-12, nan_ok=True), path
        else:
            assert fresh[path] == value, path
