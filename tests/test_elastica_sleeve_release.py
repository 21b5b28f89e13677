"""Sudden release from the sliding sleeve (thesis ch. 11-12): solver quality, limits, scaling.

Published transition loads p_tr = 9.87 (15 deg), 3.74 (30), 1.84 (45), 0.946 (60) are used here
only to place loads "well below" (0.5 p_tr) and "well above" (1.4 p_tr) the transition.
"""

import math

import numpy as np
import pytest
from scipy import integrate

from softarm_env.elastica import simulate_release, simulate_release_physical
from softarm_env.elastica.sleeve import ENERGY_TOLERANCE

P_TR = {15: 9.87, 30: 3.74, 45: 1.84, 60: 0.946}


@pytest.mark.parametrize(
    "deg, factor", [(15, 0.6), (15, 1.5), (30, 0.999), (45, 1.001), (60, 0.5), (60, 1.5), (75, 0.5)]
)
def test_energy_balance_and_switch_jumps(deg, factor):
    """Eq. (12.16): |E + D - E0| / (m g ell0) < 2e-4 at every step. Eq. (12.15): the jumps of ell at
    the regime switches stay below 5e-5 relative (ell - x_bar = 0.6 y_bar^2/ell: 1.5e-5 at the
    switch), and the jump of ell' below 1e-2 relative to the mass speed. Relative to ell' itself the
    first switch (after the release, both velocity components still in free fall) gives
    Delta ell'/ell' = 1.2 (y_bar/x_bar) (y_bar'/x_bar') = 1.2 tan(alpha)/200: < 1e-2 up to 45 deg as
    the thesis prints, 1.04e-2 at 60 deg; later switches can happen where ell' ~ 0, where that
    ratio is meaningless."""
    p = factor * P_TR.get(deg, 0.4)
    r = simulate_release(p, math.radians(deg), max_step=0.05)
    assert r.energy_residual_max < ENERGY_TOLERANCE
    assert r.energy_residual.max() == r.energy_residual_max
    assert r.switch_tau.size >= 1 and not r.full_regime[0]
    assert np.max(r.switch_length_jumps) < 5e-5
    assert np.max(r.switch_rate_jumps_speed) < 1e-2
    assert r.switch_rate_jumps[0] == pytest.approx(1.2 * math.tan(math.radians(deg)) / 200, rel=0.03)
    if deg <= 45:
        assert r.switch_rate_jumps[0] < 1e-2
    # the dissipated energy is positive: the residual is not trivially small
    assert r.lam[-1] != 1.0


def test_energy_is_conserved_without_damping():
    r = simulate_release(2.0, math.radians(30), 0.0, tau_max=30.0, max_step=0.05)
    assert r.energy_residual_max < 1e-6


def test_vertical_release_stays_straight_and_slides_in():
    """alpha = 0: no transverse load, the rod stays straight and falls in: lambda'' = -1 - upsilon lambda'."""
    p, zeta = 2.0, 0.04
    r = simulate_release(p, 0.0, zeta)
    assert r.outcome == "injection" and r.terminated_by == "injection"
    assert np.all(r.y_bar == 0.0) and np.all(r.xi == 0.0)
    assert not r.full_regime.any()

    def rhs(t, z):
        lam, v = z
        return [v, -1.0 - 2 * math.sqrt(3) * zeta / math.sqrt(p * lam**3) * v]

    ref = integrate.solve_ivp(rhs, (0, r.tau[-1]), [1.0, 0.0], t_eval=r.tau, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(r.lam, ref.y[0], atol=1e-7)
    np.testing.assert_allclose(r.lam_dot, ref.y[1], atol=1e-6)
    assert r.lam[-1] == pytest.approx(0.05, abs=1e-9)


@pytest.mark.parametrize("deg", [15, 30, 45, 60])
def test_injection_well_below_and_ejection_well_above(deg):
    a = math.radians(deg)
    # 0.5 p_tr: below the ejection windows that open at 0.56 p_tr (15 deg) and 0.61 p_tr (20 deg)
    below = simulate_release(0.5 * P_TR[deg], a, max_step=0.1)
    above = simulate_release(1.4 * P_TR[deg], a, max_step=0.1)
    assert below.outcome == "injection" and below.lam[-1] <= 0.05 + 1e-9
    assert above.outcome == "ejection"
    assert above.terminated_by in ("length_ratio", "fold")


@pytest.mark.parametrize("deg", [90, 100, 135, 180])
def test_downward_sleeves_always_eject(deg):
    # gravity has an outward axial component (or none, at 90 deg, where the configurational force wins)
    for p in (0.1, 3.0):
        r = simulate_release(p, math.radians(deg), max_step=0.1)
        assert r.outcome == "ejection"
        assert r.lam.min() >= 1.0 - 1e-12


def test_initial_state_and_observables():
    a = math.radians(30)
    r = simulate_release(3.0, a, max_step=0.01)
    assert (r.xi[0], r.eta[0]) == pytest.approx((math.sin(a), math.cos(a)), abs=1e-15)
    assert r.lam[0] == 1.0 and r.lam_dot[0] == 0.0 and r.R[0] == 0.0
    # lam_dot is the derivative of lam (centred differences, away from the regime switches where
    # lambda jumps by ~1.5e-5)
    d = (r.lam[2:] - r.lam[:-2]) / (r.tau[2:] - r.tau[:-2])
    same = r.full_regime[2:] & r.full_regime[1:-1] & r.full_regime[:-2]
    assert same.sum() > 100
    np.testing.assert_allclose(d[same], r.lam_dot[1:-1][same], atol=2e-3)
    # quasi-static check at late injection: the resultant tends to the weight, R / (m g) ~ 1
    assert 0.2 < np.median(r.R) < 5.0
    # beta is the clockwise direction of the rod's force on the mass; the axial part of that force is
    # the configurational force M^2/(2B) >= 0 (outward) in the full regime: cos(beta) >= 0
    assert np.all(np.cos(r.beta[r.full_regime]) >= -1e-12)


def test_small_displacement_regime_changes_nothing_measurable():
    # The thesis switches to eqs. (12.9) only for numerical reasons: with or without it the motion agrees.
    a = math.radians(45)
    r1 = simulate_release(1.2, a, max_step=0.02, tau_max=4.0)
    r2 = simulate_release(1.2, a, max_step=0.02, tau_max=4.0, small_displacement_regime=False)
    assert r2.switch_tau.size == 0 and r2.full_regime.all()
    lam2 = np.interp(r1.tau, r2.tau, r2.lam)
    assert np.max(np.abs(r1.lam - lam2)) < 1e-4


@pytest.mark.parametrize("deg, p", [(15, 3.0), (30, 1.87), (45, 0.92)])
def test_undamped_release_ends_ejected(deg, p):
    """Thesis footnote in ch. 13: without dissipation the rod ends ejected. In this model that holds
    for these loads: the undamped rod rebounds from deep inside the sleeve (lambda down to 0.12-0.3)
    and is thrown out within tau ~ 25. It is not universal here (long runs, tau_max = 1500,
    injection_ratio = 0.01, energy conserved to 1e-6): at 60 deg, p = 0.3 and 0.5 the rod is still
    oscillating at tau = 1500 (see the slow test below), and at 45 deg, p = 0.5 and 30 deg, p = 1.0
    it reaches lambda = 0.01 — without damping that is not a proven final injection."""
    r = simulate_release(p, math.radians(deg), 0.0, tau_max=100.0, injection_ratio=0.01, max_step=0.1)
    assert r.outcome == "ejection"
    assert r.lam.min() < 0.5  # it went deep in and came back
    assert r.energy_residual_max < 1e-6


def test_scaling_depends_only_on_dimensionless_groups():
    """Same p, alpha, zeta from different (m, g, B, ell0): identical dimensionless histories."""
    a = math.radians(30)
    ref = simulate_release(2.5, a, max_step=0.05, tau_max=8.0)
    for m, g, ell0 in [(0.05, 9.81, 0.4), (3.0, 1.62, 2.0), (1e-3, 100.0, 0.01)]:
        B = m * g * ell0**2 / 2.5
        T = math.sqrt(ell0 / g)
        r = simulate_release_physical(m, g, B, ell0, a, 0.04, max_step=0.05 * T, t_max=8.0 * T)
        assert r.p == pytest.approx(2.5, rel=1e-14)
        assert r.outcome == ref.outcome and r.terminated_by == ref.terminated_by
        # the step-size sequence differs by rounding only; compare on the reference samples
        assert r.tau[-1] == pytest.approx(ref.tau[-1], rel=1e-9)
        for key in ("lam", "lam_dot", "xi", "eta", "R"):
            got = np.interp(ref.tau, r.tau, getattr(r, key))
            np.testing.assert_allclose(got, getattr(ref, key), rtol=1e-6, atol=1e-6, err_msg=key)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(p=0.0),
        dict(p=-1.0),
        dict(p=np.nan),
        dict(damping_ratio=-0.01),
        dict(damping_ratio=np.nan),
        dict(alpha=-0.1),
        dict(alpha=math.pi + 1e-6),
        dict(alpha=np.nan),
        dict(length_ratio=1.0),
        dict(tau_max=0.0),
        dict(injection_ratio=1.0),
    ],
)
def test_release_rejects_bad_input(kwargs):
    args = dict(p=1.0, alpha=0.5, damping_ratio=0.04) | kwargs
    name = next(iter(kwargs))
    with pytest.raises(ValueError, match=name):
        simulate_release(**args)


def test_release_accepts_alpha_up_to_pi():
    assert simulate_release(1.0, math.pi, max_step=0.1).outcome == "ejection"


@pytest.mark.slow
def test_undamped_release_can_oscillate_for_long():
    """The documented exception to the thesis footnote: at 60 deg and p = 0.3 (~0.32 p_tr) the
    undamped rod neither injects nor ejects within tau = 200 (nor 1500, checked by hand); it keeps
    oscillating with lambda between ~0.25 and ~1, energy conserved."""
    r = simulate_release(0.3, math.radians(60), 0.0, tau_max=200.0, injection_ratio=0.01, max_step=0.5)
    assert r.outcome == "undecided" and r.terminated_by == "tau_max"
    assert 0.1 < r.lam.min() and r.lam.max() < 1.5
    assert r.energy_residual_max < 1e-5
