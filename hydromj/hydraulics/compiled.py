"""The fast path: numba-compiled twins of the hydraulic step, built from the same functions
as the plain path (:mod:`truth_model`, :mod:`integrator`), so the two cannot drift apart.

Compiled code is cached on disk. numba checks only the timestamp of the compiled function's
own file, not of the functions it inlines, so a hash of every source file the compiled code
uses guards the cache: when any of them changes, the cache entries are removed before
compiling.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from functools import cache
from pathlib import Path

from hydromj.errors import ParameterError
from hydromj.hydraulics import (
    circuit,
    circuit_block,
    circuit_layout,
    circuit_rotor,
    circuit_step,
    cylinder,
    fluid,
    integrator,
    layout,
    linalg,
    rotor,
    spool_valve,
    supply,
    truth_model,
)
from hydromj.hydraulics.jit import numba_available

_SOURCES = (
    truth_model,
    rotor,
    integrator,
    linalg,
    layout,
    fluid,
    circuit,
    circuit_block,
    circuit_layout,
    circuit_rotor,
    circuit_step,
    cylinder,
    spool_valve,
    supply,
)
"""Every module whose functions the compiled paths inline: an edit to any of them
invalidates the cache (numba's own check sees only the compiled function's file)."""


def _source_hash() -> str:
    digest = hashlib.sha256()
    for module in _SOURCES:
        digest.update(Path(module.__file__).read_bytes())
    return digest.hexdigest()[:16]


def _locator(module_file: str):
    """numba's cache locator for ``module_file``'s functions: the first of its locators that
    applies (``NUMBA_CACHE_DIR``'s folder for it when set, else the module's
    ``__pycache__`` when writable, else the user-wide one), as numba picks it; None if none
    can be found in this numba."""
    try:
        from numba.core.caching import FunctionCache

        locators = FunctionCache._impl_class._locator_classes
    except (ImportError, AttributeError):
        return None
    for locator in locators:
        try:
            found = locator.from_function(cache_dir, module_file)
        except Exception:  # a locator for other settings (IPython, zip files)
            continue
        if found is not None:
            return found
    return None


def cache_dir(module_file: str) -> Path:
    """The folder numba keeps the cache of ``module_file``'s functions in."""
    found = _locator(module_file)
    return (
        Path(found.get_cache_path())
        if found is not None
        else Path(module_file).parent / "__pycache__"
    )


def guard_cache(module_file: str, extra: str = "", stale: str | None = None) -> None:
    """Drop numba cache entries (``stale``: a glob, default every entry of that module)
    where numba keeps them for ``module_file``, if the sources they inline, or ``extra``
    (e.g. a MuJoCo struct offset), changed since they were written."""
    path = Path(module_file)
    folder = cache_dir(module_file)
    stamp = folder / f"{path.stem}.sources"
    current = _source_hash() + extra
    try:
        if stamp.read_text() == current:
            return
    except OSError:
        pass
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for entry in folder.glob(stale or f"{path.stem}.*.nb[ic]"):
            entry.unlink()
        stamp.write_text(current)
    except OSError:  # a read-only install: numba then compiles without a cache
        pass


def cache_is_fresh(
    module_file: str, functions: tuple[str, ...], extra: str = "", source: str | None = None
) -> bool:
    """True when numba's cache for ``module_file`` (its guard's stamp) was written from the
    present sources and ``extra``, and holds, for each of ``functions`` of ``source``
    (default ``module_file``), an index numba itself will take as current: a start then
    loads and compiles nothing. Reads numba's index files as numba does; anything
    unexpected is False."""
    import pickle

    import numba

    path, source = Path(module_file), source or module_file
    folder = cache_dir(module_file)

    def current(index: Path, expected: bytes) -> bool:
        with open(index, "rb") as f:
            if pickle.load(f) != numba.__version__:
                return False
            stamp, _ = pickle.loads(f.read())
        return stamp == expected

    try:
        if (folder / f"{path.stem}.sources").read_text() != _source_hash() + extra:
            return False
        expected = _locator(source).get_source_stamp()
        stem = Path(source).stem
        return all(
            any(current(index, expected) for index in folder.glob(f"{stem}.{name}-*.nbi"))
            for name in functions
        )
    except Exception:  # no stamp, no locator, an index numba would not read either
        return False


NO_CACHE = "HYDROMJ_NUMBA_CACHE"
"""Set to ``0`` in the environment to compile the fast path without numba's disk cache
(what a process falls back on when the cache cannot be written: a full disk)."""


def caching() -> bool:
    """Whether the compiled functions use numba's disk cache (see :data:`NO_CACHE`)."""
    return os.environ.get(NO_CACHE, "1") != "0"


def clear_cache(module_file: str) -> None:
    """Remove every numba cache entry (and the guard's stamp) where numba keeps them for
    ``module_file``: the next compile starts afresh (an unreadable cache is dropped so)."""
    folder = cache_dir(module_file)
    for entry in [*folder.glob("*.nb[ic]"), *folder.glob("*.sources")]:
        try:
            entry.unlink()
        except OSError:
            pass


def _compile(function: Callable) -> Callable:
    if not numba_available():
        raise ParameterError("the fast path needs numba (pip install numba); use the plain path")
    import numba

    # numba files the entries under the compiled function's own module (integrator.*), so
    # the guard clears every entry of this package's cache folder.
    guard_cache(__file__, stale="*.nb[ic]")
    return numba.njit(cache=caching())(function)


@cache
def compiled_advance() -> Callable:
    """``integrator.advance`` compiled (seconds the first time, then from the disk cache)."""
    return _compile(integrator.advance)


@cache
def compiled_step_circuit() -> Callable:
    """``circuit_step.step_circuit`` compiled: a whole circuit's step inside MuJoCo."""
    return _compile(circuit_step.step_circuit)


@cache
def compiled_circuit_readings() -> Callable:
    """``circuit_step.circuit_readings`` compiled: what a circuit run records each tick."""
    return _compile(circuit_step.circuit_readings)


@cache
def compiled_step_activation() -> Callable:
    """``integrator.step_activation`` compiled: the whole per-step actuator update."""
    return _compile(integrator.step_activation)
