r"""Closed-form elastica of a clamped rod under a dead force at its free end.

This is the one place where the elliptic-function solution of thesis ch. 3 (eqs. 3.4-3.25) is
written. The rotating clamp (ch. 3-5), the snap-back massless model (ch. 6, eq. 6.6) and the
sliding sleeve (ch. 11, eqs. 11.7-11.12) all reduce to it: a rod of bending length l, clamped at
s = 0, loaded at s = l by a force of magnitude F along a fixed direction.

Conventions (all functions here)
--------------------------------
* "Force frame": the force points along -Y; X is Y rotated clockwise by pi/2; origin at the clamp.
  For the rotating clamp under gravity this is exactly the fixed frame of the package
  (x horizontal, y up).
* ``psi(s)``: angle of the rod tangent from the force direction, counterclockwise, in radians, so
  the unit tangent is ``(sin psi, -cos psi)``. For the clamp problem ``psi = theta + alpha``; the
  thesis works with ``psi_thesis = theta + alpha - pi`` (eq. 3.4).
* ``omega_l`` = l * sqrt(F / B), dimensionless. For the clamp, ``omega_l = (pi/2) sqrt(P/Pcr)``.
* Lengths returned are divided by l; the clamp moment is M(0) / (F l), counterclockwise positive.

Equilibrium (eq. 3.3/3.4):   B psi'' = F sin psi,   psi(0) = alpha,   psi'(l) = 0.

Derivation used here
--------------------
Write psi = pi + phi. Then phi'' = -omega^2 sin phi: in the "time" l - s the rod is a pendulum
released at rest (psi'(l) = 0) from the amplitude phi_l = psi_l - pi, so every equilibrium is
fixed by its tip angle psi_l alone and

    sin(phi / 2) = k sn(u, m),   u(s) = K(m) - omega (l - s),   k = sin(phi_l / 2) = -cos(psi_l / 2),

with m = k^2 the *parameter* scipy's ``ellipj``/``ellipk``/``ellipeinc`` take (eqs. 3.6, 3.14,
3.15). Integrating the tangent with d(2 eps(u) - u)/du = 2 dn^2 - 1 = cos phi and
d(-2 k cn u)/du = 2 k sn dn = sin phi (eq. 3.20) gives, with u0 = K - omega l (eqs. 3.23-3.25):

    alpha   = pi + 2 arcsin(k sn(u0))                                      (eq. 3.9 inverted)
    x(s)/l  = -2 k [cn(u0) - cn(u(s))] / (omega l)
    y(s)/l  = [2 eps(u(s)) - u(s) - 2 eps(u0) + u0] / (omega l),   eps(u) = E(am u | m)
    M(0)/(F l) = B psi'(0) / (F l) = 2 k cn(u0) / (omega l) = -x(l)/l     (moment balance)

The formula is valid for psi_l in [0, 2 pi]; other tip angles follow from the 2 pi periodicity
psi -> psi + 2 pi j (same shape, clamp angle alpha + 2 pi j). The mapping psi_l -> alpha is a
smooth function on the whole real line, so the equilibrium set at a given alpha is the root set
of ``clamp_angle(omega_l, psi_l) - alpha``, and folds (snap-back) are its stationary points.

Near the straight rod. For 1 - m < 1e-10, i.e. tip angles within 2e-5 rad of 2 pi j, scipy's
``ellipj`` switches to an expansion to first order in 1 - m, which is wrong near u = K, and
u0 = K - omega_l lies there unless omega_l is large (relative errors of up to 100 % in x). There
(omega_l < K/2) the same closed form is evaluated at w = omega_l instead (``_from_omega``), where
the expansion is accurate; the u0 form is used everywhere else, and always in ``clamp_fast``,
whose numbers the environments' recorded rollouts depend on. Just outside that band the u0
form still loses ~eps K / (omega_l sin(psi_r/2)) in x, relative: 1e-3 (2e-8 l) at P = 1e-8 Pcr
and 3e-8 at P = Pcr/2, for psi_r = 2.1e-5.

Stability (thesis sec. 3.3): the second variation is
    delta^2 V = 1/2 int_0^l (B eta'^2 + F cos(psi) eta^2) ds,   eta(0) = 0.
Its Jacobi field from the free end, eta'' = omega^2 cos(psi) eta with eta(l) = 1, eta'(l) = 0, is
d psi(s) / d psi_l. By Sturm oscillation theory the number of negative eigenvalues of the
Sturm-Liouville problem (-B eta'' + F cos psi eta = mu eta, eta(0) = 0, eta'(l) = 0) equals the
number of zeros of that Jacobi field in (0, l); the equilibrium is stable iff it has none, and
d alpha / d psi_l = eta(0) vanishes exactly at a fold.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy import integrate, optimize, special

TWO_PI = 2.0 * math.pi

#: P/Pcr over which the rotating-clamp closed form, evaluated with scipy.special, holds to ~5e-11
#: (lengths / l, angles in rad; checked against 60-digit arithmetic) for tip angles more than
#: 1e-2 rad from the straight rod (nearer, see "Near the straight rod" above). Below the range
#: the tip position, a difference of elliptic functions at K and K - omega_l divided by omega_l,
#: loses digits as ~5e-15 / omega_l (3e-11 at the lower end). Above it the fold's tip angle falls
#: below 2e-5, into the first-order expansion of ``ellipj`` at u0 near -K: at P/Pcr = 250 the tip
#: is off by 2e-7 l.
LOAD_RATIO_RANGE = (1e-8, 200.0)

#: Largest |clamp angle| [rad] accepted where the branch is 2 pi periodic: reducing alpha by
#: 2 pi j in double precision costs j * 2.4e-16 rad (TWO_PI is not 2 pi), 4e-13 rad at this bound.
MAX_ABS_ANGLE = 1e4

# Below this distance from the straight configurations psi_l = 0, 2 pi the parameter m rounds to 1
# and K(m) is infinite; the rod is then straight along the force to machine precision.
_STRAIGHT_EPS = 1e-12
# The tip state evaluated at omega_l (``_from_omega``) needs only m1 = sin^2(psi_l/2) > 0: it stays
# exact down to where m1 underflows. Cutting at _STRAIGHT_EPS instead would put the straight rod
# in place of tip angles ~1e-12, which large loads reach at clamp angles ~1e-12 cosh(omega_l)
# (4e-3 rad at P/Pcr = 200).
_TIP_STRAIGHT_EPS = 1e-150


def omega_of(load_ratio: float) -> float:
    """omega_l = l sqrt(P/B) = (pi/2) sqrt(P/Pcr), from Pcr = pi^2 B / (4 l^2) (thesis eq. 4.2)."""
    return 0.5 * math.pi * math.sqrt(load_ratio)


def _reduce(psi_l):
    """Split psi_l = psi_r + 2 pi j with psi_r in [0, 2 pi)."""
    psi_l = np.asarray(psi_l, dtype=float)
    j = np.floor(psi_l / TWO_PI)
    psi_r = psi_l - TWO_PI * j
    # psi_l just below a multiple of 2 pi can round to psi_r = 2 pi, whose sin(psi_r / 2) is the
    # rounding error of pi, not 0: it is the straight rod of the next turn
    up = psi_r >= TWO_PI
    return np.where(up, 0.0, psi_r), np.where(up, j + 1.0, j)


def _modulus(psi_r):
    """k = -cos(psi_l/2), m = k^2 and m1 = 1 - m = sin^2(psi_l/2), computed without cancellation."""
    k = -np.cos(0.5 * psi_r)
    m1 = np.sin(0.5 * psi_r) ** 2
    m = k * k
    return k, m, m1


def _complete_K(m, m1):
    # ellipkm1 keeps full accuracy when m -> 1 (rod close to straight along the force).
    return np.where(m < 0.5, special.ellipk(m), special.ellipkm1(m1))


class _AtClamp(NamedTuple):
    """Closed-form ingredients at the clamp, u0 = K(m) - omega_l (see the module docstring)."""

    omega_l: np.ndarray
    psi_r: np.ndarray  # tip angle reduced to [0, 2 pi)
    turns: np.ndarray  # psi_l = psi_r + 2 pi turns
    k: np.ndarray
    m: np.ndarray
    m1: np.ndarray
    straight: np.ndarray  # rows replaced by the straight-rod values
    K: np.ndarray
    u0: np.ndarray
    sn0: np.ndarray
    cn0: np.ndarray
    dn0: np.ndarray
    am0: np.ndarray


def _at_clamp(omega_l, psi_l, straight_tol) -> _AtClamp:
    """Shared set-up of the closed forms: reduced tip angle, modulus and Jacobi functions at u0.

    Rows closer than ``straight_tol`` (in |sin(psi_l/2)|) to a straight configuration get a dummy
    parameter m = 1/2, so nothing non-finite is computed; callers replace those rows by the
    straight-rod values.
    """
    omega_l, psi_l = np.broadcast_arrays(np.asarray(omega_l, float), np.asarray(psi_l, float))
    psi_r, j = _reduce(psi_l)
    k, m, m1 = _modulus(psi_r)
    straight = m1 < straight_tol**2
    ms = np.where(straight, 0.5, m)
    m1s = np.where(straight, 0.5, m1)
    K = _complete_K(ms, m1s)
    u0 = K - omega_l
    sn0, cn0, dn0, ph0 = special.ellipj(u0, ms)
    return _AtClamp(omega_l, psi_r, j, k, ms, m1s, straight, K, u0, sn0, cn0, dn0, ph0)


# scipy's ellipj switches to an expansion to first order in 1 - m at and above this parameter; the
# expansion is accurate only for |u| well below K.
_ELLIPJ_EXPANSION_M = 0.9999999999


def _near_straight(c: _AtClamp):
    """Rows whose u0 = K - omega_l is near K inside ellipj's expansion (see the module docstring)."""
    return (c.m >= _ELLIPJ_EXPANSION_M) & (c.omega_l < 0.5 * c.K)


def _from_omega(c: _AtClamp):
    """alpha, x, y of the closed form evaluated at w = omega_l, which is small where u0 is near K.

    With sn(K - w) = cd(w), cn(K - w) = k' sd(w) (DLMF 22.4.3) and the addition formula of
    eps(u) = E(am u | m) (DLMF 22.16.27), E - eps(K - w) = eps(w) - m sn(w) cd(w), so

        x / l = sin(psi_l) sd(w) / w,   y / l = [2 (eps(w) - m sn(w) cd(w)) - w] / w,

    and alpha = pi + 2 arcsin(k cd(w)) is 4 arcsin(sqrt(d/2)) for k < 0 and 2 pi minus that for
    k > 0, with d = 1 - |k| cd(w) = m1 / (dn(w) (dn(w) + |k| cn(w))), free of cancellation.
    """
    sn, cn, dn, ph = special.ellipj(c.omega_l, c.m)
    with np.errstate(invalid="ignore", divide="ignore"):  # in rows the caller discards
        d = c.m1 / (dn * (dn + np.abs(c.k) * cn))
        beta = 4.0 * np.arcsin(np.sqrt(0.5 * d))
        x = np.sin(c.psi_r) * sn / (dn * c.omega_l)
        y = (2.0 * (special.ellipeinc(ph, c.m) - c.m * sn * cn / dn) - c.omega_l) / c.omega_l
    return np.where(c.k < 0.0, beta, TWO_PI - beta), x, y


def clamp_angle(omega_l, psi_l):
    """Clamp angle alpha = psi(0) of the equilibrium whose free-end tangent angle is psi_l.

    Parameters
    ----------
    omega_l : float or array, l sqrt(F/B) > 0.
    psi_l : float or array, tip tangent angle from the force direction [rad], any real value.

    Returns
    -------
    alpha : ndarray [rad], the clamp angle (tangent angle at s = 0 from the force direction).
    """
    c = _at_clamp(omega_l, psi_l, _TIP_STRAIGHT_EPS)
    alpha = np.pi + 2.0 * np.arcsin(np.clip(c.k * c.sn0, -1.0, 1.0))
    near = _near_straight(c)
    if near.any():
        alpha = np.where(near, _from_omega(c)[0], alpha)
    return np.where(c.straight, c.psi_r, alpha) + TWO_PI * c.turns


def tip_state(omega_l, psi_l):
    """Clamp angle, tip position and clamp moment of the equilibrium with tip angle psi_l.

    Parameters
    ----------
    omega_l : float or array, l sqrt(F/B) > 0.
    psi_l : float or array [rad], tip tangent angle from the force direction.

    Returns
    -------
    alpha : ndarray [rad], clamp angle psi(0).
    x, y : ndarray, tip position / l in the force frame (force along -Y).
    moment : ndarray, clamp moment M(0) / (F l), counterclockwise positive (= -x by moment balance).
    """
    c = _at_clamp(omega_l, psi_l, _TIP_STRAIGHT_EPS)
    eps0 = special.ellipeinc(c.am0, c.m)
    alpha = np.pi + 2.0 * np.arcsin(np.clip(c.k * c.sn0, -1.0, 1.0))
    x = -2.0 * c.k * c.cn0 / c.omega_l
    y = (2.0 * special.ellipe(c.m) - c.K - 2.0 * eps0 + c.u0) / c.omega_l
    near = _near_straight(c)
    if near.any():
        alpha, x, y = (np.where(near, v, u) for v, u in zip(_from_omega(c), (alpha, x, y)))
    alpha = np.where(c.straight, c.psi_r, alpha)
    x = np.where(c.straight, 0.0, x)
    y = np.where(c.straight, -np.cos(c.psi_r), y)
    return alpha + TWO_PI * c.turns, x, y, -x


def shape(omega_l, psi_l, s):
    """Rod axis and tangent angle along the arc length, for one equilibrium.

    Parameters
    ----------
    omega_l : float, l sqrt(F/B) > 0.
    psi_l : float [rad], tip tangent angle from the force direction.
    s : array of arc lengths / l in [0, 1].

    Returns
    -------
    x, y : ndarray, positions / l in the force frame.
    psi : ndarray [rad], tangent angle from the force direction (continuous, psi(1) = psi_l).
    """
    s = np.asarray(s, dtype=float)
    psi_r, j = _reduce(float(psi_l))
    k, m, m1 = _modulus(psi_r)
    if m1 < _STRAIGHT_EPS**2:
        return np.zeros_like(s), -np.cos(psi_r) * s, np.full_like(s, float(psi_l))
    K = float(_complete_K(m, m1))
    u0 = K - omega_l
    u = K - omega_l * (1.0 - s)
    sn, cn, _, ph = special.ellipj(u, m)
    _, cn0, _, ph0 = special.ellipj(u0, m)
    x = -2.0 * k * (cn0 - cn) / omega_l
    y = (2.0 * special.ellipeinc(ph, m) - u - 2.0 * special.ellipeinc(ph0, m) + u0) / omega_l
    # phi = psi - pi from sin(phi/2) = k sn(u) and cos(phi/2) = dn(u) >= 0, made continuous.
    _, _, dn, _ = special.ellipj(u, m)
    phi = 2.0 * np.arctan2(k * sn, dn)
    return x, y, np.pi + phi + TWO_PI * j


def jacobi_field(omega_l, psi_l, n_points=401):
    """Jacobi field eta(s) = d psi(s) / d psi_l of the second variation (thesis sec. 3.3).

    Integrates eta'' = omega_l^2 cos(psi(s)) eta on s in [0, 1] (s scaled by l) from the free end,
    eta(1) = 1, eta'(1) = 0, with psi(s) from the closed form.

    Returns
    -------
    s : ndarray (n_points,), arc length / l, increasing.
    eta : ndarray (n_points,), the Jacobi field; eta[0] = d alpha / d psi_l.
    """
    w2 = float(omega_l) ** 2

    def rhs(s, z):
        _, _, psi = shape(omega_l, psi_l, np.array([s]))
        return [z[1], w2 * np.cos(psi[0]) * z[0]]

    s_eval = np.linspace(1.0, 0.0, n_points)
    sol = integrate.solve_ivp(rhs, (1.0, 0.0), [1.0, 0.0], t_eval=s_eval, rtol=1e-10, atol=1e-12)
    return sol.t[::-1], sol.y[0][::-1]


def instability_index(omega_l, psi_l, n_points=401):
    """Number of negative eigenvalues of the second variation: the zeros of the Jacobi field in (0, l).

    0 means stable (thesis sec. 3.3). Counted from sign changes of eta on a fine grid. The sign of
    eta at s = 0 takes part unless it is the fold's own zero (eta(0) = d alpha / d psi_l = 0,
    neutral): just past a fold the new zero sits within one grid step of the clamp.
    """
    _, eta = jacobi_field(omega_l, psi_l, n_points)
    scale = float(np.max(np.abs(eta)))
    start = 0 if abs(eta[0]) > 1e-9 * scale else 1
    inner = eta[start:]
    signs = np.sign(inner[np.abs(inner) > 1e-12 * scale])
    return int(np.count_nonzero(signs[1:] != signs[:-1]))


def tip_angles_at(omega_l, alpha, n_samples=4001):
    """All tip angles psi_l of equilibria at clamp angle ``alpha``, sorted.

    The equilibria are the roots of clamp_angle(omega_l, psi_l) = alpha. Since
    |clamp_angle - psi_l| <= 2 pi, every root lies in [alpha - 2 pi, alpha + 2 pi]; that window is
    sampled densely and each sign change is refined with Brent's method.
    """
    alpha = float(alpha)
    grid = np.linspace(alpha - TWO_PI, alpha + TWO_PI, n_samples)
    f = clamp_angle(omega_l, grid) - alpha
    roots = [grid[i] for i in np.flatnonzero(f == 0.0)]
    for i in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
        roots.append(
            optimize.brentq(
                lambda p: float(clamp_angle(omega_l, p)) - alpha, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-15
            )
        )
    return np.array(sorted(roots))


# ---------------------------------------------------------------------------------------------
# Slope of the clamp angle and closed-form energies.
# ---------------------------------------------------------------------------------------------


def clamp_angle_slope(omega_l, psi_l):
    r"""Derivative d alpha / d psi_l of ``clamp_angle`` (= eta(0) of the Jacobi field; zero at a fold).

    With u0 = K(m) - omega_l, sn0 = sn(u0|m), phi0 = am(u0|m), E0 = E(phi0|m), E = E(m), and
    dm/dpsi_l = -sin(psi_l)/2, differentiating alpha = pi + 2 arcsin(k sn0) through both u0(m) and
    the parameter of sn (dF/dm = (E(phi) - m1 F)/(2 m m1) - sin phi cos phi / (2 m1 dn), DLMF 19.4.2)
    gives, after the 1/m terms cancel,

        d alpha/d psi_l = [ sin(psi_l/2) sn0
                            + cn0 (dn0 (E - E0 - m1 omega_l) + m sn0 cn0) / sin(psi_l/2) ]
                          / sqrt(1 - k^2 sn0^2).

    At the straight configurations psi_l = 2 pi j the linearised elastica gives cosh(omega_l).

    Parameters
    ----------
    omega_l : float or array, l sqrt(F/B) > 0.
    psi_l : float or array [rad], tip tangent angle from the force direction.

    Returns
    -------
    ndarray, d alpha / d psi_l (dimensionless).
    """
    # Closer than 1e-7 to straight the division by sin(psi_l/2) loses accuracy: use the limit.
    c = _at_clamp(omega_l, psi_l, 1e-7)
    hs = np.where(c.straight, 1.0, np.sin(0.5 * c.psi_r))
    E0 = special.ellipeinc(c.am0, c.m)
    num = hs * c.sn0 + c.cn0 * (c.dn0 * (special.ellipe(c.m) - E0 - c.m1 * c.omega_l) + c.m * c.sn0 * c.cn0) / hs
    den = np.sqrt(np.maximum(1.0 - (c.k * c.sn0) ** 2, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = num / den
    return np.where(c.straight, np.cosh(c.omega_l), slope)


def bending_energy(omega_l, psi_l):
    r"""Bending energy U l / B = (1/2) int_0^1 (d psi / d(s/l))^2 d(s/l) of one equilibrium.

    The first integral of B psi'' = F sin psi with psi'(l) = 0 is psi'^2 = 2 (F/B)(cos psi_l - cos psi)
    and int_0^l cos psi ds = -Y(l) (the tangent is (sin psi, -cos psi)), so

        U l / B = omega_l^2 (cos psi_l + Y(l)/l),

    with Y the tip coordinate in the force frame (thesis eq. 5.13 uses the same reduction).
    """
    _, _, y, _ = tip_state(omega_l, psi_l)
    return np.asarray(omega_l, float) ** 2 * (np.cos(psi_l) + y)
