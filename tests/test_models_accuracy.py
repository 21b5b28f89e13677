"""Accuracy of the -v0 rod (flex on MuJoCo 4, cable on MuJoCo 3) against the closed-form elastica.

The chain rod, the default, has its own bars in tests/test_models_chain.py. Static shape: the
settled tip of the MuJoCo arm, reached by rotating slowly from alpha = 0, is
within 0.5 % of l of the analytical stable-branch equilibrium (softarm_env.elastica.clamp) at the
default resolution, for P/Pcr in 0.1-8 and alpha on the stable branch up to 0.9 alpha_s (next to
the fold the tip moves as sqrt(alpha_s - alpha), so any model error is amplified without bound).
Convergence: the error falls as N^-2 (clamp point at the midpoint of the clamped root edge).
"""

import math

import numpy as np
import pytest

from softarm_env.elastica import clamp
from softarm_env.experiments import static_equilibrium

TIP_TOL = 5e-3  # of l
OUT_OF_PLANE_TOL = 1e-6  # of l


def _alpha(load_ratio, fraction):
    """fraction of the stable branch: of alpha_s for P > Pcr, of a full turn otherwise."""
    return fraction * (clamp.snap_angle(load_ratio) if load_ratio > 1.0 else 2 * math.pi)


def _check_static(load_ratio, alpha, **kw):
    sim = static_equilibrium(load_ratio, alpha, backend=None, **kw)
    ref = clamp.stable_equilibrium(load_ratio, alpha)
    err = float(np.hypot(*(sim.tip - ref.tip)))
    assert err < TIP_TOL, f"P/Pcr={load_ratio}, alpha={alpha / math.pi:.3f} pi: tip error {err:.2e} l"
    # Moment balance M(0) = -P x: the measured clamp torque against the analysis, 1 % of P l.
    assert sim.clamp_moment == pytest.approx(ref.clamp_moment, abs=1e-2)
    assert sim.out_of_plane < OUT_OF_PLANE_TOL
    assert sim.residual_speed < 1e-4
    return err


@pytest.mark.parametrize("load_ratio, fraction", [(0.1, 0.3), (3.0, 0.9), (8.0, 0.9)])
def test_static_tip_default_resolution(load_ratio, fraction):
    _check_static(load_ratio, _alpha(load_ratio, fraction))


@pytest.mark.slow
@pytest.mark.parametrize("load_ratio", [0.1, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0])
@pytest.mark.parametrize("fraction", [0.25, 0.5, 0.75, 0.9])
def test_static_tip_sweep(load_ratio, fraction):
    if load_ratio == 1.0 and fraction == 0.5:
        fraction = 0.45  # alpha = pi at P = Pcr is the bifurcation point of the straight rod
    _check_static(load_ratio, _alpha(load_ratio, fraction))


def test_convergence_order():
    """Error against the element count at P/Pcr = 3, alpha = pi: second order (observed >= 1.6)."""
    alpha = math.pi
    ref = clamp.stable_equilibrium(3.0, alpha)
    errs = []
    for n in (10, 20):
        sim = static_equilibrium(3.0, alpha, backend=None, n_elements=n)
        errs.append(float(np.hypot(*(sim.tip - ref.tip))))
    order = math.log(errs[0] / errs[1]) / math.log(2.0)
    assert errs[1] < errs[0]
    assert order > 1.6, f"errors {errs}, observed order {order:.2f}"


@pytest.mark.slow
def test_convergence_order_fine():
    alpha = 0.9 * clamp.snap_angle(5.0)
    ref = clamp.stable_equilibrium(5.0, alpha)
    errs = [
        float(np.hypot(*(static_equilibrium(5.0, alpha, backend=None, n_elements=n).tip - ref.tip)))
        for n in (10, 20, 40)
    ]
    orders = [math.log(errs[i] / errs[i + 1]) / math.log(2.0) for i in range(2)]
    assert min(orders) > 1.5, f"errors {errs}, orders {orders}"


def test_scaling_only_load_ratio_matters():
    """Two presets at the same P/Pcr give the same dimensionless equilibrium."""
    a = 0.7 * math.pi
    s1 = static_equilibrium(2.0, a, backend=None, n_elements=12, preset="catapult_short")
    s2 = static_equilibrium(2.0, a, backend=None, n_elements=12, preset="sleeve_carbon")
    assert s1.tip == pytest.approx(s2.tip, abs=2e-4)
    assert s1.clamp_moment == pytest.approx(s2.clamp_moment, abs=2e-4)
