"""Rotating-clamp elastica: published values of thesis Part I (docs/design.md), limits and bad input.

Where the thesis's printed value is a coarse numerical evaluation and the exact elastica differs in
the last printed digit, the test states both: the exact value and the tolerance that covers the
thesis's number (see the comment at each such test).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, optimize

from softarm_env.elastica import (
    _elliptic,
    compass_trajectory,
    energy_difference,
    energy_release,
    equilibria,
    optimal_arm,
    phi_max,
    phi_snap,
    radial_reach,
    reach_extrema,
    self_intersection_load_ratio,
    snap_angle,
    snap_configuration,
    snap_destination,
    stable_equilibrium,
)
from softarm_env.elastica import clamp as ec

PI = math.pi


# ----------------------------------------------------------------------------- snap-back (ch. 4)


@pytest.mark.parametrize("load_ratio, published", [(3.0, 1.348), (8.0, 1.745), (9.161, 1.784), (12.0, 1.849)])
def test_snap_angle_published(load_ratio, published):
    """Fig. 4.1-4.3: alpha_s / pi to the three printed digits."""
    assert round(snap_angle(load_ratio) / PI, 3) == published


@pytest.mark.parametrize("load_ratio, measured", [(1.142, 1.013), (7.795, 1.737)])
def test_snap_angle_matches_experiments(load_ratio, measured):
    """Fig. 7.3: the prototype snapped at alpha_s = 1.013 pi and 1.737 pi (detected from the sign change
    of the measured clamp moment). These are measurements; the quasi-static theory happens to agree
    to the three printed digits (1.0135 pi and 1.7372 pi), so that is what is asserted."""
    assert snap_angle(load_ratio) / PI == pytest.approx(measured, abs=6e-4)


def test_snap_angle_tends_to_pi_at_critical_load_and_increases():
    loads = [1.0 + 1e-6, 1.0 + 1e-4, 1.01, 1.5, 3.0, 8.0, 16.0]
    values = [snap_angle(r) for r in loads]
    assert values[0] - PI == pytest.approx(0.0, abs=1e-7)
    assert values[1] - PI == pytest.approx(0.0, abs=5e-6)
    assert all(PI < a < 2 * PI for a in values)
    assert np.all(np.diff(values) > 0)


@pytest.mark.parametrize("load_ratio", [120.0, 150.0, 200.0])
def test_snap_angle_asymptote_meets_the_closed_form(load_ratio):
    """alpha_s -> 2 pi - 16 3^(-3/4) e^(-omega_l/2): its relative error in 2 pi - alpha_s is
    ~omega_l e^(-omega_l); where both hold, the closed form at the fold agrees to that and to its own
    ~2e-12 rad of rounding."""
    w = ec.omega_of(load_ratio)
    closed = float(_elliptic.clamp_angle(w, ec.fold_tip_angle(load_ratio)))
    gap = 16.0 * 3.0**-0.75 * math.exp(-0.5 * w)
    assert 2 * PI - gap == pytest.approx(closed, abs=2.0 * w * math.exp(-w) * gap + 2e-12)
    if load_ratio == 200.0:  # the closed form's end: just above it the asymptote takes over
        assert snap_angle(load_ratio) == closed
        assert snap_angle(math.nextafter(load_ratio, math.inf)) == pytest.approx(closed, abs=2e-12)


@pytest.mark.parametrize("load_ratio", [300.0, 1000.0, 1e4])
def test_snap_angle_at_large_loads_against_high_precision(load_ratio):
    """Multi-precision evaluation of eq. 3.9 inverted, maximised over the tip angle (the fold),
    against the asymptote, which is exact there to the rounding of 2 pi. 1 - m ~ e^(-omega_l) at
    the fold, so the working precision grows with omega_l."""
    mp = pytest.importorskip("mpmath")
    with mp.workdps(40 + int(0.5 * PI * math.sqrt(load_ratio))):
        reference = _fold_angle_multiprecision(mp, load_ratio)
    assert snap_angle(load_ratio) == pytest.approx(reference, abs=1e-15)


def _fold_angle_multiprecision(mp, load_ratio):
    w = mp.pi / 2 * mp.sqrt(load_ratio)

    def alpha(log_psi):  # psi_l = e^log_psi: the fold's tip angle ~ 6 e^(-omega_l/2) underflows a float
        psi = mp.exp(log_psi)
        k = -mp.cos(psi / 2)
        m = k * k
        return mp.pi + 2 * mp.asin(k * mp.ellipfun("sn", mp.ellipk(m) - w, m=m))

    start = mp.log(8) - mp.log(3) / 4 - w / 2
    return float(alpha(mp.findroot(lambda q: mp.diff(alpha, q), start)))


def test_snap_angle_tends_to_two_pi():
    """The limit of infinite load: the rod hangs from the clamp and snaps only at alpha = 2 pi."""
    values = [snap_angle(r) for r in (250.0, 1e3, 1e5, 1e9, 1e300)]
    assert all(PI < a <= 2 * PI for a in values) and values == sorted(values)
    assert values[2:] == [2 * PI] * 3
    assert 2 * PI - values[0] == pytest.approx(16.0 * 3.0**-0.75 * math.exp(-0.25 * PI * math.sqrt(250.0)))


def test_fold_is_where_the_clamp_angle_stops_increasing():
    r = 5.0
    eq = snap_configuration(r)
    w = ec.omega_of(r)
    assert float(_elliptic.clamp_angle_slope(w, eq.tip_angle)) == pytest.approx(0.0, abs=1e-12)
    # just before the fold the configuration is stable, just after it is not
    for d in (1e-3, 1e-5):
        assert ec.instability_index(w, eq.tip_angle - d) == 0
        assert ec.instability_index(w, eq.tip_angle + d) == 1
    with pytest.raises(ValueError, match="alpha_s"):
        stable_equilibrium(r, eq.alpha + 1e-9)


def test_self_intersection_load():
    """Sec. 4.0.1: self-contact with the clamp first at P/Pcr ~ 9.161, alpha_s ~ 1.784 pi.

    The exact root of the clearance is 9.1627; at the printed 9.161 the loop misses the clamp by
    6.5e-5 l, invisible in a figure, so the printed value is met to 2e-3."""
    p_si = self_intersection_load_ratio()
    assert p_si == pytest.approx(9.161, abs=2e-3)
    assert round(snap_angle(p_si) / PI, 3) == 1.784
    shape = snap_configuration(9.161).shape(20001)
    far = shape[5000:]
    assert np.min(np.hypot(far[:, 0], far[:, 1])) < 1e-4
    # below the load there is no contact, above it the rod crosses the clamp point
    assert np.min(np.hypot(*snap_configuration(8.5).shape(4001)[1000:].T)) > 1e-2


def test_snap_destination_is_the_mirrored_stable_configuration():
    r = 3.0
    dest = snap_destination(r)
    verge = snap_configuration(r)
    assert dest.stable and dest.mode == 1
    assert dest.alpha == pytest.approx(verge.alpha)
    assert 2 * PI - verge.tip_angle < dest.tip_angle <= 2 * PI
    mirror = stable_equilibrium(r, 2 * PI - dest.alpha)
    np.testing.assert_allclose(dest.tip, mirror.tip * [-1.0, 1.0], atol=1e-12)
    # the destination and the verge of snap are the only stable equilibria there
    stable = [e for e in equilibria(r, verge.alpha + 1e-6) if e.stable]
    assert len(stable) == 1 and stable[0].tip_angle == pytest.approx(dest.tip_angle, abs=1e-5)
    # the clamp moment changes sign at the snap (Fig. 4.7, used to detect alpha_s experimentally)
    assert verge.clamp_moment * dest.clamp_moment < 0


def test_equilibria_modes_and_count():
    """Fig. 4.1: for P in [9, 16] Pcr up to five equilibria, at most two stable, mode 2 unstable."""
    r = 9.161
    w = ec.omega_of(r)
    counts = [len(_elliptic.tip_angles_at(w, a)) for a in np.linspace(0.1, 2 * PI - 0.1, 241)]
    assert max(counts) == 5 and min(counts) == 1
    five = np.linspace(0.1, 2 * PI - 0.1, 241)[counts.index(5)]
    for a in (0.3, 2.0, five, 4.0, 2 * PI - five):
        eqs = equilibria(r, a)
        assert sum(e.stable for e in eqs) <= 2
        assert all(not e.stable for e in eqs if e.mode >= 2)
        assert {e.mode for e in eqs} <= {1, 2}
    assert {e.mode for e in equilibria(r, five)} == {1, 2}
    # P < Pcr: a unique equilibrium, stable, mode 1
    for a in np.linspace(0.0, 2 * PI, 5):
        eqs = equilibria(0.7, a)
        assert len(eqs) == 1 and eqs[0].stable and eqs[0].mode == 1


# ----------------------------------------------------------------------------- energies (sec. 5.1)


def test_bending_energy_closed_form_matches_quadrature():
    for r, psi in [(0.5, 1.0), (3.0, 1.2), (9.0, 2.5), (16.0, 0.2)]:
        w = ec.omega_of(r)
        s = np.linspace(0.0, 1.0, 20001)
        _, _, p = _elliptic.shape(w, psi, s)
        curvature = np.gradient(p, s, edge_order=2)
        quad = 0.5 * integrate.simpson(curvature**2, x=s)
        assert float(_elliptic.bending_energy(w, psi)) == pytest.approx(quad, rel=1e-6)


def test_energy_difference_maxwell_line_and_antisymmetry():
    """Eq. 5.14-5.15: Delta E(P, 2 pi - alpha) = -Delta E(P, alpha) and Delta E(P, pi) = 0."""
    for r in (1.5, 3.0, 8.0, 12.0):
        assert energy_difference(r, PI) == pytest.approx(0.0, abs=1e-10)
        a_s = snap_angle(r)
        for a in np.linspace(PI, a_s, 5):
            assert energy_difference(r, 2 * PI - a) == pytest.approx(-energy_difference(r, a), abs=1e-9)
        # increasing on [pi, alpha_s], maximum at the verge of snap (Fig. 5.3)
        values = [energy_difference(r, a) for a in np.linspace(PI, a_s, 9)]
        assert np.all(np.diff(values) > 0)
        assert energy_release(r) == pytest.approx(values[-1], rel=1e-9)


def test_energy_release_against_direct_integration():
    """E_R = V(verge) - V(destination), with V = 1/2 int theta'^2 + (P l^2/B) y(l)/l integrated from the shapes."""
    r = 5.0
    w2 = ec.omega_of(r) ** 2
    s = np.linspace(0.0, 1.0, 40001)

    def energy(eq):
        _, y, p = _elliptic.shape(ec.omega_of(r), eq.tip_angle, s)
        k = np.gradient(p, s, edge_order=2)
        return 0.5 * integrate.simpson(k**2, x=s) + w2 * y[-1]

    direct = energy(snap_configuration(r)) - energy(snap_destination(r))
    assert energy_release(r) == pytest.approx(direct, rel=1e-6)
    assert 0 < energy_release(1.01) < energy_release(3.0) < energy_release(16.0)


# ----------------------------------------------------------------------------- compass (sec. 4.1)


def test_compass_radius_drop_is_about_six_percent():
    """Sec. 4.1: for P < Pcr the loop stays within about 6 % of the circle r = l.

    The largest drop, reached as P -> Pcr, is 6.35 %; 'about 6 %' is read as rounding to 6 %."""
    drops = [1.0 - compass_trajectory(r, 721).radius.min() for r in (0.1, 0.5, 0.9, 0.999)]
    assert np.all(np.diff(drops) > 0)
    assert round(100 * drops[-1]) == 6
    assert drops[-1] < 0.065
    assert reach_extrema(1.0).r_min == pytest.approx(0.9365, abs=1e-4)


def test_rigid_limit():
    """P -> 0: the rod stays straight, r = l and phi = alpha (sec. 4.1)."""
    for a in np.linspace(-1.9 * PI, 1.9 * PI, 9):
        eq = stable_equilibrium(1e-8, a)
        assert eq.polar[0] == pytest.approx(1.0, abs=1e-8)
        assert eq.polar[1] == pytest.approx(a, abs=1e-7)
        np.testing.assert_allclose(eq.tip, [math.sin(a), -math.cos(a)], atol=1e-7)


def test_mirror_symmetry():
    """alpha -> 2 pi - alpha mirrors the compass (x -> -x) and maps the two stable catapult branches."""
    for r in (0.3, 0.95):
        for a in (0.4, 1.3, 2.9):
            e1, e2 = stable_equilibrium(r, a), stable_equilibrium(r, 2 * PI - a)
            np.testing.assert_allclose(e2.tip, e1.tip * [-1.0, 1.0], atol=1e-12)
            assert e2.tip_rotation == pytest.approx(-e1.tip_rotation, abs=1e-12)
            assert e2.polar[1] == pytest.approx(2 * PI - e1.polar[1], abs=1e-12)
    for r in (3.0, 12.0):
        e1, e2 = stable_equilibrium(r, 0.5), stable_equilibrium(r, -0.5)
        np.testing.assert_allclose(e2.tip, e1.tip * [-1.0, 1.0], atol=1e-12)
        assert e2.clamp_moment == pytest.approx(-e1.clamp_moment, abs=1e-12)


def test_equilibrium_fields_are_consistent():
    eq = stable_equilibrium(3.0, 2.0)
    pts = eq.shape(201)
    assert pts.shape == (201, 2)
    np.testing.assert_allclose(pts[0], [0.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(pts[-1], eq.tip, atol=1e-12)
    assert eq.clamp_moment == pytest.approx(-eq.tip[0])
    assert eq.tip_angle == pytest.approx(eq.tip_rotation + eq.alpha)
    assert eq.polar[0] == pytest.approx(np.hypot(*eq.tip))
    np.testing.assert_allclose(
        eq.polar[0] * np.array([math.sin(eq.polar[1]), -math.cos(eq.polar[1])]), eq.tip, atol=1e-12
    )
    # arc length of the shape is l
    assert np.sum(np.hypot(*np.diff(pts, axis=0).T)) == pytest.approx(1.0, rel=1e-4)
    assert eq.stable and eq.mode == 1


def test_compass_trajectory_ranges():
    t = compass_trajectory(0.5, 100)
    assert t.alpha[0] == 0.0 and t.alpha[-1] < 2 * PI and t.x.shape == (100,)
    t = compass_trajectory(3.0, 50)
    assert t.alpha[-1] == pytest.approx(snap_angle(3.0))
    np.testing.assert_allclose(t.radius, np.hypot(t.x, t.y))


# ----------------------------------------------------------------------------- reach (ch. 5)


def test_max_height_design():
    """Eq. 5.4-5.7: sqrt(P/Pcr) d_y/l is largest at P = Pcr, where d_y = l = 1.571 sqrt(B/P) at alpha = pi."""
    e = reach_extrema(1.0)
    assert e.d_y == pytest.approx(1.0, abs=1e-12)
    assert e.alpha_y == pytest.approx(PI, abs=1e-9)
    assert round(0.5 * PI * math.sqrt(1.0) * e.d_y, 3) == 1.571

    def scaled(r):
        return math.sqrt(r) * reach_extrema(r).d_y

    assert scaled(0.9) < scaled(1.0) and scaled(1.1) < scaled(1.0)


def test_longest_horizontal_reach_design():
    """Eq. 5.4-5.8: the optimum of sqrt(P/Pcr) d_h/l is at P/Pcr = 2.585 with d_h = 0.726 l,
    alpha_h = 1.072 pi, l = 2.525 sqrt(B/P). The exact optimum gives d_h = 1.8345 sqrt(B/P); the
    printed 1.833 is the product of the rounded 2.525 and 0.726, hence the 2e-3 tolerance."""
    res = optimize.minimize_scalar(
        lambda r: -math.sqrt(r) * reach_extrema(r).d_h, bounds=(2.0, 3.2), method="bounded", options={"xatol": 1e-7}
    )
    r = res.x
    e = reach_extrema(r)
    assert round(r, 3) == 2.585
    assert round(e.d_h, 3) == 0.726
    assert round(e.alpha_h / PI, 3) == 1.072
    length = 0.5 * PI * math.sqrt(r)
    assert round(length, 3) == 2.525
    assert length * e.d_h == pytest.approx(1.833, abs=2e-3)
    assert e.d_h <= e.d_x


def test_heights_below_the_clamp():
    """Sec. 5: d_y < 0 (and d_h undefined) for P/Pcr > 7.464.

    Exact root of d_y: 7.489; the thesis's 7.464 sits where the tip at the verge of snap is 0.0019 l
    above the clamp, i.e. d_y = 0 to the 2-3 digits a sampled fold resolves."""
    root = optimize.brentq(lambda r: reach_extrema(r).d_y, 7.0, 8.0, xtol=1e-8)
    assert root == pytest.approx(7.489, abs=1e-3)
    assert abs(reach_extrema(7.464).d_y) < 2.5e-3
    for r in (7.5, 9.0, 14.0):
        e = reach_extrema(r)
        assert e.d_y < 0 and e.d_h is None
        assert e.alpha_y == pytest.approx(snap_angle(r))
    assert reach_extrema(7.45).d_h is not None


def test_minimum_radius():
    """Sec. 5: r_min = 0.104 l at P/Pcr = 7.985; r_min is reached at alpha_s for P/Pcr > 5.665.

    Exact values: r_min(7.985) = 0.1036 l (0.104 to the printed digits); the minimum over the load is
    0.1034 l at 7.914 (a flat minimum: 2e-4 l lower). r_min moves onto the fold at 5.947; at the
    printed 5.665 it is attained 1.2e-3 rad before alpha_s, below the resolution of a sampled alpha."""
    assert round(reach_extrema(7.985).r_min, 3) == 0.104
    res = optimize.minimize_scalar(lambda r: reach_extrema(r).r_min, bounds=(7.5, 8.5), method="bounded")
    assert res.fun == pytest.approx(0.104, abs=1e-3)
    for r in (6.0, 7.985, 12.0):
        assert reach_extrema(r).alpha_r == pytest.approx(snap_angle(r), abs=1e-12)
    assert snap_angle(5.665) - reach_extrema(5.665).alpha_r == pytest.approx(0.0, abs=2e-3)
    assert snap_angle(5.8) - reach_extrema(5.8).alpha_r > 1e-4  # interior minimum below 5.947


def test_horizontal_reach_decreasing():
    """Sec. 5: d_x = l in the rigid limit, decreasing with the load, attained for alpha_x in [pi/2, pi]."""
    loads = [1e-6, 0.5, 1.0, 3.0, 8.0, 15.0]
    ex = [reach_extrema(r) for r in loads]
    assert ex[0].d_x == pytest.approx(1.0, abs=1e-6)
    assert np.all(np.diff([e.d_x for e in ex]) < 0)
    assert all(0.5 * PI - 1e-6 <= e.alpha_x <= PI for e in ex)


def test_polar_angle_bound():
    """Fig. 4.6: phi_s = phi_max for P/Pcr <= 8.3 (exactly up to 8.601), phi_s < phi_max beyond."""
    for r in (1.2, 3.0, 5.0, 8.0, 8.3):
        assert phi_snap(r) == pytest.approx(phi_max(r), abs=1e-12)
    for r in (9.0, 12.0, 16.0):
        assert phi_max(r) > phi_snap(r) + 1e-3


def test_optimal_arm_for_quarter_pi():
    """Fig. 4.6/5.2: for phi = pi/4 the best arm is l = 4.005 sqrt(B/P) at alpha = 0.997 pi; the arms
    3.405 and 4.605 reach phi = pi/4 at alpha = 0.826 pi and 1.239 pi, with a shorter reach.

    The thesis's 4.005 is P/Pcr = 6.50; the exact optimum is at 6.56 (l = 4.023 sqrt(B/P),
    alpha = 1.003 pi), with a reach only 4e-5 longer (a flat maximum). Asserted: the reach to 1e-4,
    l to 0.5 %, and the printed angles of the three arms to their digits."""
    best = optimal_arm(PI / 4)
    assert not best.on_boundary
    assert best.arm_length == pytest.approx(4.005, rel=5e-3)
    reach = {}
    for length, alpha_pub in [(3.405, 0.826), (4.005, 0.997), (4.605, 1.239)]:
        rr = radial_reach((2 * length / PI) ** 2, PI / 4)
        assert round(rr.alpha / PI, 3) == alpha_pub
        reach[length] = length * rr.radius
    assert best.radius == pytest.approx(reach[4.005], rel=1e-4)
    assert reach[4.005] > reach[3.405] and reach[4.005] > reach[4.605]


def test_optimal_arm_kink_and_limits():
    """Fig. 5.2: derivative jump at phi = 0.794 pi, above which phi = phi_max at the optimum;
    phi = pi/2 recovers d_h (eq. 5.7); phi -> pi recovers l = 1.571 sqrt(B/P).

    Exact: the optimum reaches phi = phi_max at phi = 0.7955 pi. phi_max(P/Pcr) has a shallow
    plateau at 0.7939-0.7944 pi for P/Pcr in [2.4, 3.6] (where the feasible loads split in two
    intervals), which a sampled evaluation merges with the kink; the printed 0.794 is met to 2.5e-3 pi."""
    lo, hi = 0.78 * PI, 0.81 * PI
    assert not optimal_arm(lo).on_boundary and optimal_arm(hi).on_boundary
    while hi - lo > 1e-4 * PI:
        mid = 0.5 * (lo + hi)
        if optimal_arm(mid).on_boundary:
            hi = mid
        else:
            lo = mid
    kink = 0.5 * (lo + hi) / PI
    assert kink == pytest.approx(0.7955, abs=2e-4)
    assert kink == pytest.approx(0.794, abs=2.5e-3)
    half = optimal_arm(PI / 2)
    assert round(half.load_ratio, 3) == 2.585 and round(half.arm_length, 3) == 2.525
    top = optimal_arm(PI)
    assert top.radius == pytest.approx(0.5 * PI, abs=1e-6)
    above = optimal_arm(0.9 * PI)
    assert phi_max(above.load_ratio) == pytest.approx(0.9 * PI, abs=1e-6)
    assert above.alpha >= PI  # 'never for clamp inclinations smaller than pi'
    assert above.load_ratio > 1.0 and half.load_ratio > 1.0


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "x", "3.0", True, None, 3j, 1e-9, 201.0])
def test_bad_load_ratio(bad):
    with pytest.raises(ValueError, match="load_ratio"):
        stable_equilibrium(bad, 1.0)
    with pytest.raises(ValueError, match="load_ratio"):
        reach_extrema(bad)


def test_bad_inputs_name_the_valid_range():
    with pytest.raises(ValueError, match="> 1"):
        snap_angle(0.9)
    with pytest.raises(ValueError, match="> 1"):
        energy_release(1.0)
    with pytest.raises(ValueError, match="alpha_s"):
        stable_equilibrium(3.0, 1.4 * PI)
    with pytest.raises(ValueError, match="alpha"):
        stable_equilibrium(3.0, float("nan"))
    with pytest.raises(ValueError, match=r"2 pi - alpha_s"):
        energy_difference(3.0, 0.5)
    with pytest.raises(ValueError, match=r"pi/4, pi"):
        optimal_arm(0.1)
    with pytest.raises(ValueError, match="phi"):
        radial_reach(12.0, 0.9 * PI)
    with pytest.raises(ValueError, match="n must"):
        compass_trajectory(0.5, 1)


# ----------------------------------------------------------------------------- demo figures


def test_write_figures(tmp_path):
    from softarm_env.figures.clamp import equilibrium_pieces, write_figures

    paths = write_figures(tmp_path / "figs")
    assert len(paths) == 4
    for p in paths:
        assert p.exists() and p.suffix == ".png" and p.stat().st_size > 10_000
    # the path pieces of Fig. 4.1/4.4: P = 3 Pcr has two stable pieces joined by one unstable one
    pieces = equilibrium_pieces(3.0)
    assert [stable for _, stable, _ in pieces] == [True, False, True]
    assert pieces[0][0][-1] == pytest.approx(ec.fold_tip_angle(3.0), abs=2e-3)
