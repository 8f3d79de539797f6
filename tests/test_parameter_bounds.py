"""Every allowed value of every hydraulic parameter runs, or fails in one line that names
it: each at both ends of its range, under both controllers (100 short runs)."""

import dataclasses

import pytest

from hydromj.cli import EXIT_ERROR, main
from hydromj.params import HydraulicParams

CASES = [
    (f.name, value, controller)
    for f in dataclasses.fields(HydraulicParams)
    for value in f.metadata["range"]
    for controller in ("impedance", "pd")
]


@pytest.mark.parametrize(("name", "value", "controller"), CASES)
def test_every_parameter_at_both_ends_runs_or_fails_in_one_line(
    tmp_path, capsys, name, value, controller
):
    argv = ["run", "--duration", "0.02", "--controller", controller]
    argv += ["--set", f"hydraulics.{name}={value!r}", "--out", str(tmp_path / "r.rrd")]
    code = main(argv)
    err = capsys.readouterr().err
    if code == 0:
        assert err == ""
        return
    lines = err.strip().splitlines()
    assert code == EXIT_ERROR and len(lines) == 1, err
    line = lines[0]
    assert line.startswith("hydromj: error: ") and "Traceback" not in line
    # The message names the parameter the user set.
    assert name in line, line
