"""Run a sweep: every point's run description, computed where asked (in process, an embedded
Dask ``LocalCluster``, or a Dask scheduler), stored per run under the spec's key as it
arrives (so a repeated or interrupted sweep computes only what is missing), then the table
(``results.parquet`` and ``results.csv``) and the maps.

Tasks are blocks of runs shipped as JSON run descriptions; each worker process runs its
block on its own batch engine (:func:`hydromj.run_batch`) with its own MuJoCo callbacks. A
run that fails is a row with its error; a worker that dies has its blocks redone by Dask.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import json
import math
import os
import re
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from hydromj.errors import HydromjError, OutputError, ParameterError
from hydromj.spec import RunSpec
from hydromj.study.metrics import METRICS, run_metrics
from hydromj.study.points import Sweep
from hydromj.study.rule_columns import rule_metrics

SCHEDULER_ADDRESS = re.compile(
    r"((tcp|tls|ws|wss)://)?[A-Za-z0-9.\-]+:\d{1,5}|(tcp|tls)://\[[0-9a-fA-F:]+\]:\d{1,5}"
)
"""What ``--scheduler`` takes: a Dask address with a port (an empty one would start a
cluster of its own, an HTTP one hang)."""
BLOCK_RUNS = 4
"""Runs per task: big enough to amortise a task's overhead, small enough to spread."""


def run_block(spec_texts: Sequence[str]) -> list[dict[str, Any]]:
    """A task: the runs of a block (JSON run descriptions of any machine, mixed), each with
    its metrics; one run's traces are held at a time (its metrics computed, they are
    dropped)."""
    from hydromj.descriptions import description_from_json

    rows = []
    for text in spec_texts:
        spec = description_from_json(text)
        rows.append(study_kind(spec.kind_name()).row(spec))
    return rows


@dataclasses.dataclass(frozen=True)
class StudyKind:
    """What a study measures of one kind of machine's runs (the elbow's, a circuit's, an
    arm's: the description's ``kind_name()``, its stored rows' ``kind``): the metrics a row
    holds (name: what it means) and the function that runs a description into its row."""

    kind: str | None
    metrics: dict[str, str]
    row: Callable[[Any], dict[str, Any]]


def study_kind(kind: str | None) -> StudyKind:
    """The study of the runs of ``kind`` (None: the elbow's); the one place the study tells
    the machines apart."""
    if kind is None:
        return StudyKind(None, METRICS, _elbow_row)
    if kind == CIRCUIT_ROW:
        from hydromj.study import circuit_metrics as module

        table, measure = module.CIRCUIT_METRICS, module.machine_metrics
    elif kind == ARM_ROW:
        from hydromj.study import arm_metrics as module

        table, measure = module.ARM_METRICS, module.arm_metrics
    else:
        raise ParameterError(f"a study of {kind!r} runs: unknown kind")
    judge = rule_metrics
    row = functools.partial(_machine_row, kind=kind, table=table, measure=measure, judge=judge)
    return StudyKind(kind, table, row)


def _elbow_row(spec: RunSpec) -> dict[str, Any]:
    """One elbow run and its metrics (:func:`~hydromj.batch.run_one`: a failure is its
    Result's error)."""
    from hydromj.batch import run_one

    return {"key": spec.key(), **run_metrics(spec, run_one(spec))}


def _machine_row(spec, kind: str, table: dict[str, str], measure, judge) -> dict[str, Any]:
    """One run of a machine with a circuit (a circuit's, an arm's) and its metrics:
    ``measure(run, result)``, then where it did not diverge ``judge(build)``, the design
    rule's verdict; a run that cannot be built or fails is a row with its error."""
    key = spec.key()
    try:
        run = spec.build()
    except HydromjError as exc:  # fields that clash (a bore below its rod): a row, not a loss
        unbuilt = unbuilt_metrics(table, exc) | {"rule": "", "oscillating": None}
        return {"key": key, "kind": kind, **unbuilt}
    try:
        result = run.run()
    except HydromjError as exc:
        result = exc.result  # type: ignore[attr-defined]
    row = measure(run, result)
    if not row["diverged"]:
        row |= judge(spec.build)
    return {"key": key, "kind": kind, **row}


def unbuilt_metrics(metrics: dict[str, str], exc: Exception) -> dict[str, Any]:
    """The metrics of a run that could not be built: none measured, its error kept (as the
    elbow's :func:`~hydromj.batch.run_batch` keeps a spec that cannot be built)."""
    row: dict[str, Any] = dict.fromkeys(metrics, math.nan)
    return row | {"error": str(exc), "diverged": False}


CIRCUIT_ROW = "circuit"
"""The ``kind`` of a stored row of a circuit scene's run (the elbow's carry none)."""
ARM_ROW = "arm"
"""The ``kind`` of a stored row of an arm's run."""


class Store:
    """One JSON file per run under ``folder/runs``, named by the run's key and holding it.

    Written whole or not at all (a temporary file of its own, flushed to disk, then renamed),
    so sweeps sharing a folder never see each other's half-written files. A stored file that
    cannot be read back as the row of its key (empty, truncated, not JSON, another key) is
    named on stderr and counts as missing: it is computed again.
    """

    def __init__(self, folder: Path, warn: Callable[[str], None] | None = None) -> None:
        self.runs = folder / "runs"
        self._warn = warn or (lambda text: print(f"hydromj: {text}", file=sys.stderr))
        try:
            self.runs.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"cannot write the sweep into {folder}: {exc.strerror}") from None

    def _path(self, key: str) -> Path:
        return self.runs / f"{key}.json"

    def read(self, key: str) -> dict[str, Any] | None:
        """The stored row of ``key``, or None when there is none or it is unreadable."""
        path = self._path(key)
        try:
            row = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            self._warn(f"sweep store: {path.name} is unreadable ({exc}); computing it again")
            return None
        if not isinstance(row, dict) or row.get("key") != key:
            found = row.get("key") if isinstance(row, dict) else type(row).__name__
            self._warn(f"sweep store: {path.name} holds {found!r}, not its key; computing it again")
            return None
        try:
            metrics = study_kind(row.get("kind")).metrics
        except ParameterError:
            self._warn(
                f"sweep store: {path.name} is of kind {row.get('kind')!r}; computing it again"
            )
            return None
        lacking = [name for name in metrics if name not in row]
        if lacking:  # written before these metrics existed: its table row would be blank
            self._warn(
                f"sweep store: {path.name} lacks {', '.join(lacking)} (an older hydromj wrote "
                "it); computing it again"
            )
            return None
        return row

    def has(self, key: str) -> bool:
        return self.read(key) is not None

    def put(self, row: dict[str, Any]) -> None:
        text = json.dumps(row, allow_nan=True)
        _write_whole(self._path(row["key"]), lambda path: Path(path).write_text(text, "utf-8"))

    def get(self, key: str) -> dict[str, Any]:
        row = self.read(key)
        if row is None:
            raise OutputError(f"sweep store: the run {key} is missing from {self.runs}")
        return row


def _progress(done: int, total: int, started: float, stream=None) -> None:
    """The progress line on ``stream`` (None: ``sys.stderr`` as it is now, never as it was
    when this module was imported: a stream redirected since, then closed, failed here)."""
    stream = sys.stderr if stream is None else stream
    elapsed = time.perf_counter() - started
    rate = done / elapsed if elapsed > 0 else 0.0
    eta = (total - done) / rate if rate > 0 else math.inf
    eta_text = "--:--" if not math.isfinite(eta) else f"{int(eta // 60)}:{int(eta % 60):02d}"
    width = 24
    filled = round(width * done / total) if total else width
    line = (
        f"sweep  [{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs, "
        f"{rate:.2f} runs/s, ETA {eta_text}"
    )
    if stream.isatty():
        stream.write("\r" + line + ("\n" if done == total else ""))
    else:
        stream.write(line + "\n")
    stream.flush()


def check_scheduler_address(scheduler: str) -> None:
    """:class:`ParameterError` unless ``scheduler`` reads as a Dask scheduler's address."""
    if not SCHEDULER_ADDRESS.fullmatch(scheduler):
        raise ParameterError(
            f"--scheduler {scheduler!r}: not a Dask scheduler address "
            "(tcp://HOST:PORT, tls://HOST:PORT or HOST:PORT)"
        )


def _client(workers: int | None, scheduler: str | None):
    """A Dask client: on the scheduler at ``scheduler``, or on an embedded LocalCluster of
    ``workers`` processes; None to run in this process."""
    if scheduler is None and not workers:
        return None
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ParameterError("--workers and --scheduler need dask[distributed]") from None
    if scheduler is not None:
        check_scheduler_address(scheduler)
        try:
            return Client(scheduler, timeout="5s")
        except Exception as exc:  # distributed raises many kinds for an address it cannot use
            raise ParameterError(f"--scheduler {scheduler}: unreachable ({exc})") from None
    from hydromj.bridge.hub import QUIET_COMPILE

    cluster = LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        env={QUIET_COMPILE: "0"},  # compiled here first (compute), said once
    )
    return Client(cluster)


def _blocks(texts: list[str], size: int) -> list[list[str]]:
    return [texts[k : k + size] for k in range(0, len(texts), size)]


def compute(
    specs: list[RunSpec],
    store: Store,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int, float], None] | None = _progress,
) -> int:
    """Compute and store every spec whose key is not stored yet; how many were computed."""
    missing: dict[str, str] = {}
    for spec in specs:
        key = spec.key()
        if not store.has(key):
            missing.setdefault(key, spec.to_json())
    if not missing:
        return 0
    if workers:
        from hydromj.bridge import HUB

        HUB.install()  # numba's first compile here, once, not in every worker at the same time
    client = _client(workers, scheduler)
    blocks = _blocks(list(missing.values()), BLOCK_RUNS)
    started = time.perf_counter()
    done = 0
    try:
        if client is None:
            for block in blocks:
                for row in run_block(block):
                    store.put(row)
                done += len(block)
                if progress is not None:
                    progress(done, len(missing), started)
        else:
            from distributed import as_completed

            futures = [
                client.submit(run_block, block, key=f"hydromj-block-{_block_key(block)}")
                for block in blocks
            ]
            for future in as_completed(futures):
                rows = future.result()
                for row in rows:
                    store.put(row)
                done += len(rows)
                if progress is not None:
                    progress(done, len(missing), started)
    finally:
        if client is not None:
            _close(client, client.cluster if scheduler is None else None)
    return len(missing)


def _close(client, cluster) -> None:
    """Close the client and our own LocalCluster. Every row is stored before this, so a
    worker the nanny kills because its process outlives Dask's 4 s (seen on a loaded
    machine) loses nothing: its warning, "Worker process still alive after 4.0 seconds,
    killing", would only alarm, and is kept out of the sweep's output."""
    import logging

    client.close()
    if cluster is None:
        return
    nanny = logging.getLogger("distributed.nanny")
    level = nanny.level
    nanny.setLevel(logging.ERROR)
    try:
        cluster.close()
    finally:
        nanny.setLevel(level)


def _block_key(block: list[str]) -> str:
    return hashlib.sha256("\n".join(block).encode()).hexdigest()[:20]


def metric_names(spec) -> dict[str, str]:
    """The metrics of a spec's runs: the elbow's, a circuit scene's or an arm's."""
    return study_kind(spec.kind_name()).metrics


def table_rows(sweep: Sweep, specs: list[RunSpec], store: Store) -> list[dict[str, Any]]:
    """The table in point order: the swept fields, the key, every metric."""
    rows = []
    for index, spec in enumerate(specs):
        stored = store.get(spec.key())
        row: dict[str, Any] = {"point": index}
        row |= {key: spec.value(key) for key in sweep.swept}
        row["key"] = stored["key"]
        row |= {name: stored.get(name) for name in metric_names(spec)}
        rows.append(row)
    return rows


def write_table(rows: list[dict[str, Any]], folder: Path) -> tuple[Path, Path]:
    """``results.parquet`` (pyarrow) and ``results.csv`` in ``folder``."""
    import pyarrow as pa
    import pyarrow.csv as pa_csv
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(rows)
    parquet, csv = folder / "results.parquet", folder / "results.csv"
    _write_whole(parquet, lambda path: pq.write_table(table, path))
    _write_whole(csv, lambda path: pa_csv.write_csv(table, path))
    return parquet, csv


def _write_whole(path: Path, write: Callable[[str], None]) -> None:
    """Write ``path`` through a temporary file renamed over it once complete and on disk: a
    full disk or an interrupt leaves the previous file as it was."""
    try:
        handle, partial = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    os.close(handle)
    try:
        write(partial)
        with open(partial, "rb") as written:
            os.fsync(written.fileno())
        os.replace(partial, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(partial)
        if isinstance(exc, OSError):
            raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
        raise


def record(specs: list[RunSpec], count: int, folder: Path) -> list[Path]:
    """The ``.rrd`` of ``count`` runs spread over the sweep (first and last included)."""
    from hydromj.logging import RerunSink

    if count <= 0 or not specs:
        return []
    picks = sorted({round(k * (len(specs) - 1) / max(1, count - 1)) for k in range(count)})
    out = folder / "rrd"
    out.mkdir(exist_ok=True)
    written = []
    for index in picks:
        spec = specs[index]
        path = out / f"point_{index:04d}_{spec.key()}.rrd"
        try:
            with spec.build() as run:  # any machine's: its own views and markers
                sink = RerunSink(
                    path, model=run.model, plots=run.recording_views, markers=run.markers()
                )
                run.run([sink], keep_traces=False)
        except HydromjError:
            pass  # a failing run still leaves its recording up to the failure
        written.append(path)
    return written


def run_sweep(
    sweep: Sweep,
    folder: Path,
    workers: int | None = None,
    scheduler: str | None = None,
    record_runs: int = 0,
    progress: Callable[[int, int, float], None] | None = _progress,
) -> dict[str, Any]:
    """The whole sweep into ``folder``: compute what is missing, write the table, the maps
    (two grids) and ``record_runs`` recordings. Returns what was written."""
    specs = sweep.specs()  # every point checked before any run
    for key in sweep.swept:
        sweep.base.value(key)  # the table can show it (a rotor's field failed after every run)
    store = Store(folder)
    computed = compute(specs, store, workers, scheduler, progress)
    rows = table_rows(sweep, specs, store)
    parquet, csv = write_table(rows, folder)
    from hydromj.study.maps import write_maps

    maps = write_maps(sweep, rows, folder)
    recordings = record(specs, record_runs, folder)
    return {
        "points": len(specs),
        "computed": computed,
        "table": parquet,
        "csv": csv,
        "maps": maps,
        "recordings": recordings,
        "rows": rows,
    }
