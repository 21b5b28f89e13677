r"""Rotating clamp with a tip dead load: the elastica compass and catapult (thesis ch. 2-5).

A rod of length l and bending stiffness B is clamped at s = 0 with inclination alpha (from the
downward vertical, counterclockwise) and carries the weight P at s = l. Equilibrium (eq. 3.3):

    B theta'' - P sin(theta + alpha) = 0,   theta(0) = 0,   theta'(l) = 0,

with theta + alpha the tangent angle from the downward vertical. The only parameter is the load
ratio P/Pcr, Pcr = pi^2 B / (4 l^2); lengths are divided by l, energies by B/l.

Every equilibrium is fixed by its tip angle psi_l = theta(l) + alpha (``_elliptic`` works with it:
its force frame is our fixed frame, x right, y up, origin at the clamp, and omega_l = l sqrt(P/B)
= (pi/2) sqrt(P/Pcr)). The map psi_l -> alpha is smooth; along it:

* the stable branch through alpha = 0 is psi_l in (-psi_s, psi_s), psi_s the first maximum of
  alpha(psi_l) (the fold alpha_s = alpha(psi_s), snap-back) when P > Pcr, the whole line when P <= Pcr;
* the branch the rod snaps onto is its mirror image (alpha -> 2 pi - alpha, x -> -x), i.e. the same
  branch shifted by 2 pi: psi_l in (2 pi - psi_s, 2 pi + psi_s).

Valid inputs: P/Pcr in ``LOAD_RATIO_RANGE`` = [1e-8, 200], where the closed form holds to ~5e-11
(``snap_angle`` alone takes any P/Pcr > 1, through its large-load asymptote), and clamp angles
|alpha| <= ``MAX_ABS_ANGLE`` = 1e4 rad. Numbers are ints or floats; anything else, and any value
out of range, is a ValueError naming the parameter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from . import _elliptic
from ._checks import integer, real
from ._elliptic import LOAD_RATIO_RANGE, MAX_ABS_ANGLE, TWO_PI, omega_of
from .clamp_fast import MAX_LOAD_RATIO as FAST_MAX_LOAD_RATIO
from .clamp_fast import stable_branch_state

# Tip angles below this are the straight hanging rod as far as the fold search is concerned.
_PSI_MIN = 1e-10


def check_load_ratio(load_ratio, *, above_critical: bool = False, high: float = LOAD_RATIO_RANGE[1]) -> float:
    """Validate P/Pcr: a real number in LOAD_RATIO_RANGE (up to ``high``), > 1 for a snap-back."""
    r = real("load_ratio", load_ratio, LOAD_RATIO_RANGE[0], high)
    if above_critical and r <= 1.0:
        raise ValueError(f"load_ratio must be > 1 (only loads above Pcr snap back); got {r!r}")
    return r


def _check_alpha(alpha) -> float:
    return real("alpha", alpha, -MAX_ABS_ANGLE, MAX_ABS_ANGLE)


def fold_tip_angle(load_ratio: float) -> float:
    """Tip angle psi_s of the snap-back fold: first zero of d alpha / d psi_l on (0, pi), for P > Pcr.

    d alpha / d psi_l starts at cosh(omega_l) > 0 at psi_l = 0 and equals cos(omega_l) < 0 at
    psi_l = pi only for some loads, so the first sign change is searched on a grid dense near 0
    (large loads fold at small tip angles) and refined with Brent's method on the closed-form slope.
    """
    r = check_load_ratio(load_ratio, above_critical=True)
    return _fold_tip_angle_cached(r)


_FOLD_CACHE: dict[float, float] = {}


def _fold_tip_angle_cached(r: float) -> float:
    hit = _FOLD_CACHE.get(r)
    if hit is not None:
        return hit
    w = omega_of(r)
    grid = np.concatenate([np.geomspace(_PSI_MIN, 0.1, 400), np.linspace(0.1, math.pi, 1200)[1:]])
    slope = _elliptic.clamp_angle_slope(w, grid)
    sign_change = np.flatnonzero(slope[:-1] * slope[1:] <= 0.0)
    if sign_change.size == 0:  # only when P -> Pcr+, where the fold tends to psi_l = pi
        psi = math.pi
    else:
        i = sign_change[0]
        psi = optimize.brentq(
            lambda p: float(_elliptic.clamp_angle_slope(w, p)), grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15
        )
    if len(_FOLD_CACHE) > 4096:
        _FOLD_CACHE.clear()
    _FOLD_CACHE[r] = psi
    return psi


def snap_angle(load_ratio) -> float:
    r"""Snap-back clamp angle alpha_s [rad] of the stable branch from alpha = 0 (thesis Fig. 4.2).

    alpha_s = alpha(psi_s), the fold (first local maximum) of the clamp angle along the equilibrium
    path (eq. 4.2 solved for alpha); defined for load_ratio = P/Pcr > 1, any finite value. alpha_s
    lies in (pi, 2 pi]: it tends to pi as P -> Pcr+ and to 2 pi as P -> infinity, where it rounds
    to 2 pi for P/Pcr > ~2300.

    Up to P/Pcr = 200 (the end of ``LOAD_RATIO_RANGE``) it is the closed form at the fold. Beyond,
    the fold tip angle psi_s ~ e^(-omega_l / 2) underflows for large loads and scipy's Jacobi
    functions lose accuracy (see ``LOAD_RATIO_RANGE``), so the large-load asymptote is used.
    Derivation: with v = 2 K(m) - omega_l, sn(K - omega_l) = -cd(v), so eq. 3.9 inverted gives
    2 pi - alpha = 2 arccos(cos(psi_l/2) cd(v)), and exactly
    1 - cos(psi_l/2) cd(v) = m1 / (dn(v) (dn(v) + cos(psi_l/2) cn(v))), m1 = sin^2(psi_l/2).
    As m1 -> 0 at fixed v, cn(v), dn(v) -> sech(v) and K = ln(4 / sqrt(m1)) + O(m1 ln m1), so

        2 pi - alpha = 2 sqrt(m1) cosh(v) = 4 e^(-omega_l/2) (e^(v/2) + e^(-3v/2)),

    whose minimum over v (the fold, e^(2v) = 3) is

        alpha_s = 2 pi - 16 * 3^(-3/4) * e^(-omega_l / 2),   omega_l = (pi/2) sqrt(P/Pcr),

    with relative error ~omega_l e^(-omega_l) in 2 pi - alpha_s: 6e-13 rad at P/Pcr = 200 (that
    is also the closed form's error there), falling below the rounding of 2 pi by P/Pcr = 280.
    """
    r = check_load_ratio(load_ratio, above_critical=True, high=math.inf)
    if r > LOAD_RATIO_RANGE[1]:
        return TWO_PI - 16.0 * 3.0**-0.75 * math.exp(-0.5 * omega_of(r))
    return float(_elliptic.clamp_angle(omega_of(r), fold_tip_angle(r)))


@dataclass(frozen=True)
class Equilibrium:
    """One equilibrium of the rotating-clamp elastica (lengths / l, angles in rad, fixed frame).

    Fields
    ------
    load_ratio : P/Pcr [-].
    alpha : clamp angle from the downward vertical, counterclockwise [rad].
    tip : ndarray (2,), tip position (x/l, y/l), x horizontal, y up, origin at the clamp.
    tip_rotation : theta(l) = tip tangent angle - alpha [rad] (eq. 3.3).
    tip_angle : psi_l = theta(l) + alpha, tip tangent angle from the downward vertical [rad].
    clamp_moment : M(0)/(P l) = -x(l)/l, counterclockwise positive [-] (eq. 4.4).
    polar : ndarray (2,), (r/l, phi): tip distance from the clamp and its polar angle from the
        downward vertical, counterclockwise [rad] (eq. 4.3; phi = alpha for a rigid rod), taken in
        [0, 2 pi) for alpha >= 0 and mirrored, phi -> -phi, for alpha < 0.
    mode : n of eq. 3.11, 1 + number of inflection points inside the rod [-].
    instability_index : number of negative eigenvalues of the second variation (sec. 3.3) [-].
    stable : instability_index == 0.
    _omega_l : l sqrt(P/B) [-], kept for ``shape``.
    """

    load_ratio: float
    alpha: float
    tip: np.ndarray
    tip_rotation: float
    tip_angle: float
    clamp_moment: float
    polar: np.ndarray
    mode: int
    instability_index: int
    stable: bool
    _omega_l: float = field(repr=False, default=0.0)

    def shape(self, n: int = 101) -> np.ndarray:
        """Rod axis at n equally spaced arc lengths s/l in [0, 1]: array (n, 2) of (x/l, y/l)."""
        n = integer("n", n, 2)
        x, y, _ = _elliptic.shape(self._omega_l, self.tip_angle, np.linspace(0.0, 1.0, n))
        return np.column_stack([x, y])

    @property
    def potential_energy(self) -> float:
        """Total potential energy V l / B = bending + P y(l), eq. 2.7 without the rod weight (eq. 5.13)."""
        return float(total_energy(self.load_ratio, self.tip_angle))


def total_energy(load_ratio, tip_angle):
    r"""V l / B = (1/2) int theta'^2 d(s/l) + (P l^2/B) y(l)/l = omega_l^2 (2 y(l)/l + cos psi_l).

    Thesis eq. 2.7 with the rod weight neglected, reduced as in eq. 5.13 (bending part from
    ``_elliptic.bending_energy``). Vectorised over tip_angle.
    """
    w = omega_of(load_ratio)
    _, _, y, _ = _elliptic.tip_state(w, tip_angle)
    return _elliptic.bending_energy(w, tip_angle) + w * w * y


def mode_number(omega_l: float, tip_angle: float) -> int:
    """Mode n of eq. 3.11: 1 + number of curvature zeros inside (0, l).

    The curvature is proportional to cn(u), u = K - omega_l (1 - s/l) running from K - omega_l at
    the clamp to K at the tip; cn vanishes at u = K - 2 K j, so n = 1 + #{j >= 1 : 2 K j < omega_l}.
    """
    psi_r = tip_angle % TWO_PI
    m1 = math.sin(0.5 * psi_r) ** 2
    if m1 < 1e-24:  # straight along the force: no inflection
        return 1
    K = float(_elliptic._complete_K(np.asarray(1.0 - m1), np.asarray(m1)))
    return 1 + max(0, math.ceil(omega_l / (2.0 * K)) - 1)


def polar_angle(x, y, alpha):
    """Polar angle phi of the tip (eq. 4.3): tip = r (sin phi, -cos phi), phi in [0, 2 pi) for alpha >= 0.

    For alpha < 0 the mirror image is used (phi(-alpha) = -phi(alpha)), so that phi = alpha holds for
    a rigid rod on the whole branch alpha in (-2 pi, 2 pi).
    """
    x, y, alpha = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float), np.asarray(alpha, float))
    xs = np.where(alpha < 0.0, -x, x)
    phi = np.mod(np.arctan2(xs, -y), TWO_PI)
    return np.where(alpha < 0.0, -phi, phi)


instability_index = _elliptic.instability_index


def _equilibrium(r: float, alpha: float, psi_l: float, index: int | None = None) -> Equilibrium:
    w = omega_of(r)
    _, x, y, moment = (float(v) for v in _elliptic.tip_state(w, psi_l))
    if index is None:
        index = instability_index(w, psi_l)
    phi = float(polar_angle(x, y, alpha))
    return Equilibrium(
        load_ratio=r,
        alpha=alpha,
        tip=np.array([x, y]),
        tip_rotation=psi_l - alpha,
        tip_angle=psi_l,
        clamp_moment=moment,
        polar=np.array([math.hypot(x, y), phi]),
        mode=mode_number(w, psi_l),
        instability_index=int(index),
        stable=index == 0,
        _omega_l=w,
    )


def stable_tip_angle(load_ratio, alpha) -> float:
    """Tip angle psi_l [rad] of the stable-branch equilibrium at clamp angle alpha (exact, Brent).

    Valid alpha: |alpha| <= alpha_s for P/Pcr > 1, |alpha| <= MAX_ABS_ANGLE = 1e4 for P/Pcr <= 1.
    """
    r = check_load_ratio(load_ratio)
    a = _check_alpha(alpha)
    w = omega_of(r)
    sign = -1.0 if a < 0.0 else 1.0
    a = abs(a)
    if r > 1.0:
        psi_s = fold_tip_angle(r)
        alpha_s = float(_elliptic.clamp_angle(w, psi_s))
        if a > alpha_s:
            raise ValueError(
                f"alpha = {sign * a!r} is past the snap-back fold: for load_ratio = {r} the stable branch "
                f"through alpha = 0 exists only for |alpha| <= alpha_s = {alpha_s!r} rad"
            )
        lo, hi, j = 0.0, psi_s, 0
    else:
        # alpha(psi) is increasing on the whole line; alpha(psi + 2 pi) = alpha(psi) + 2 pi.
        j = math.floor(a / TWO_PI)
        a -= TWO_PI * j
        lo, hi = 0.0, TWO_PI
    if a == 0.0:
        psi = 0.0
    elif r > 1.0 and a == float(_elliptic.clamp_angle(w, hi)):
        psi = hi
    else:
        psi = optimize.brentq(
            lambda p: float(_elliptic.clamp_angle(w, p)) - a, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200
        )
    return sign * (psi + TWO_PI * j)


def stable_equilibrium(load_ratio, alpha) -> Equilibrium:
    """The equilibrium on the stable branch through alpha = 0 (the compass/catapult, thesis ch. 4).

    Parameters
    ----------
    load_ratio : P/Pcr in LOAD_RATIO_RANGE = [1e-8, 200].
    alpha : clamp angle [rad]; |alpha| <= alpha_s when P/Pcr > 1 (ValueError past the fold), else
        |alpha| <= 1e4.

    Returns
    -------
    Equilibrium (instability_index 0 inside the branch; at the fold itself it is neutral).
    """
    r = check_load_ratio(load_ratio)
    a = _check_alpha(alpha)
    psi = stable_tip_angle(r, a)
    return _equilibrium(r, a, psi, index=0)


def snap_destination(load_ratio) -> Equilibrium:
    """The stable equilibrium the rod snaps onto at alpha = alpha_s (P/Pcr > 1).

    It lies on the mirrored branch psi_l in (2 pi - psi_s, 2 pi + psi_s): the mirror image of the
    stable-branch equilibrium at 2 pi - alpha_s. Its stability is computed (Sturm-Liouville index).
    """
    r = check_load_ratio(load_ratio, above_critical=True)
    alpha_s = snap_angle(r)
    psi = TWO_PI - stable_tip_angle(r, TWO_PI - alpha_s)
    return _equilibrium(r, alpha_s, psi)


def snap_configuration(load_ratio) -> Equilibrium:
    """The equilibrium at the verge of the snap-back (the fold alpha = alpha_s, psi_l = psi_s)."""
    r = check_load_ratio(load_ratio, above_critical=True)
    return _equilibrium(r, snap_angle(r), fold_tip_angle(r), index=0)


def equilibria(load_ratio, alpha) -> list[Equilibrium]:
    """Every equilibrium at clamp angle alpha, sorted by tip angle, each with mode n and stability.

    Roots of clamp_angle(psi_l) = alpha from ``_elliptic.tip_angles_at``; stability from the number
    of zeros of the Jacobi field (Sturm-Liouville index of the second variation, thesis sec. 3.3).
    """
    r = check_load_ratio(load_ratio)
    a = _check_alpha(alpha)
    w = omega_of(r)
    return [_equilibrium(r, a, float(p)) for p in _elliptic.tip_angles_at(w, a)]


def energy_difference(load_ratio, alpha) -> float:
    """Delta E l / B (eq. 5.12-5.13): V(stable branch from 0) - V(mirrored branch) at the same alpha.

    Defined where both stable configurations coexist, alpha in [2 pi - alpha_s, alpha_s], P/Pcr > 1.
    Antisymmetric about the Maxwell line: Delta E(2 pi - alpha) = -Delta E(alpha), Delta E(pi) = 0.
    """
    r = check_load_ratio(load_ratio, above_critical=True)
    a = _check_alpha(alpha)
    alpha_s = snap_angle(r)
    if not (TWO_PI - alpha_s <= a <= alpha_s):
        raise ValueError(
            f"alpha must lie in [2 pi - alpha_s, alpha_s] = [{TWO_PI - alpha_s!r}, {alpha_s!r}] rad "
            f"for load_ratio = {r}, where both stable branches exist; got {a!r}"
        )
    psi_primary = stable_tip_angle(r, a)
    psi_mirrored = TWO_PI - stable_tip_angle(r, TWO_PI - a)
    v = total_energy(r, np.array([psi_primary, psi_mirrored]))
    return float(v[0] - v[1])


def energy_release(load_ratio) -> float:
    """Energy released by the snap-back, E_R l / B = Delta E(P, alpha_s) (eq. 5.16), P/Pcr > 1."""
    r = check_load_ratio(load_ratio, above_critical=True)
    psi_s = fold_tip_angle(r)
    alpha_s = float(_elliptic.clamp_angle(omega_of(r), psi_s))
    psi_dest = TWO_PI - stable_tip_angle(r, TWO_PI - alpha_s)
    v = total_energy(r, np.array([psi_s, psi_dest]))
    return float(v[0] - v[1])


def _snap_clearance(load_ratio: float) -> float:
    """Signed distance of the far part of the fold shape from the clamp (zero at self-contact).

    The loop of the snapping rod sweeps past the clamp as P grows; at the point of the rod beyond
    s = l/4 closest to the clamp, the cross product p x t (signed distance of the clamp from the
    tangent line) changes sign when the loop passes through the clamp.
    """
    w = omega_of(load_ratio)
    psi_s = fold_tip_angle(load_ratio)
    s = np.linspace(0.25, 1.0, 3001)
    x, y, psi = _elliptic.shape(w, psi_s, s)
    i = int(np.argmin(x * x + y * y))

    def dist2(si):
        xs, ys, _ = _elliptic.shape(w, psi_s, np.array([si]))
        return float(xs[0] ** 2 + ys[0] ** 2)

    lo, hi = s[max(i - 1, 0)], s[min(i + 1, s.size - 1)]
    si = optimize.minimize_scalar(dist2, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12}).x
    xs, ys, ps = _elliptic.shape(w, psi_s, np.array([si]))
    return float(xs[0] * (-np.cos(ps[0])) - ys[0] * np.sin(ps[0]))


def self_intersection_load_ratio() -> float:
    """Load ratio P_si/Pcr (~ 9.161) at which the rod at the verge of snap-back touches the clamp.

    Thesis sec. 4.0.1: the lowest load for which the rotation of the clamp leads to self-contact.
    Found as the root of the signed clearance of the fold configuration from the clamp point.
    """
    return float(optimize.brentq(_snap_clearance, 8.0, 11.0, xtol=1e-10))


@dataclass(frozen=True)
class Trajectory:
    """Tip path of the stable branch as the clamp turns (thesis Fig. 4.4-4.7).

    Fields (arrays of shape (n,))
    ------
    alpha : clamp angle [rad], uniform on [0, 2 pi) for P <= Pcr, on [0, alpha_s] for P > Pcr.
    x, y : tip position / l (fixed frame, x right, y up).
    radius, phi : polar coordinates of the tip, r/l and angle from the downward vertical [rad] (eq. 4.3).
    tip_rotation : theta(l) [rad].
    clamp_moment : M(0)/(P l) [-].
    """

    load_ratio: float
    alpha: np.ndarray
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    phi: np.ndarray
    tip_rotation: np.ndarray
    clamp_moment: np.ndarray


def compass_trajectory(load_ratio, n: int = 361) -> Trajectory:
    """Tip trajectory over the stable branch, n >= 2 samples (alpha in [0, 2 pi) or [0, alpha_s]).

    Solved by ``stable_branch_state``, so load_ratio lies in [1e-8, 25], the range of its tables.
    """
    r = check_load_ratio(load_ratio, high=FAST_MAX_LOAD_RATIO)
    n = integer("n", n, 2)
    if r > 1.0:
        alpha = np.linspace(0.0, snap_angle(r), n)
    else:
        alpha = np.linspace(0.0, TWO_PI, n, endpoint=False)
    st = stable_branch_state(np.full(n, r), alpha)
    return Trajectory(
        load_ratio=r,
        alpha=alpha,
        x=st.x,
        y=st.y,
        radius=np.hypot(st.x, st.y),
        phi=polar_angle(st.x, st.y, alpha),
        tip_rotation=st.tip_rotation,
        clamp_moment=st.clamp_moment,
    )
