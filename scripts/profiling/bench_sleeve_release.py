"""Timing of the sliding-sleeve solver (prints figures; never asserts on time).

    python scripts/profiling/bench_sleeve_release.py

Reports, in one run so that ratios are comparable: the table build, one recorded release, N
releases one by one versus the same N as one vectorised batch, and one transition load.
"""

from __future__ import annotations

import math
import time

import numpy as np

from softarm_env.elastica import sleeve_family
from softarm_env.elastica import sleeve_release as sr
from softarm_env.elastica.sleeve import simulate_release
from softarm_env.elastica.sleeve_map import transition_load


def _batch(ps, alpha, rtol):
    one = np.ones_like(ps)
    prm = sr._Params(1.0 / ps, one, one, math.cos(alpha) * one, math.sin(alpha) * one, 0.04 * one)
    return sr.integrate_batch(
        prm,
        lam_in=sr.DEFAULT_INJECTION_RATIO,
        lam_out=sr.DEFAULT_LENGTH_RATIO,
        t_max=sr.DEFAULT_TAU_MAX,
        rtol=rtol,
        atol=rtol * 1e-2,
    )


def bench(n_batch=32, rtol=1e-8):
    """Print the timings; return them as a dict [s]."""
    out = {}
    sleeve_family.table.cache_clear()
    sleeve_family.fold.cache_clear()
    t0 = time.perf_counter()
    sleeve_family.table()
    out["table_build"] = time.perf_counter() - t0

    alpha = math.radians(30)
    t0 = time.perf_counter()
    r = simulate_release(3.74 * 1.001, alpha)
    out["simulate_release"] = time.perf_counter() - t0
    print(f"table build                     {out['table_build']:.3f} s")
    print(
        f"simulate_release (30 deg, 1.001 p_tr, recorded, max_step 0.01): {out['simulate_release']:.3f} s,"
        f" {r.n_steps} steps, outcome {r.outcome}, energy residual {r.energy_residual_max:.1e}"
    )

    ps = 3.74 * np.geomspace(0.5, 1.5, n_batch)
    t0 = time.perf_counter()
    steps = 0
    for p in ps:
        steps += int(_batch(np.array([p]), alpha, rtol).n_steps[0])
    out["sequential"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = _batch(ps, alpha, rtol)
    out["batched"] = time.perf_counter() - t0
    print(
        f"{n_batch} releases one by one        {out['sequential']:.2f} s ({steps} steps,"
        f" {1e6 * out['sequential'] / steps:.0f} us/step)"
    )
    print(
        f"{n_batch} releases as one batch      {out['batched']:.2f} s (longest member {res.n_steps.max()} steps);"
        f" speed-up x{out['sequential'] / out['batched']:.1f}"
    )

    t0 = time.perf_counter()
    tr = transition_load(alpha, processes=1, full_output=True)
    out["transition_load"] = time.perf_counter() - t0
    print(
        f"transition_load(30 deg), 1 process: {out['transition_load']:.2f} s, p_tr = {tr.p_tr:.4f},"
        f" {tr.n_releases} releases"
    )
    return out


if __name__ == "__main__":
    bench()
