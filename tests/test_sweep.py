"""Sweeps: the same table whatever executes them, resumable, failure-isolated, and bad input
refused in one line before any run."""

import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import time

import pyarrow.parquet as pq
import pytest

from hydromj.cli import EXIT_ERROR, main
from hydromj.errors import ParameterError
from hydromj.spec import RunSpec
from hydromj.study import Sweep, parse_grid, parse_vary
from hydromj.study.sweep import Store, compute, run_sweep, table_rows
from tests.utils import default_signals, explicit_scene

BASE = RunSpec(scene="torsional_wall").with_changes(
    {"run.duration_s": 2.0, "environment.angle_rad": 0.15}
)
GRID = (
    parse_grid("environment.stiffness_nm_rad=100,300"),
    parse_grid("impedance.torque_gain=10:50:2"),
)


def table(folder):
    return pq.read_table(folder / "results.parquet")


def same(a, b) -> bool:
    """Two tables alike bit for bit: the schema, and every value (NaN where NaN is: Arrow's
    own ``equals`` calls two NaN different)."""

    def plain(value):
        if isinstance(value, float):
            return struct.pack("<d", value)
        return value

    return a.schema == b.schema and [
        {k: plain(v) for k, v in row.items()} for row in a.to_pylist()
    ] == [{k: plain(v) for k, v in row.items()} for row in b.to_pylist()]


@pytest.fixture(scope="module")
def in_process(tmp_path_factory):
    folder = tmp_path_factory.mktemp("in_process")
    report = run_sweep(Sweep(BASE, GRID), folder, progress=None)
    return folder, report


def test_a_grid_sweep_writes_every_point_its_metrics_and_maps(in_process):
    folder, report = in_process
    assert report["points"] == report["computed"] == 4
    rows = table(folder).to_pylist()
    assert [(r["environment.stiffness_nm_rad"], r["impedance.torque_gain"]) for r in rows] == [
        (100.0, 10.0),
        (100.0, 50.0),
        (300.0, 10.0),
        (300.0, 50.0),
    ]
    # The paper's K_f against 300 N·m/rad: the plant bounces and the full loop says
    # unstable; K_f = 10 there is smooth on every count.
    worst = rows[3]
    assert worst["oscillating"] and not worst["full_loop_stable"] and worst["contact_losses"]
    assert rows[2]["full_loop_smooth"] and not rows[2]["oscillating"]
    assert (folder / "results.csv").read_text().count("\n") == 5
    assert sorted(p.name for p in report["maps"]) == [
        "map_oscillating.png",
        "map_saturated_fraction.png",
        "map_settled_torque_error.png",
    ]


def test_a_repeated_sweep_computes_nothing_and_gives_the_same_table(in_process):
    folder, _ = in_process
    before = table(folder)
    again = run_sweep(Sweep(BASE, GRID), folder, progress=None)
    assert again["computed"] == 0
    assert same(table(folder), before)


def test_a_local_cluster_gives_the_same_table_bit_for_bit(in_process, tmp_path):
    folder, _ = in_process
    report = run_sweep(Sweep(BASE, GRID), tmp_path, workers=2, progress=None)
    assert report["computed"] == 4
    assert same(table(tmp_path), table(folder))


def test_an_interrupted_sweep_computes_only_what_is_missing(in_process, tmp_path):
    folder, _ = in_process
    shutil.copytree(folder / "runs", tmp_path / "runs")
    for path in sorted((tmp_path / "runs").glob("*.json"))[:2]:
        path.unlink()  # as if stopped half-way
    report = run_sweep(Sweep(BASE, GRID), tmp_path, progress=None)
    assert report["computed"] == 2
    assert same(table(tmp_path), table(folder))


def test_a_diverging_point_is_a_row_with_its_error(tmp_path):
    base = RunSpec(scene=str(explicit_scene(tmp_path))).with_changes({"run.duration_s": 0.2})
    sweep = Sweep(base, (parse_grid("run.timestep_s=2.5e-4,1e-3"),))
    rows = run_sweep(sweep, tmp_path / "out", progress=None)["rows"]
    assert rows[0]["error"] == "" and not rows[0]["diverged"]
    assert rows[1]["diverged"] and "diverged at t =" in rows[1]["error"]


def _start(argv, **kwargs):
    return subprocess.Popen(argv, preexec_fn=default_signals, **kwargs)


def test_a_worker_killed_mid_sweep_costs_no_rows(in_process, tmp_path):
    """A cluster started the usual way (`dask scheduler`, `dask worker`); one of its two
    workers is killed after the first block arrives: its blocks are redone elsewhere."""
    dask = shutil.which("dask") or os.path.join(os.path.dirname(sys.executable), "dask")
    scheduler_file = tmp_path / "scheduler.json"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = _start(
        [
            dask,
            "scheduler",
            "--port",
            "0",
            "--no-dashboard",
            "--scheduler-file",
            str(scheduler_file),
        ],
        **quiet,
    )
    workers = []
    try:
        for _ in range(60):
            if scheduler_file.exists():
                break
            time.sleep(0.2)
        import json

        address = json.loads(scheduler_file.read_text())["address"]
        for _ in range(2):
            workers.append(
                _start(
                    [
                        dask,
                        "worker",
                        address,
                        "--nworkers",
                        "1",
                        "--nthreads",
                        "1",
                        "--no-dashboard",
                    ],
                    **quiet,
                )
            )
        from distributed import Client

        with Client(address) as client:
            client.wait_for_workers(2, timeout=60)
        points = Sweep(BASE, (GRID[0], parse_grid("impedance.torque_gain=10:50:4")))
        store = Store(tmp_path / "out")
        killed = []

        def kill_one(done, total, started):
            if not killed:
                workers[0].send_signal(signal.SIGKILL)
                killed.append(done)

        specs = points.specs()
        assert compute(specs, store, scheduler=address, progress=kill_one) == 8
        assert killed and workers[0].wait(timeout=10) == -signal.SIGKILL
        rows = table_rows(points, specs, store)
        assert len(rows) == 8 and all(r["error"] == "" for r in rows)
        reference = run_sweep(points, tmp_path / "alone", progress=None)["rows"]
        assert rows == reference
    finally:
        for process in [*workers, scheduler]:
            process.kill()
            process.wait(timeout=10)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--grid", "impedance.nonsense=1,2"], "unknown parameter 'nonsense'"),
        (["--grid", "impedance.torque_gain=1:2"], "a range is START:STOP:N"),
        (["--grid", "impedance.torque_gain=1:2:x"], "must be a whole number"),
        (["--grid", "impedance.torque_gain=a,b"], "'a' is not a number"),
        (["--grid", "impedance.torque_gain"], "expected GROUP.NAME=V1,V2"),
        (["--vary", "hydraulics.bulk_modulus_pa=±20%"], "--vary needs --samples"),
        (["--samples", "3", "--vary", "hydraulics.bulk_modulus_pa=20"], "expected GROUP.NAME=±P%"),
        ([], "a sweep needs --grid or --samples"),
        (["--grid", "impedance.torque_gain=10", "--scheduler", "tcp://127.0.0.1:9"], "unreachable"),
    ],
)
def test_bad_sweeps_fail_in_one_line_before_any_run(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    assert main(["sweep", "torsional_wall", "--out", str(out), *argv]) == EXIT_ERROR
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not list(out.glob("runs/*.json"))


def test_monte_carlo_points_are_seeded_and_within_the_spread():
    """Bare names work as in --set (an ambiguous one is refused as there); the same seed
    gives the same draws."""
    base = RunSpec()
    sweep = Sweep(base, vary=(parse_vary("tip_gain_m_per_a=±20%"),), samples=50, seed=3)
    values = [p["tip_gain_m_per_a"] for p in sweep.points()]
    nominal = base.hydraulics.tip_gain_m_per_a
    assert all(0.8 * nominal <= v <= 1.2 * nominal for v in values)
    assert max(values) > 1.1 * nominal and min(values) < 0.9 * nominal
    again = Sweep(base, vary=(parse_vary("tip_gain_m_per_a=±20%"),), samples=50, seed=3)
    assert again.points() == sweep.points()
    with pytest.raises(ParameterError, match="ambiguous parameter"):
        Sweep(base, vary=(parse_vary("bulk_modulus_pa=±20%"),), samples=2).points()


def test_a_corrupt_or_swapped_store_file_is_named_and_computed_again(in_process, tmp_path, capsys):
    """A corrupt store file (empty, truncated, binary, not an object, no key) crashed every
    later sweep, and two swapped files showed each other's metrics. Each is now named on
    stderr, counts as missing and is computed again; the table is the clean one. So is a
    row of an older hydromj (a metric missing) and one of a kind no study knows."""
    folder, _ = in_process
    shutil.copytree(folder / "runs", tmp_path / "runs")
    files = sorted((tmp_path / "runs").glob("*.json"))
    first, second = files[0].read_text(), files[1].read_text()
    files[0].write_text(second)  # swapped
    files[1].write_text(first)
    files[2].write_bytes(b"\x00\xff binary")
    files[3].write_text(first[: len(first) // 2])  # truncated
    report = run_sweep(Sweep(BASE, GRID), tmp_path, progress=None)
    assert report["computed"] == 4
    assert same(table(tmp_path), table(folder))
    err = capsys.readouterr().err
    assert err.count("computing it again") == 4 and files[2].name in err
    older = json.loads(files[1].read_text())
    del older["full_loop_state"]  # a metric an older hydromj did not write: recomputed too
    foreign = {**json.loads(files[1].read_text()), "kind": "crane"}  # a kind none studies
    for text in ("", "[1, 2]", '{"metrics": 1}', json.dumps(older), json.dumps(foreign)):
        files[1].write_text(text)
        assert run_sweep(Sweep(BASE, GRID), tmp_path, progress=None)["computed"] == 1
    assert f"{files[1].name} is of kind 'crane'; computing it again" in capsys.readouterr().err


def test_store_writes_are_whole_and_never_share_a_temporary_file(tmp_path):
    """Two sweeps on one folder shared one temporary name (61 failed writes, 10 half-read
    files in 2 x 3000 puts). Now each write has a file of its own: two threads writing the
    same key 300 times each never fail, and every read sees a whole row."""
    import threading

    store = Store(tmp_path)
    from hydromj.study.metrics import METRICS

    rows = [{"key": "k" * 20, **dict.fromkeys(METRICS, n), "pad": "x" * 5000} for n in range(2)]
    failures = []

    def writer(row):
        for _ in range(300):
            try:
                store.put(row)
                assert store.read(row["key"]) is not None
            except Exception as exc:  # any failure counts
                failures.append(exc)

    threads = [threading.Thread(target=writer, args=(row,)) for row in rows]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert failures == []
    assert list((tmp_path / "runs").glob("*.part")) == []


def test_a_table_that_cannot_be_written_leaves_the_previous_one(in_process, tmp_path, monkeypatch):
    """A full disk while the table is written must not replace the previous table."""
    import pyarrow.parquet as parquet

    from hydromj.errors import OutputError
    from hydromj.study.sweep import write_table

    folder, _ = in_process
    shutil.copytree(folder, tmp_path / "copy")
    before = (tmp_path / "copy" / "results.parquet").read_bytes()

    def full_disk(table, path, **kwargs):
        with open(path, "wb") as half:
            half.write(b"PAR1")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(parquet, "write_table", full_disk)
    with pytest.raises(OutputError, match="No space left on device"):
        write_table([{"point": 0}], tmp_path / "copy")
    assert (tmp_path / "copy" / "results.parquet").read_bytes() == before
    assert not list((tmp_path / "copy").glob(".*.part"))


def test_the_compile_notice_is_said_once_for_a_sweep_on_workers(tmp_path):
    """The numba notice appeared again inside every Dask worker. The sweep now compiles in
    its own process first, says so once, and its local workers load the cache quietly."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    argv = [sys.executable, "-m", "hydromj.cli", "sweep", "--out", str(tmp_path / "s")]
    argv += ["--grid", "impedance.torque_gain=10:20:8", "--duration", "0.05", "--workers", "2"]
    proc = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=900)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.count("compiling the fast path") == 1, proc.stderr


def test_the_progress_line_goes_to_stderr_as_it_is_now():
    """The progress line's stream defaulted to ``sys.stderr`` as it was when the module was
    imported: a sweep after that stream was redirected and closed (a test's capture, a
    notebook's) stopped with "I/O operation on closed file"."""
    import contextlib
    import io
    import time

    from hydromj.study.sweep import _progress

    for _ in range(2):
        with contextlib.redirect_stderr(io.StringIO()) as stream:
            _progress(1, 2, time.perf_counter())
        assert "1/2 runs" in stream.getvalue()
        stream.close()
