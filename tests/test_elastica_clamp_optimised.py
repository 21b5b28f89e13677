"""Fast stable-branch path (used inside env.step): accuracy against the exact solution over the domain."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softarm_env.elastica import clamp as ec
from softarm_env.elastica import stable_branch_state, stable_equilibrium
from softarm_env.elastica.clamp_fast import MAX_LOAD_RATIO, snap_angle_fast

PI = math.pi
TOL = 1e-6  # required accuracy of the tip, in units of l


def _exact(r, a):
    eq = stable_equilibrium(r, a)
    return np.array([eq.tip[0], eq.tip[1], eq.tip_rotation, eq.clamp_moment])


def _fast(r, a, **kw):
    st = stable_branch_state(r, a, **kw)
    return np.stack([st.x, st.y, st.tip_rotation, st.clamp_moment], axis=-1)


def _domain_points(n, seed, r_max=16.0):
    rng = np.random.default_rng(seed)
    r = np.concatenate([rng.uniform(0.01, r_max, n), 1.0 + rng.uniform(-1e-3, 1e-3, n // 10)])
    frac = rng.uniform(0.0, 1.0, r.size)
    top = np.array([ec.snap_angle(v) - 1e-9 if v > 1.0 else 2 * PI for v in r])
    return r, frac * top


@pytest.mark.parametrize("seed", [0, 1])
def test_fast_matches_exact_over_domain(seed):
    """Random P/Pcr in (0, 16] (plus a cluster at Pcr), alpha over the whole stable branch."""
    r, a = _domain_points(200, seed)
    fast = _fast(r, a)
    exact = np.array([_exact(v, x) for v, x in zip(r, a)])
    tip_err = np.hypot(*(fast[:, :2] - exact[:, :2]).T)
    assert tip_err.max() < TOL
    assert np.max(np.abs(fast[:, 2:] - exact[:, 2:])) < TOL
    # in fact the fast path is the exact solution (Newton converged on the closed form)
    assert tip_err.max() < 1e-9


def test_fast_up_to_the_largest_tabulated_load():
    rng = np.random.default_rng(5)
    r = rng.uniform(16.0, MAX_LOAD_RATIO, 60)
    a = rng.uniform(0.0, 1.0, 60) * np.array([ec.snap_angle(v) - 1e-9 for v in r])
    exact = np.array([_exact(v, x) for v, x in zip(r, a)])
    assert np.max(np.abs(_fast(r, a) - exact)) < 1e-9


@pytest.mark.parametrize("load_ratio", [1.0 + 1e-5, 1.01, 1.5, 3.0, 7.795, 9.161, 16.0, 25.0])
def test_fast_near_the_fold(load_ratio):
    """The tip has a square-root singularity in alpha at alpha_s: check ever closer approaches."""
    a_s = ec.snap_angle(load_ratio)
    gaps = 10.0 ** -np.arange(1, 10)
    a = a_s - gaps
    exact = np.array([_exact(load_ratio, x) for x in a])
    fast = _fast(np.full(a.size, load_ratio), a)
    assert np.max(np.abs(fast - exact)) < TOL
    assert snap_angle_fast(load_ratio) == pytest.approx(a_s, abs=1e-11)
    assert snap_angle_fast(load_ratio) <= a_s + 1e-13


def test_fast_at_the_tabulated_fold_angle():
    """alpha = snap_angle_fast(P) is always accepted (the env clamps to it) and gives the verge of snap."""
    r = np.concatenate([1.0 + np.geomspace(1e-6, 1.0, 12), np.linspace(2.0, MAX_LOAD_RATIO, 24)])
    a_s = snap_angle_fast(r)
    batch = _fast(r, a_s)
    for i, v in enumerate(r):
        verge = ec.snap_configuration(v)
        single = _fast(float(v), float(a_s[i]))
        np.testing.assert_allclose(single, batch[i], atol=1e-12)
        np.testing.assert_allclose(batch[i, :2], verge.tip, atol=1e-6)
    with pytest.raises(ValueError, match="alpha_s"):
        stable_branch_state(3.0, float(snap_angle_fast(3.0)) + 1e-8)
    assert np.all(np.isinf(snap_angle_fast(np.array([0.2, 1.0]))))
    with pytest.raises(ValueError, match="load_ratio"):
        snap_angle_fast(0.0)


def test_fast_scalar_and_batch_agree_and_shapes():
    r, a = _domain_points(40, 7)
    batch = _fast(r, a)
    single = np.array([_fast(float(v), float(x)) for v, x in zip(r, a)])
    np.testing.assert_allclose(single, batch, atol=1e-13)
    st = stable_branch_state(3.0, np.linspace(0.0, 4.0, 12).reshape(3, 4))
    assert st.x.shape == (3, 4) and st.tip_angle.shape == (3, 4)
    st = stable_branch_state(2.0, 1.0)
    assert st.x.shape == () and float(st.y) == pytest.approx(float(stable_equilibrium(2.0, 1.0).tip[1]), abs=1e-12)


def test_fast_symmetries_and_mirrored_branch():
    """alpha -> -alpha gives x -> -x; P <= Pcr is 2 pi periodic; the mirrored branch at alpha is the
    mirror image of the primary branch at 2 pi - alpha."""
    r = np.array([0.3, 0.9, 1.0, 2.0, 8.0, 15.0])
    a = np.array([0.7, 2.5, 3.0, 3.5, 5.0, 5.5])
    top = np.array([ec.snap_angle(v) if v > 1 else np.inf for v in r])
    a = np.minimum(a, top - 1e-3)
    p = _fast(r, a)
    m = _fast(r, -a)
    np.testing.assert_allclose(m[:, 0], -p[:, 0], atol=1e-13)
    np.testing.assert_allclose(m[:, 1], p[:, 1], atol=1e-13)
    np.testing.assert_allclose(m[:, 2], -p[:, 2], atol=1e-13)
    low = r <= 1.0
    np.testing.assert_allclose(_fast(r[low], a[low] + 4 * PI), p[low], atol=1e-12)
    mir = _fast(r, 2 * PI - a, branch="mirrored")
    np.testing.assert_allclose(mir[:, 0], -p[:, 0], atol=1e-12)
    np.testing.assert_allclose(mir[:, 1], p[:, 1], atol=1e-12)
    np.testing.assert_allclose(mir[:, 3], -p[:, 3], atol=1e-12)
    # the snap lands on the mirrored branch
    dest = ec.snap_destination(3.0)
    st = stable_branch_state(3.0, dest.alpha, branch="mirrored")
    np.testing.assert_allclose([float(st.x), float(st.y)], dest.tip, atol=1e-10)
    assert float(st.tip_angle) == pytest.approx(dest.tip_angle, abs=1e-9)


def test_fast_singular_point_at_critical_load():
    """At P = Pcr, alpha = pi the tip is a cube-root function of alpha: no double-precision solve
    can resolve it better than ~eps^(1/3) ~ 1e-5 l; both paths stay within that."""
    np.testing.assert_allclose(_fast(1.0, PI)[:2], [0.0, 1.0], atol=1e-5)
    np.testing.assert_allclose(_exact(1.0, PI)[:2], [0.0, 1.0], atol=1e-5)


def test_fast_bad_input():
    with pytest.raises(ValueError, match="alpha_s"):
        stable_branch_state(3.0, 1.4 * PI)
    with pytest.raises(ValueError, match="alpha_s"):
        stable_branch_state(np.array([3.0, 3.0]), np.array([1.0, 1.4 * PI]))
    with pytest.raises(ValueError, match="alpha_s"):
        stable_branch_state(3.0, 0.5 * PI, branch="mirrored")
    for bad in (0.0, -2.0, float("nan"), MAX_LOAD_RATIO + 1):
        with pytest.raises(ValueError, match="load_ratio"):
            stable_branch_state(bad, 1.0)
        with pytest.raises(ValueError, match="load_ratio"):
            stable_branch_state(np.array([1.0, bad]), 1.0)
    with pytest.raises(ValueError, match="alpha"):
        stable_branch_state(2.0, float("nan"))
    with pytest.raises(ValueError, match="branch"):
        stable_branch_state(2.0, 1.0, branch="other")


def test_just_above_critical_load_converges_at_the_noise_floor():
    """P/Pcr within 1e-7 of 1: Newton flickers on ~1e-11 rad of evaluation noise; the state is
    still returned (scalar and vectorised paths) and agrees with the exact equilibrium."""
    from softarm_env.elastica import stable_equilibrium

    cases = [(1.0000000177836368, 0.8519584575078272), (1.0000000578620265, 1.0628404039932133)]
    for r, a in cases:
        st = stable_branch_state(r, a)
        ref = stable_equilibrium(r, a)
        assert abs(float(st.x) - ref.tip[0]) < 1e-8 and abs(float(st.y) - ref.tip[1]) < 1e-8
    rs, As = np.array([c[0] for c in cases] + [2.0]), np.array([c[1] for c in cases] + [1.0])
    vec = stable_branch_state(rs, As)
    assert np.all(np.isfinite(vec.x)) and np.all(np.isfinite(vec.y))


def test_steep_branch_near_the_largest_load_is_not_taken_for_the_fold():
    """At P/Pcr ~ 25 and small alpha, d alpha / d psi ~ 1e3: the converged residual (~1e-9 rad)
    is one psi-ulp, not a missing equilibrium (it used to raise 'past the snap-back fold')."""
    r = 24.905121433679867
    alphas = np.linspace(-3.0, 3.0, 401)
    vec = stable_branch_state(np.full_like(alphas, r), alphas)
    for a in (-0.8076712422992741, 0.8076712422992741):
        st = stable_branch_state(r, a)
        ref = stable_equilibrium(r, a)
        assert abs(float(st.x) - ref.tip[0]) < 1e-8 and abs(float(st.y) - ref.tip[1]) < 1e-8
    assert np.all(np.isfinite(vec.x))
