"""Property-based tests of the public analytical API (softarm_env.elastica.__all__).

Over valid inputs every result is finite and inside its documented range; over invalid ones
(out of range, non-finite, bools, numeric strings, other non-numbers) the call raises a ValueError
whose message starts with the parameter's name. The runs are derandomised and small, so the file
is reproducible and quick; the valid-input strategies sample load ratios log-uniformly as well as
uniformly, so that both ends of each range are exercised.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import softarm_env.elastica as E
from softarm_env.elastica._elliptic import LOAD_RATIO_RANGE, MAX_ABS_ANGLE, TWO_PI
from softarm_env.elastica.clamp_fast import MAX_LOAD_RATIO as FAST_MAX
from softarm_env.elastica.reach import ARM_LENGTH_RANGE
from softarm_env.elastica.sleeve_release import MIN_LOAD
from softarm_env.elastica.sleeve_static import K_HALF

PI = math.pi
R_MIN, R_MAX = LOAD_RATIO_RANGE

QUICK = settings(
    max_examples=25, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow]
)
SLOW = settings(QUICK, max_examples=6)


def log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: min(max(10.0**e, lo), hi))


def between(lo, hi, **kw):
    """Floats in [lo, hi], uniform and log-uniform (lo > 0), ends excluded as asked."""
    uni = st.floats(lo, hi, **kw)
    if lo <= 0.0:
        return uni
    log = log_uniform(lo, hi)
    if kw.get("exclude_min"):
        log = log.filter(lambda v: v > lo)
    return st.one_of(uni, log)


load_ratios = between(R_MIN, R_MAX)
# Where the closed form and the fast path agree to 1e-9 l (near the ends of LOAD_RATIO_RANGE
# the accuracy limits stated in ``_elliptic`` and ``test_tiny_tip_angles`` come in).
consistent_load_ratios = between(1e-4, FAST_MAX)
above_critical = between(1.0, R_MAX, exclude_min=True)
fast_load_ratios = between(R_MIN, FAST_MAX)
fraction = st.floats(-1.0, 1.0)


def _finite(*values):
    return all(np.all(np.isfinite(np.asarray(v, float))) for v in values)


def _stable_alpha(r, frac, turns=0):
    """A clamp angle on the stable branch: a fraction of [1e-3, alpha_s] above Pcr, of
    [1e-3, pi - 1e-3] plus ``turns`` turns below. It keeps 1e-3 rad from the straight rod (nearer,
    the accuracy limits stated in ``_elliptic`` and ``test_tiny_tip_angles`` apply) and from the
    inverted one, the singular point of the branch at P = Pcr (resolved to ~eps^(1/3) only)."""
    top = E.snap_angle(r) if r > 1.0 else PI - 1e-3
    a = math.copysign(1e-3 + abs(frac) * (top - 1e-3), frac)
    return a + TWO_PI * turns if r <= 1.0 else a


turns = st.integers(-1500, 1500)  # |alpha| <= 1e4 rad


# ----------------------------------------------------------------------------- valid inputs: clamp


@QUICK
@given(r=st.one_of(between(1.0, 1e300, exclude_min=True), log_uniform(1.0 + 1e-15, 1e4)))
def test_snap_angle_lies_in_pi_to_two_pi(r):
    """alpha_s in (pi, 2 pi] (eq. 4.2); it rounds to pi only within ~1e-11 of Pcr."""
    a = E.snap_angle(r)
    assert math.isfinite(a) and PI <= a <= TWO_PI
    if r >= 1.001:
        assert a > PI


@QUICK
@given(r1=above_critical, r2=st.one_of(above_critical, log_uniform(R_MAX, 1e12)))
def test_snap_angle_increases_with_the_load(r1, r2):
    lo, hi = sorted((r1, r2))
    # the closed form carries ~1e-12 rad of rounding noise near the fold
    assert E.snap_angle(lo) <= E.snap_angle(hi) + 1e-11


@QUICK
@given(r=load_ratios, frac=fraction, k=turns)
def test_stable_equilibrium_tip_in_unit_disk(r, frac, k):
    """The inextensible rod's tip stays within l of the clamp; the branch is stable; M(0) = -P x(l)."""
    alpha = _stable_alpha(r, frac, k)
    eq = E.stable_equilibrium(r, alpha)
    assert _finite(eq.tip, eq.polar, eq.tip_angle, eq.tip_rotation, eq.clamp_moment, eq.potential_energy)
    radius = math.hypot(*eq.tip)
    assert radius <= 1.0 + 1e-10
    assert eq.polar[0] == pytest.approx(radius, abs=1e-15)
    assert eq.clamp_moment == -eq.tip[0]
    assert eq.stable and eq.instability_index == 0 and eq.mode >= 1
    if alpha >= 0.0:
        assert 0.0 <= eq.polar[1] < TWO_PI
    else:
        assert -TWO_PI < eq.polar[1] <= 0.0
    if 1e-4 <= r <= FAST_MAX:
        mirror = E.stable_equilibrium(r, -alpha)
        np.testing.assert_allclose(mirror.tip, [-eq.tip[0], eq.tip[1]], rtol=0, atol=1e-9)


@QUICK
@given(r=consistent_load_ratios, frac=st.floats(-0.99, 0.99), k=turns)
def test_fast_branch_state_is_the_exact_equilibrium(r, frac, k):
    """``stable_branch_state`` solves the same closed form (away from the fold's square root)."""
    alpha = _stable_alpha(r, frac, k)
    st_ = E.stable_branch_state(r, alpha)
    assert _finite(st_.x, st_.y, st_.tip_rotation, st_.tip_angle)
    assert math.hypot(float(st_.x), float(st_.y)) <= 1.0 + 1e-10
    exact = E.stable_equilibrium(r, alpha).tip
    np.testing.assert_allclose([st_.x, st_.y], exact, rtol=0, atol=1e-9)


@QUICK
@given(
    r=st.lists(fast_load_ratios, min_size=1, max_size=6),
    frac=st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6),
)
def test_fast_branch_state_batch_in_unit_disk(r, frac):
    r = np.array(r)
    alpha = np.array([_stable_alpha(v, f) for v, f in zip(r, frac)])
    st_ = E.stable_branch_state(r, alpha)
    assert st_.x.shape == r.shape and _finite(st_.x, st_.y, st_.tip_rotation, st_.tip_angle)
    assert np.all(np.hypot(st_.x, st_.y) <= 1.0 + 1e-10)


@QUICK
@given(r=above_critical)
def test_snap_quantities_in_range(r):
    """Fold and release: E_R >= 0 (eq. 5.16, up to rounding), phi_s <= phi_max < 2 pi, tip in the disk."""
    e_r = E.energy_release(r)
    assert math.isfinite(e_r) and e_r >= -1e-12 * max(1.0, r)
    fold = E.snap_configuration(r)
    assert fold.alpha == E.snap_angle(r)
    assert math.hypot(*fold.tip) <= 1.0 + 1e-10
    phi_s, phi_m = E.phi_snap(r), E.phi_max(r)
    assert 0.0 <= phi_s < TWO_PI and 0.0 <= phi_m < TWO_PI
    assert phi_s <= phi_m + 1e-12


@QUICK
@given(r=between(1.0, FAST_MAX, exclude_min=True), t=st.floats(0.0, 1.0))
def test_energy_difference_is_antisymmetric_about_the_maxwell_line(r, t):
    """Delta E(2 pi - alpha) = -Delta E(alpha) on [2 pi - alpha_s, alpha_s] (eqs. 5.12-5.13).

    (Above ~100 Pcr the branch's tip angles near alpha = pi fall to ~1e-7 rad, where
    ``test_tiny_tip_angles`` applies.)"""
    a_s = E.snap_angle(r)
    alpha = (TWO_PI - a_s) + t * (2.0 * a_s - TWO_PI)
    alpha = min(max(alpha, TWO_PI - a_s), a_s)
    d = E.energy_difference(r, alpha)
    assert math.isfinite(d)
    scale = 1.0 + (0.5 * PI) ** 2 * r  # omega_l^2, the energy unit P l / (B / l)
    assert E.energy_difference(r, TWO_PI - alpha) == pytest.approx(-d, abs=1e-9 * scale)


@SLOW
@given(r=load_ratios)
def test_reach_extrema_within_one_length(r):
    ex = E.reach_extrema(r)
    assert _finite(ex.d_x, ex.d_y, ex.r_min, ex.alpha_x, ex.alpha_y, ex.alpha_r)
    assert 0.0 <= ex.r_min <= 1.0 + 1e-10 and 0.0 <= ex.d_x <= 1.0 + 1e-10 and -1.0 <= ex.d_y <= 1.0 + 1e-10
    top = E.snap_angle(r) if r > 1.0 else PI
    for a in (ex.alpha_x, ex.alpha_y, ex.alpha_r):
        assert 0.0 <= a <= top + 1e-12
    if ex.d_h is not None:
        assert 0.0 <= ex.d_h <= 1.0 + 1e-10 and 0.0 <= ex.alpha_h <= top + 1e-12


@QUICK
@given(r=between(R_MIN, 1.0), phi=st.floats(0.0, PI))
def test_radial_reach_puts_the_tip_on_the_ray(r, phi):
    rr = E.radial_reach(r, phi)
    assert 0.0 < rr.radius <= 1.0 + 1e-10
    eq = E.stable_equilibrium(r, rr.alpha)
    assert eq.polar[0] == pytest.approx(rr.radius, abs=1e-9)
    assert math.remainder(eq.polar[1] - phi, TWO_PI) == pytest.approx(0.0, abs=1e-7)


@SLOW
@given(r=between(0.05, FAST_MAX), n=st.integers(2, 9))
def test_compass_trajectory_within_one_length(r, n):
    tr = E.compass_trajectory(r, n)
    assert tr.alpha.shape == (n,)
    assert _finite(tr.x, tr.y, tr.radius, tr.phi, tr.tip_rotation, tr.clamp_moment)
    assert np.all(tr.radius <= 1.0 + 1e-10)


@SLOW
@given(phi=st.floats(0.3, 2.8), radius=st.floats(0.5, 4.0), lo=st.floats(0.5, 2.0), span=st.floats(0.5, 3.0))
def test_reaching_arm_within_its_range(phi, radius, lo, span):
    arm = E.reaching_arm(phi, radius, (lo, lo + span))
    assert lo <= arm.arm_length <= lo + span
    assert arm.load_ratio == pytest.approx((2.0 * arm.arm_length / PI) ** 2, rel=1e-15)
    assert math.isfinite(arm.error) and arm.error >= 0.0


@QUICK
@given(r=st.integers(1, 200), a=st.integers(-3, 3))
def test_ints_are_numbers(r, a):
    """Python and NumPy integers are accepted and give the float's result bit for bit."""
    # |a| <= 3 < alpha_s: inside every branch
    want = E.stable_equilibrium(float(r), float(a)).tip.tolist()
    assert E.stable_equilibrium(r, a).tip.tolist() == want
    assert E.stable_equilibrium(np.int64(r), np.int32(a)).tip.tolist() == want


@pytest.mark.parametrize("load_ratio, alpha", [(1e-6, 1e-7), (0.5, 1e-5), (0.5, 1e-7), (3.0, 1e-7), (25.0, 1e-9)])
def test_near_straight_accuracy(load_ratio, alpha):
    """Near the hanging rod the elastica is linear: x = alpha tanh(omega_l) / omega_l + O(alpha^3).

    These tip angles (< 2e-5 rad) are where scipy's ellipj expands to first order in 1 - m and the
    closed form is evaluated at omega_l instead (``_elliptic._from_omega``)."""
    w = 0.5 * PI * math.sqrt(load_ratio)
    linear = alpha * math.tanh(w) / w
    assert E.stable_equilibrium(load_ratio, alpha).tip[0] == pytest.approx(linear, rel=1e-9)


@pytest.mark.xfail(strict=True, reason="known: clamp_fast keeps the u0 form near the straight rod (see _elliptic)")
def test_fast_near_straight_accuracy():
    """The fast path on the same linear limit (P = Pcr/2, where its Newton solve meets psi_l fully)."""
    w = 0.5 * PI * math.sqrt(0.5)
    assert float(E.stable_branch_state(0.5, 1e-7).x) == pytest.approx(1e-7 * math.tanh(w) / w, rel=1e-9)


@pytest.mark.xfail(strict=True, reason="known: stable_tip_angle's Brent tolerance is absolute (1e-15 rad)")
def test_tiny_tip_angles():
    """At large loads the tip angle of the stable branch is ~alpha / cosh(omega_l) (3e-12 rad at
    P = 168 Pcr, alpha = 1e-3), below the root tolerance: the mirror image must still hold."""
    tip, mirror = E.stable_equilibrium(168.0, 1e-3).tip, E.stable_equilibrium(168.0, -1e-3).tip
    np.testing.assert_allclose(mirror, [-tip[0], tip[1]], rtol=1e-9, atol=0)


# ----------------------------------------------------------------------------- valid inputs: sleeve


@QUICK
@given(m=st.floats(-1e100, 1e100), b=st.floats(1e-100, 1e100))
def test_configurational_force_is_outward_or_reports_overflow(m, b):
    """F_c = M^2/(2B) >= 0, even in M (eq. 10.28); past the float range a ValueError names the moment."""
    try:
        f = E.configurational_force(m, b)
    except ValueError as err:
        assert str(err).startswith("moment") and m * m / (2.0 * b) == math.inf
        return
    assert math.isfinite(f) and f >= 0.0
    assert f == E.configurational_force(-m, b)
    assert f == pytest.approx(m * m / (2.0 * b), rel=1e-15)


@QUICK
@given(a1=st.floats(0.0, 0.5 * PI), a2=st.floats(0.0, 0.5 * PI))
def test_sleeve_equilibrium_load_falls_from_k_half_squared_to_zero(a1, a2):
    lo, hi = sorted((a1, a2))
    p_lo, p_hi = E.sleeve_equilibrium_load(lo), E.sleeve_equilibrium_load(hi)
    assert 0.0 <= p_hi <= p_lo <= K_HALF**2


# ----------------------------------------------------------------------------- invalid inputs

non_finite = st.sampled_from([math.nan, math.inf, -math.inf])
non_numbers = st.one_of(
    st.booleans(),
    st.just(np.bool_(True)),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),  # numeric strings
    st.integers(-5, 5).map(str),
    st.complex_numbers(allow_nan=False, allow_infinity=False, min_magnitude=1e-3),
    st.just(object()),
)
non_scalars = st.one_of(st.none(), st.lists(st.floats(0.1, 1.0), min_size=2, max_size=3))


def outside(lo, hi, *, low_open=False, high_open=False):
    """Finite floats out of [lo, hi] (lo itself when the range is open there)."""
    parts = []
    if lo > -math.inf:
        parts.append(st.floats(max_value=lo, exclude_max=not low_open, allow_infinity=False, allow_nan=False))
    if hi < math.inf:
        parts.append(st.floats(min_value=hi, exclude_min=not high_open, allow_infinity=False, allow_nan=False))
    return st.one_of(*parts)


def invalid(lo=-math.inf, hi=math.inf, *, scalar=True, **kw):
    """Non-finite values, non-numbers, values out of [lo, hi] and, where only a scalar will do
    (``scalar``), None and lists."""
    parts = [non_finite, non_numbers] + ([non_scalars] if scalar else [])
    if lo > -math.inf or hi < math.inf:
        parts.append(outside(lo, hi, **kw))
    return st.one_of(*parts)


# (function, keyword arguments that are valid, parameter to spoil, its invalid values)
_THROW_DEVICE = dict(bending_stiffness=0.1322, tip_load=8.22, ground_depth=0.69, max_clamp_speed=2.0)
_SCALAR_CASES = [
    (E.snap_angle, {}, "load_ratio", invalid(1.0, math.inf, low_open=True)),
    (E.energy_release, {}, "load_ratio", invalid(1.0, R_MAX, low_open=True)),
    (E.snap_configuration, {}, "load_ratio", invalid(1.0, R_MAX, low_open=True)),
    (E.snap_destination, {}, "load_ratio", invalid(1.0, R_MAX, low_open=True)),
    (E.phi_max, {}, "load_ratio", invalid(1.0, R_MAX, low_open=True)),
    (E.phi_snap, {}, "load_ratio", invalid(1.0, R_MAX, low_open=True)),
    (E.reach_extrema, {}, "load_ratio", invalid(R_MIN, R_MAX)),
    (E.stable_equilibrium, dict(alpha=1.0), "load_ratio", invalid(R_MIN, R_MAX)),
    (E.stable_equilibrium, dict(load_ratio=0.5), "alpha", invalid(-MAX_ABS_ANGLE, MAX_ABS_ANGLE)),
    (E.stable_equilibrium, dict(load_ratio=3.0), "alpha", outside(-1.35 * PI, 1.35 * PI)),  # past the fold
    (E.equilibria, dict(alpha=1.0), "load_ratio", invalid(R_MIN, R_MAX)),
    (E.equilibria, dict(load_ratio=0.5), "alpha", invalid(-MAX_ABS_ANGLE, MAX_ABS_ANGLE)),
    (E.energy_difference, dict(alpha=PI), "load_ratio", invalid(1.0, R_MAX, low_open=True)),
    # alpha_s(3) = 1.348 pi: both branches exist on [0.652 pi, 1.348 pi]
    (E.energy_difference, dict(load_ratio=3.0), "alpha", invalid(0.65 * PI, 1.35 * PI)),
    (E.radial_reach, dict(phi=1.0), "load_ratio", invalid(R_MIN, R_MAX)),
    (E.radial_reach, dict(load_ratio=0.5), "phi", invalid(0.0, PI)),
    (E.optimal_arm, {}, "phi", invalid(0.25 * PI - 1e-11, PI + 1e-11)),  # ends accepted to 1e-12
    (E.reaching_arm, dict(radius=1.0, arm_range=(1.0, 3.0)), "phi", invalid(0.0, PI)),
    (E.reaching_arm, dict(phi=1.0, arm_range=(1.0, 3.0)), "radius", invalid(0.0, math.inf, low_open=True)),
    (
        E.reaching_arm,
        dict(phi=1.0, radius=1.0),
        "arm_range",
        st.one_of(
            invalid(scalar=False),
            st.none(),
            st.tuples(st.floats(1.0, 3.0), st.floats(0.1, 1.0)),
            st.tuples(outside(*ARM_LENGTH_RANGE), st.just(3.0)),
            st.tuples(st.just(1.0), outside(*ARM_LENGTH_RANGE)),
            st.tuples(st.just(1.0), st.one_of(non_numbers, non_scalars)),
        ),
    ),
    # the throw of the Catapult-v1 device: B = 0.1322 N m^2, P = 8.22 N, H = 0.69 m, omega = 2 rad/s
    *[
        (
            fn,
            {k: v for k, v in {**_THROW_DEVICE, **extra}.items() if k != name},
            name,
            invalid(0.0, math.inf, low_open=low_open),
        )
        for fn, extra in ((E.predicted_throw, {"length": 0.345}), (E.optimal_throw_length, {}))
        for name, low_open in (
            ("bending_stiffness", True),
            ("tip_load", True),
            ("ground_depth", True),
            ("max_clamp_speed", False),
            ("gravity", True),
        )
    ],
    # lengths that snap (P/Pcr > 1.001) and stand above the ground (l < H)
    (E.predicted_throw, _THROW_DEVICE, "length", invalid(0.1993, 0.69, high_open=True)),
    (E.compass_trajectory, {}, "load_ratio", invalid(R_MIN, FAST_MAX)),
    (
        E.compass_trajectory,
        dict(load_ratio=0.5),
        "n",
        st.one_of(st.integers(max_value=1), st.floats(2.0, 100.0), non_finite, non_numbers),
    ),
    (E.stable_branch_state, dict(alpha=1.0), "load_ratio", invalid(R_MIN, FAST_MAX, scalar=False)),
    (E.stable_branch_state, dict(load_ratio=0.5), "alpha", invalid(-MAX_ABS_ANGLE, MAX_ABS_ANGLE, scalar=False)),
    (E.configurational_force, dict(bending_stiffness=1.0), "moment", invalid(scalar=False)),
    (E.configurational_force, dict(moment=1.0), "bending_stiffness", invalid(0.0, math.inf, low_open=True)),
    (E.sleeve_equilibrium_load, {}, "alpha", invalid(0.0, 0.5 * PI)),
    (E.simulate_release, dict(alpha=0.5), "p", invalid(MIN_LOAD, math.inf)),
    (E.simulate_release, dict(p=1.0), "alpha", invalid(0.0, PI)),
    (E.simulate_release, dict(p=1.0, alpha=0.5), "damping_ratio", invalid(0.0, math.inf)),
    (E.simulate_release, dict(p=1.0, alpha=0.5), "length_ratio", invalid(1.0, math.inf, low_open=True)),
    (E.simulate_release, dict(p=1.0, alpha=0.5), "tau_max", invalid(0.0, math.inf, low_open=True)),
    (E.simulate_release, dict(p=1.0, alpha=0.5), "injection_ratio", invalid(0.0, 1.0, low_open=True, high_open=True)),
    (E.simulate_release, dict(p=1.0, alpha=0.5), "max_step", invalid(0.0, math.inf, low_open=True)),
    (E.simulate_release, dict(p=1.0, alpha=0.5), "rtol", invalid(0.0, 0.1, low_open=True)),
    (
        E.simulate_release,
        dict(p=1.0, alpha=0.5),
        "small_displacement_regime",
        st.one_of(st.integers(), st.text(max_size=3), st.none(), st.floats()),
    ),
    (
        E.simulate_release_physical,
        dict(gravity=9.81, bending_stiffness=0.05, initial_length=0.5, alpha=0.5),
        "mass",
        invalid(0.0, math.inf, low_open=True),
    ),
    (
        E.simulate_release_physical,
        dict(mass=0.1, bending_stiffness=0.05, initial_length=0.5, alpha=0.5),
        "gravity",
        invalid(0.0, math.inf, low_open=True),
    ),
    (
        E.simulate_release_physical,
        dict(mass=0.1, gravity=9.81, initial_length=0.5, alpha=0.5),
        "bending_stiffness",
        invalid(0.0, math.inf, low_open=True),
    ),
    (
        E.simulate_release_physical,
        dict(mass=0.1, gravity=9.81, bending_stiffness=0.05, alpha=0.5),
        "initial_length",
        invalid(0.0, math.inf, low_open=True),
    ),
    (E.transition_load, {}, "alpha", invalid(0.0, 0.5 * PI)),
    (E.transition_load, dict(alpha=0.5), "damping_ratio", invalid(0.0, math.inf)),
    (E.transition_load, dict(alpha=0.5), "tau_max", invalid(0.0, math.inf, low_open=True)),
    (E.transition_load, dict(alpha=0.5), "integration_rtol", st.just("1e-8")),
    (E.transition_loads, {}, "alphas", invalid(0.0, 0.5 * PI, scalar=False)),
    (E.lowest_ejecting_load, {}, "alpha", invalid(0.0, 0.5 * PI)),
    (
        E.lowest_ejecting_load,
        dict(alpha=0.5, p_max=2.0),
        "p_min",  # None: the default
        st.one_of(non_finite, non_numbers, outside(MIN_LOAD, math.inf)),
    ),
    (E.release_map, dict(ps=[1.0], progress=False), "alphas", invalid(0.0, PI, scalar=False)),
    (E.release_map, dict(alphas=[0.5], progress=False), "ps", invalid(MIN_LOAD, math.inf, scalar=False)),
    (E.release_map, dict(alphas=[0.5], ps=[1.0]), "progress", st.one_of(st.integers(), st.text(max_size=3))),
]

# The settings check the values before any work, so a failure is instant: only the name must
# appear first. ``integration_rtol`` is passed on as the release's ``rtol``.
_MESSAGE_NAME = {"integration_rtol": "rtol"}


@pytest.mark.parametrize("fn, valid, name, bad", _SCALAR_CASES, ids=[f"{c[0].__name__}-{c[2]}" for c in _SCALAR_CASES])
@settings(QUICK, max_examples=15)
@given(data=st.data())
def test_invalid_argument_is_a_value_error_naming_it(fn, valid, name, bad, data):
    value = data.draw(bad, label=name)
    with pytest.raises(ValueError, match=rf"^{_MESSAGE_NAME.get(name, name)}\b"):
        fn(**valid, **{name: value})


def test_every_public_function_is_covered():
    """Each public function of the package has at least one invalid-input case above."""
    functions = {n for n in E.__all__ if callable(getattr(E, n)) and not isinstance(getattr(E, n), type)}
    covered = {c[0].__name__ for c in _SCALAR_CASES} | {"self_intersection_load_ratio"}  # no arguments
    assert functions - covered == set()
