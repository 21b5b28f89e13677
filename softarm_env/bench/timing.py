"""Small timing helpers shared by the benchmark parts (wall-clock, best of repeats, machine load)."""

from __future__ import annotations

import os
import time

__all__ = ["best_of", "load_average", "cpu_count"]


def best_of(fn, repeat=3):
    """Smallest wall time [s] of ``repeat`` calls of ``fn()``.

    The minimum, not the mean, because the machine is shared: other processes only ever add time,
    so the minimum is the best estimate of the cost itself.
    """
    best = float("inf")
    for _ in range(max(1, int(repeat))):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def load_average():
    """1-minute load average of the machine (nan where the OS does not provide it)."""
    try:
        return float(os.getloadavg()[0])
    except (OSError, AttributeError):
        return float("nan")


def cpu_count():
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1
