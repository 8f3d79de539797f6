"""Many runs in one process: :func:`run_batch` runs RunSpecs, on a pool of threads if asked.

MuJoCo and the hydraulic step run in native code without the GIL (the callbacks are pure
functions of the model and data MuJoCo hands them, so simulations on different threads share
nothing); the controller's Python tick holds it. Each run is exactly what ``spec.build().run()``
gives alone, whatever the thread count or the mix of specs.

Measured (README, "Performance"): with a Python tick of ~55 µs against ~30 µs of native
stepping per 1 ms tick, two threads hand the GIL back and forth at every tick and run
*slower* than one (7.4 against 11.7 simulated s per wall s on 2 cores), so the default is
one thread; more cores pay across processes (Dask workers), or once the controller's tick is
compiled too.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from typing import Any

from hydromj.errors import HydromjError, ParameterError
from hydromj.sim.recorder import Result
from hydromj.spec import RunSpec

DEFAULT_THREADS = 1
"""Threads when none are asked for: one, because the GIL-bound tick makes more slower."""


def run_one(spec: RunSpec, keep_traces: bool = True) -> Result:
    """One spec, built and run; a run that fails (diverges, or cannot be built) is a Result
    with its ``error`` and the ticks computed before it, never an exception."""
    try:
        with spec.build() as sim:
            return sim.run(keep_traces=keep_traces)
    except Exception as exc:  # any failure of one run (MuJoCo's FatalError too) is its error
        partial = getattr(exc, "result", None)
        if isinstance(partial, Result):
            return partial
        message = str(exc) if isinstance(exc, HydromjError) else f"{type(exc).__name__}: {exc}"
        return Result(scene=spec.scene, traces={}, metadata={"spec": spec.to_dict()}, error=message)


def _run_kept(spec: RunSpec, keep_traces: bool, each) -> Any:
    result = run_one(spec, keep_traces)
    return result if each is None else each(spec, result)


def run_batch(
    specs: Sequence[RunSpec],
    threads: int | None = None,
    *,
    keep_traces: bool = True,
    progress: Callable[[int, int], None] | None = None,
    each: Callable[[RunSpec, Result], Any] | None = None,
) -> list[Any]:
    """Run every spec and return the Results in the specs' order. ``threads`` None picks the
    fastest measured choice (:data:`DEFAULT_THREADS`); a failing run is reported in its own
    Result (``error``) and leaves the others alone. ``progress(done, total)`` is called as
    runs finish.

    Every Result holds its whole traces (about 0.3 MiB per simulated second); for many or
    long runs, ``each(spec, result)`` returns what to keep of a run instead (its metrics,
    say), called as the run ends: then the list holds those, and at most one run's traces
    per thread are in memory at a time."""
    specs = list(specs)
    if not all(isinstance(s, RunSpec) for s in specs):
        raise ParameterError("run_batch: every item must be a RunSpec")
    count = DEFAULT_THREADS if threads is None else threads
    if not isinstance(count, int) or count < 1:
        raise ParameterError(f"run_batch: threads = {threads!r} must be a whole number >= 1")
    results: list[Any] = [None] * len(specs)
    with ThreadPoolExecutor(max_workers=min(count, max(1, len(specs)))) as pool:
        futures = {
            pool.submit(_run_kept, spec, keep_traces, each): k for k, spec in enumerate(specs)
        }
        for done, future in enumerate(as_completed(futures), start=1):
            results[futures[future]] = future.result()
            if progress is not None:
                progress(done, len(specs))
    return results
