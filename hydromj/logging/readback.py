"""Read a recording back into arrays: for tests, reports and pictures without a viewer."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from rerun.chunk import RrdReader


def read_rrd(path: Path | str) -> dict[str, Any]:
    """An ``.rrd`` read back: ``{entity: {"static": {component: values}, "time_s": array,
    component: array}}`` with the temporal rows of every chunk concatenated in time order
    (one row per time, flattened), plus ``"__blueprint__"``: the blueprint store's entity
    paths. Reads with ``rerun.chunk.RrdReader`` (pyarrow), no viewer needed."""

    reader = RrdReader(str(path))
    out: dict = {}
    for chunk in reader.stream(store=reader.recordings()[0]).to_chunks():
        batch = chunk.to_record_batch()
        entry = out.setdefault(str(chunk.entity_path), {"static": {}})
        data = [n for n in batch.schema.names if ":" in n]
        if chunk.is_static:
            for name in data:
                entry["static"][name] = batch.column(name).to_pylist()
            continue
        times = batch.column("sim_time").cast("int64").to_numpy() * 1e-9
        entry.setdefault("time_s", []).append(times)
        for name in data:
            entry.setdefault(name, []).append(batch.column(name).to_pylist())
    for entry in out.values():
        if "time_s" not in entry:
            continue
        order = np.argsort(np.concatenate(entry["time_s"]), kind="stable")
        entry["time_s"] = np.concatenate(entry["time_s"])[order]
        for name in [n for n in entry if ":" in n]:
            rows = [row for part in entry[name] for row in part]
            flat = [np.asarray(rows[i]).ravel() for i in order]
            if len({len(r) for r in flat}) > 1:  # blobs of differing sizes: video samples
                entry[name] = np.empty(len(flat), dtype=object)
                entry[name][:] = flat
            else:
                entry[name] = np.array(flat)
    out["__blueprint__"] = {
        str(c.entity_path)
        for store in reader.blueprints()
        for c in reader.stream(store=store).to_chunks()
    }
    return out
