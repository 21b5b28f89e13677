"""The elastica feature of SoftArmReach-v0, now and from a 2-D (P/Pcr, alpha) table: cost and accuracy.

    .venv/bin/python benchmarks/bench_reach_features.py

SoftArmReach changes its outer length, so its load ratio P/Pcr ~ l^2 changes every step and it
calls the exact solve ``branch_prediction`` (a Newton solve on the closed form) every step. This
benchmark measures the fix proposed to the environments' owner: 1-D ``BranchTable`` rows
(tabulated in alpha, as the catapult already uses) on a grid of load ratios over the env's
range, with linear interpolation between the two rows around P/Pcr (never across P/Pcr = 1,
where the branch structure changes). It prints, in the same run:

* the accuracy of the table against ``branch_prediction`` over random (P/Pcr, alpha) of the env;
* the cost of one call, warm (tight loop);
* the CPU time of a whole env step and of its elastica calls with the exact solve and with the
  table patched in (``softarm_env.envs.reach.branch_prediction`` replaced in this process only).
"""

from __future__ import annotations

import bisect
import math
import sys
import time

import numpy as np


class RatioBranchGrid:
    """Tip of the stable branch for any (P/Pcr, alpha) in [r_lo, r_hi], from BranchTable rows."""

    def __init__(self, r_lo, r_hi, rows=160, nodes=513):
        from softarm_env.envs.base import BranchTable

        r = np.linspace(r_lo, r_hi, rows)
        if r_lo < 1.0 < r_hi:  # rows exactly at both sides of the fold's appearance
            r = np.union1d(r, [1.0, 1.0 + 1e-6])
        self.r = r.tolist()
        self.tables = [BranchTable(float(x), n=nodes) for x in r]

    def predict(self, r, alpha, tip, prefer=None):
        i = min(max(bisect.bisect_right(self.r, r) - 1, 0), len(self.r) - 2)
        r0, r1 = self.r[i], self.r[i + 1]
        a = self.tables[i].predict(alpha, tip, prefer=prefer)
        if (r0 <= 1.0) != (r1 <= 1.0) or r1 == r0:
            return a
        b = self.tables[i + 1].predict(alpha, tip, prefer=a[2])
        if b[2] != a[2]:
            return a if r - r0 < r1 - r else b
        f = (r - r0) / (r1 - r0)
        return a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2]


def main():
    import gymnasium as gym

    import softarm_env  # noqa: F401
    import softarm_env.envs.reach as reach
    from softarm_env.envs.base import branch_prediction

    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
    from bench_env_breakdown import breakdown

    env = gym.make("SoftArmReach-v0").unwrapped
    l_min, l_max = env._length_range
    r_lo, r_hi = env.load_ratio_at(l_min), env.load_ratio_at(l_max)
    env.close()
    t0 = time.perf_counter()
    grid = RatioBranchGrid(max(r_lo, 1e-3), min(r_hi, 25.0))
    print(f"P/Pcr range of the env [{r_lo:.3f}, {r_hi:.3f}], table build {time.perf_counter() - t0:.2f} s")

    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(2000):
        r = rng.uniform(max(r_lo, 1e-3), min(r_hi, 25.0))
        a_s = float(softarm_env.elastica.clamp_fast.snap_angle_fast(r)) if r > 1 else math.pi
        alpha = rng.uniform(-0.98 * a_s, 0.98 * a_s)
        x, y, k = branch_prediction(r, alpha, None, prefer=0)
        u, v, j = grid.predict(r, alpha, None, prefer=0)
        worst = max(worst, math.hypot(x - u, y - v))
    print(f"largest tip difference table vs exact over 2000 random (P/Pcr, alpha): {worst:.1e} l")

    def per_call(fn, n=3000):
        best = math.inf
        for _ in range(5):
            t0 = time.thread_time()
            for _ in range(n):
                fn()
            best = min(best, (time.thread_time() - t0) / n)
        return 1e6 * best

    r_mid = 0.5 * (r_lo + r_hi)
    print(f"warm cost: branch_prediction {per_call(lambda: branch_prediction(r_mid, 1.0, (0.5, -0.5), prefer=0)):.1f} us, "
          f"table {per_call(lambda: grid.predict(r_mid, 1.0, (0.5, -0.5), prefer=0)):.1f} us")

    orig = reach.branch_prediction
    for rep in range(2):
        for name, fn in (("exact solve (now)", orig), ("2-D table", grid.predict)):
            reach.branch_prediction = fn
            b = breakdown("SoftArmReach-v0", 300)
            el = b["elastica (in _task_step/_observe)"]
            print(f"  {name:18s} env step {1e3 * b['total']:.3f} ms CPU, mj_step {1e3 * b['mj_step']:.3f} ms, "
                  f"overhead x{b['total'] / b['mj_step']:.3f}, elastica {1e6 * el:.0f} us ({100 * el / b['total']:.1f} %)")
    reach.branch_prediction = orig


if __name__ == "__main__":
    main()
