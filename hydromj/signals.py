"""Holding SIGINT and SIGTERM back over a stretch that must not be cut in two (a chunk handed
to every sink, the files closed, numba's compile), then delivering them, so an interrupt is
honoured whenever it comes, just not in the middle of those."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def held_signals() -> Iterator[None]:
    """Inside, SIGINT/SIGTERM are only noted; on the way out the first one noted is raised
    again, to the handler that was there before (KeyboardInterrupt, the CLI's own...).
    Outside the main thread, where Python runs no signal handler, it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {s: signal.signal(s, lambda n, _frame: caught.append(n)) for s in HELD_SIGNALS}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if caught:
            signal.raise_signal(caught[0])
