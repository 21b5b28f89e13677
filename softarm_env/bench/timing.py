"""Machine facts recorded with every benchmark run (load average, usable cores)."""

from __future__ import annotations

import os

__all__ = ["load_average", "cpu_count"]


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
