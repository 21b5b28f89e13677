"""Cost of one call of the fast stable-branch path (used inside env.step), at batch sizes 1 and 1000.

Prints microseconds per call (median of repeats) and, for comparison in the same run, the cost of
the exact scalar solve (Brent on the closed form) it replaces. Run:

    .venv/bin/python scripts/profiling/bench_elastica_fast.py
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np

from softarm_env.elastica import clamp as ec
from softarm_env.elastica import clamp_fast


def _per_call(fn, number, repeat=7):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def main():
    t0 = time.perf_counter()
    clamp_fast._tables()
    print(f"table build (once per process): {1e3 * (time.perf_counter() - t0):.0f} ms")

    rng = np.random.default_rng(0)
    n = 1000
    r = rng.uniform(0.05, 16.0, n)
    top = np.where(r > 1.0, clamp_fast.snap_angle_fast(r) - 1e-6, 2 * math.pi)
    a = rng.uniform(0.0, 1.0, n) * top

    alpha_below_snap = ec.snap_angle(3.0) - 1e-8
    cases = [
        ("batch 1, P/Pcr = 0.5, alpha = 2.0", lambda: clamp_fast.stable_branch_state(0.5, 2.0)),
        ("batch 1, P/Pcr = 3, alpha = 3.0", lambda: clamp_fast.stable_branch_state(3.0, 3.0)),
        (
            "batch 1, P/Pcr = 3, alpha = alpha_s - 1e-8",
            lambda: clamp_fast.stable_branch_state(3.0, alpha_below_snap),
        ),
        ("batch 1, P/Pcr = 12, alpha = 5.0", lambda: clamp_fast.stable_branch_state(12.0, 5.0)),
        ("batch 1000, random over the domain", lambda: clamp_fast.stable_branch_state(r, a)),
        ("exact scalar (Brent), P/Pcr = 3, alpha = 3.0", lambda: ec.stable_tip_angle(3.0, 3.0)),
    ]
    print(f"{'case':48s} {'us/call':>10s} {'us/point':>10s}")
    for name, fn in cases:
        fn()
        number = 20 if "1000" in name else 300
        t = _per_call(fn, number)
        per_point = t / (n if "1000" in name else 1)
        print(f"{name:48s} {1e6 * t:10.1f} {1e6 * per_point:10.2f}")


if __name__ == "__main__":
    main()
