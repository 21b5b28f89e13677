"""The Sleeve's p_tr(alpha) evaluator is bitwise ``exp(CubicSpline(alpha))``.

``transition_load_table`` returns an ``_ExpSpline`` that evaluates the spline's piecewise cubic in
plain Python (~1 us instead of ~7 us inside ``env.step``); it must reproduce scipy's
``PPoly.__call__`` and ``np.exp`` exactly, at interior points, on the nodes, at the clipped ends
and outside the range, because shipped agents see p_tr in their observation.
"""

import math

import numpy as np
from scipy.interpolate import CubicSpline

from softarm_env.envs.sleeve import _ExpSpline


def test_exp_spline_is_bitwise_scipy():
    lo, hi = math.radians(15.0), math.radians(60.0)
    k = np.arange(5)
    nodes = 0.5 * (lo + hi) - 0.5 * (hi - lo) * np.cos(math.pi * k / 4)  # as transition_load_table
    values = np.array([9.8646, 5.1, 3.7386, 1.8397, 0.94577])  # p_tr-like, falling with alpha
    spline = CubicSpline(nodes, np.log(values))
    f = _ExpSpline(spline, lo, hi)
    rng = np.random.default_rng(0)
    xs = np.concatenate(
        [rng.uniform(0.0, 2.0, 20000), nodes, np.nextafter(nodes, 0.0), np.nextafter(nodes, 9.0), [lo, hi, -1.0, 3.0]]
    )
    want = [float(np.exp(spline(min(max(a, lo), hi)))) for a in xs.tolist()]
    got = [f(a) for a in xs.tolist()]
    assert got == want
    assert f(nodes[2]) == float(np.exp(np.log(values[2])))  # interpolates the nodes
    assert f(lo) == f(0.0) and f(hi) == f(2.0)  # clipped to [lo, hi]
