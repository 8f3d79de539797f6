"""Run a sweep: every point's run description, computed where asked (in process, an embedded
Dask ``LocalCluster``, or a Dask scheduler), stored per run under the spec's key as it
arrives (so a repeated or interrupted sweep computes only what is missing), then the table
(``results.parquet`` and ``results.csv``) and the maps.

Tasks are blocks of runs shipped as JSON run descriptions; each worker process runs its
block on its own batch engine (:func:`hydromj.run_batch`) with its own MuJoCo callbacks. A
run that fails is a row with its error; a worker that dies has its blocks redone by Dask.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from hydromj.errors import HydromjError, OutputError, ParameterError
from hydromj.spec import RunSpec
from hydromj.study.metrics import METRICS, run_metrics
from hydromj.study.points import Sweep

BLOCK_RUNS = 4
"""Runs per task: big enough to amortise a task's overhead, small enough to spread."""


def run_block(spec_texts: Sequence[str]) -> list[dict[str, Any]]:
    """A task: the runs of a block (JSON run descriptions), each with its metrics."""
    from hydromj.batch import run_batch

    specs = [RunSpec.from_json(text) for text in spec_texts]
    results = run_batch(specs, threads=1)
    return [
        {"key": spec.key(), **run_metrics(spec, result)}
        for spec, result in zip(specs, results, strict=True)
    ]


class Store:
    """One JSON file per run under ``folder/runs``, named by the run's key."""

    def __init__(self, folder: Path) -> None:
        self.runs = folder / "runs"
        try:
            self.runs.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"cannot write the sweep into {folder}: {exc.strerror}") from None

    def has(self, key: str) -> bool:
        return (self.runs / f"{key}.json").is_file()

    def put(self, row: dict[str, Any]) -> None:
        path = self.runs / f"{row['key']}.json"
        partial = path.with_suffix(".part")
        partial.write_text(json.dumps(row, allow_nan=True))
        partial.replace(path)  # whole or not at all: an interrupted write leaves no row

    def get(self, key: str) -> dict[str, Any]:
        return json.loads((self.runs / f"{key}.json").read_text())


def _progress(done: int, total: int, started: float, stream=sys.stderr) -> None:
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
        try:
            return Client(scheduler, timeout="5s")
        except (OSError, TimeoutError) as exc:
            raise ParameterError(f"--scheduler {scheduler}: unreachable ({exc})") from None
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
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
            cluster = client.cluster if scheduler is None else None
            client.close()
            if cluster is not None:
                cluster.close()
    return len(missing)


def _block_key(block: list[str]) -> str:
    return hashlib.sha256("\n".join(block).encode()).hexdigest()[:20]


def table_rows(sweep: Sweep, specs: list[RunSpec], store: Store) -> list[dict[str, Any]]:
    """The table in point order: the swept fields, the key, every metric."""
    rows = []
    for index, spec in enumerate(specs):
        stored = store.get(spec.key())
        row: dict[str, Any] = {"point": index}
        row |= {key: spec.value(key) for key in sweep.swept}
        row["key"] = stored["key"]
        row |= {name: stored.get(name) for name in METRICS}
        rows.append(row)
    return rows


def write_table(rows: list[dict[str, Any]], folder: Path) -> tuple[Path, Path]:
    """``results.parquet`` (pyarrow) and ``results.csv`` in ``folder``."""
    import pyarrow as pa
    import pyarrow.csv as pa_csv
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(rows)
    parquet, csv = folder / "results.parquet", folder / "results.csv"
    pq.write_table(table, parquet)
    pa_csv.write_csv(table, csv)
    return parquet, csv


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
            with spec.build() as sim:
                sim.run([RerunSink(path, model=sim.scene.model)], keep_traces=False)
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
