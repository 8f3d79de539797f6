"""Many runs in one process: :func:`run_batch` runs run descriptions of any machine (the
elbow's :class:`~hydromj.spec.RunSpec`, a circuit's :class:`~hydromj.machine_spec.MachineSpec`,
an arm's :class:`~hydromj.arm_spec.ArmSpec`), on a pool of threads if asked.

The compiled tick loop (:mod:`hydromj.sim.compiled_loop`) runs a chunk of ticks without the
GIL: measurement, controller, MuJoCo's steps with the hydraulics inside them. Simulations on
different threads share nothing (the callbacks are pure functions of the model and data
MuJoCo hands them), so threads scale, and each run is exactly what ``spec.build().run()``
gives alone, whatever the thread count or the mix of specs. Runs the compiled loop cannot
take (a Python driver, a controller of the user's, an arm's controller) hold the GIL every
tick, as before.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from typing import Any

from hydromj.descriptions import RunDescription
from hydromj.errors import HydromjError, ParameterError
from hydromj.machine_spec import MachineSpec
from hydromj.sim.recorder import Result
from hydromj.spec import RunSpec

DEFAULT_THREADS = os.cpu_count() or 1
"""Threads when none are asked for and every run takes the compiled loop: one per core
(measured: README, "Performance"). Runs on the Python loop hold the GIL every tick, and two
threads of them ran at half the speed of one: those batches take one thread."""


def ticks_compiled(spec: RunDescription) -> bool:
    """Whether ``spec``'s run takes a compiled tick loop, read from the spec without building
    it (:meth:`RunSpec.ticks_compiled <hydromj.spec.RunSpec.ticks_compiled>`,
    :meth:`MachineSpec.ticks_compiled <hydromj.machine_spec.MachineSpec.ticks_compiled>`)."""
    return spec.ticks_compiled()


def default_threads(specs: Sequence[RunDescription]) -> int:
    """:data:`DEFAULT_THREADS` when every run ticks compiled, else one."""
    return DEFAULT_THREADS if all(ticks_compiled(spec) for spec in specs) else 1


def run_one(spec: RunDescription, keep_traces: bool = True) -> Result:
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


def _run_kept(spec: RunDescription, keep_traces: bool, each) -> Any:
    result = run_one(spec, keep_traces)
    return result if each is None else each(spec, result)


def run_batch(
    specs: Sequence[RunDescription],
    threads: int | None = None,
    *,
    keep_traces: bool = True,
    progress: Callable[[int, int], None] | None = None,
    each: Callable[[RunDescription, Result], Any] | None = None,
) -> list[Any]:
    """Run every spec and return the Results in the specs' order. ``threads`` None picks the
    fastest measured choice (:func:`default_threads`); a failing run is reported in its own
    Result (``error``) and leaves the others alone. ``progress(done, total)`` is called as
    runs finish.

    Every Result holds its whole traces (about 0.3 MiB per simulated second); for many or
    long runs, ``each(spec, result)`` returns what to keep of a run instead (its metrics,
    say), called as the run ends: then the list holds those, and at most one run's traces
    per thread are in memory at a time."""
    specs = list(specs)
    for k, spec in enumerate(specs):
        if not isinstance(spec, RunSpec | MachineSpec):
            raise ParameterError(
                f"run_batch: item {k} is a {type(spec).__name__}; every item must be a run "
                "description (RunSpec, MachineSpec or ArmSpec)"
            )
    count = default_threads(specs) if threads is None else threads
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
