"""Every docs/*.json the README's numbers come from is what its script writes now (the
benchmark's timings excepted: they are measured, not recomputed). A stale file fails here;
`python scripts/NAME.py` and `python scripts/update_readme.py` bring both up to date."""

import json
import re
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
    "machine_rule_check.json": ("machine_rule_check.py", "--json"),
    "boom_impedance.json": ("boom_impedance_check.py", "--json"),
}


DEFAULT_TOLERANCE = (1e-6, 1e-12)
"""rtol 1e-6: room for another CPU's last bits, far below the figures the README shows."""
TOLERANCES = (  # (entries whose path ends so, rtol, atol): the reasons beside each
    # A share of the settled torque. Below 1e-4 the README calls a contact still ("< 0.01 %");
    # a still contact's ripple (1e-10) is the solver's residue, which moves with MuJoCo's
    # last bits (8.4e-11 on 4.0.1, 7.4e-11 on 4.2.0): 1e-6 is 100 x below that threshold.
    (r"ripple_fraction$", 1e-6, 1e-6),
    # A pole of a finite-differenced tick map through LAPACK's eigensolver, whose blocking
    # follows the BLAS threads: it moves by up to 5e-7 whatever its size (0.10896310 on two
    # threads, 0.10896332 on one; 0.0212476 against 0.0212480 between two runs, measured).
    # A damping ratio's scale is 1: 1e-5 is 20 x that and 100 x below the 0.001 shown.
    (r"damping_ratio$", 0.0, 1e-5),
)


def tolerance(path: str) -> tuple[float, float]:
    """The (rtol, atol) an entry of a docs file is compared with (:data:`TOLERANCES`)."""
    for pattern, rtol, atol in TOLERANCES:
        if re.search(pattern, path):
            return rtol, atol
    return DEFAULT_TOLERANCE


def test_the_tolerances_are_the_stated_ones():
    assert tolerance("rows/3/hand_built_damping_ratio") == (0.0, 1e-5)
    assert tolerance("rows/3/kicked/neither/ripple_fraction") == (1e-6, 1e-6)
    assert tolerance("rows/3/linear_frequency_hz") == DEFAULT_TOLERANCE


@pytest.mark.parametrize("name", list(SCRIPTS))
def test_the_docs_file_is_what_its_script_writes(name, tmp_path):
    """Each entry within its :func:`tolerance`."""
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
            rtol, atol = tolerance(path)
            assert fresh[path] == pytest.approx(value, rel=rtol, abs=atol, nan_ok=True), path
        else:
            assert fresh[path] == value, path
