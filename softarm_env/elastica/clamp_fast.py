r"""Vectorised stable-branch state of the rotating clamp, for use inside ``env.step``.

For many (P/Pcr, alpha) at once this returns the tip position, tip rotation and clamp moment on
the stable branch (thesis ch. 4). Design:

* The unknown is the tip angle psi_l, in which everything is smooth; solving alpha(psi_l) = alpha
  avoids the square-root singularity of the tip in alpha at the fold alpha_s.
* Tables built once on first use (~0.5 s) give the initial psi_l by bilinear interpolation.
  Rows: P/Pcr for P <= Pcr, sigma = sqrt(P/Pcr - 1) for P > Pcr (the fold moves like sigma near
  Pcr). Columns: c = 1 - (1 - alpha/pi)^(1/3) for P <= Pcr (at P = Pcr, alpha - pi ~ (psi_l - pi)^3)
  and c = 1 - sqrt(1 - alpha/alpha_s) for P > Pcr (alpha_s - alpha ~ (psi_s - psi_l)^2), so that
  psi_l is a smooth function of the column coordinate.
* Safeguarded Newton steps on the exact closed form converge to |d psi_l| < 1e-12, so the result is
  the exact elastica, not an interpolation. The formulas are those of ``_elliptic.tip_state`` and
  ``_elliptic.clamp_angle_slope``, fused into one pass here because one call must cost tens of
  microseconds. Near the fold the step solves the local quadratic model
  alpha + alpha' d + (1/2) alpha''_s d^2 = target (alpha''_s tabulated at the fold), whose left
  root stays on the stable side even where alpha' -> 0. A bracket [lo, hi] on the increasing part
  of alpha(psi_l) catches any step that would leave the branch (bisection instead).
* A batch of one takes a scalar path (``math`` and scalar scipy.special calls, same algorithm),
  because numpy's per-call overhead would dominate.

Symmetries used: alpha -> -alpha maps the branch onto itself with x -> -x (psi_l -> -psi_l); for
P <= Pcr the branch is 2 pi periodic, so only alpha in [0, pi] is solved. The ``"mirrored"`` branch
(where the rod lands after the snap) is the primary one shifted by 2 pi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import special

from . import _elliptic
from ._checks import real, reals
from ._elliptic import LOAD_RATIO_RANGE, MAX_ABS_ANGLE, TWO_PI, omega_of

PI = math.pi

#: Largest load ratio the tables cover; the smallest is LOAD_RATIO_RANGE[0], as for the closed form.
MIN_LOAD_RATIO = LOAD_RATIO_RANGE[0]
MAX_LOAD_RATIO = 25.0
_N_LOW_ROWS, _N_HIGH_ROWS, _N_COLS = 65, 193, 129
_PSI_FLOOR = 1e-12  # below it m rounds to 1: the rod is straight to machine precision
_NEWTON_TOL = 1e-12
_MAX_ITER = 60
# The pre-check accepts alpha up to this much past the tabulated alpha_s (interpolation error
# ~1e-7 rad near Pcr); beyond the true fold the Newton solve cannot meet alpha and that is rejected.
_FOLD_SLACK = 1e-6
# Up to this far past the exact fold angle alpha(psi_s) the fold state itself is returned.
_PAST_FOLD_TOL = 1e-9
_RESIDUAL_TOL = 1e-9  # [rad] of alpha where d alpha / d psi <= 1; times the slope where steeper
_ROUNDING = 4.0 * np.finfo(float).eps  # alpha residual that is rounding noise [rad per rad]


@dataclass(frozen=True)
class BranchState:
    """Stable-branch state for a batch (arrays of the broadcast input shape).

    Fields
    ------
    x, y : tip position / l, fixed frame (x right, y up, origin at the clamp).
    tip_rotation : theta(l) [rad] (eq. 3.3).
    clamp_moment : M(0)/(P l) = -x(l)/l, counterclockwise positive [-] (eq. 4.4).
    tip_angle : psi_l = theta(l) + alpha, tip tangent from the downward vertical [rad].
    """

    x: np.ndarray
    y: np.ndarray
    tip_rotation: np.ndarray
    clamp_moment: np.ndarray
    tip_angle: np.ndarray


# ------------------------------------------------------------------------------------ closed form


def _fused(omega, psi):
    """alpha, d alpha/d psi, x, y for psi in (0, pi] (arrays): one pass over the elliptic functions."""
    sh = np.sin(0.5 * psi)
    ch = np.cos(0.5 * psi)
    m1 = sh * sh
    m = ch * ch
    K = special.ellipkm1(m1)
    E = special.ellipe(m)
    u0 = K - omega
    sn, cn, dn, ph = special.ellipj(u0, m)
    E0 = special.ellipeinc(ph, m)
    # alpha = pi + 2 asin(-ch sn) = 4 asin(sqrt(d/2)) with d = 1 - ch sn, written without the
    # cancellation of 1 - ch sn as the rod straightens (small alpha): 1 - sn = cn^2 / (1 + sn).
    s4 = np.sin(0.25 * psi)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(sn > 0.0, 2.0 * s4 * s4 + ch * cn * cn / (1.0 + sn), 1.0 - ch * sn)
    d = np.clip(d, 0.0, 2.0)
    alpha = 4.0 * np.arcsin(np.sqrt(0.5 * d))
    slope = (sh * sn + cn * (dn * (E - E0 - m1 * omega) + m * sn * cn) / sh) / np.sqrt(
        np.maximum(d * (2.0 - d), 1e-300)
    )
    return alpha, slope, 2.0 * ch * cn / omega, (2.0 * E - K - 2.0 * E0 + u0) / omega


def _fused_scalar(omega, psi):
    """Scalar twin of ``_fused``."""
    sh = math.sin(0.5 * psi)
    ch = math.cos(0.5 * psi)
    m1 = sh * sh
    m = ch * ch
    K = float(special.ellipkm1(m1))
    E = float(special.ellipe(m))
    u0 = K - omega
    sn, cn, dn, ph = special.ellipj(u0, m)
    sn, cn, dn = float(sn), float(cn), float(dn)
    E0 = float(special.ellipeinc(ph, m))
    s4 = math.sin(0.25 * psi)
    d = 2.0 * s4 * s4 + ch * cn * cn / (1.0 + sn) if sn > 0.0 else 1.0 - ch * sn
    d = min(max(d, 0.0), 2.0)
    alpha = 4.0 * math.asin(math.sqrt(0.5 * d))
    slope = (sh * sn + cn * (dn * (E - E0 - m1 * omega) + m * sn * cn) / sh) / math.sqrt(max(d * (2.0 - d), 1e-300))
    return alpha, slope, 2.0 * ch * cn / omega, (2.0 * E - K - 2.0 * E0 + u0) / omega


# ------------------------------------------------------------------------------------ the solve


def _solve(omega, targets, hi, curv, guess):
    """Safeguarded Newton for alpha(psi) = target, psi in [floor, hi] where alpha increases.

    ``curv`` <= 0 is alpha'' at the fold (0 for loads below Pcr): the step is the left root of the
    quadratic model, which is Newton's step when curv = 0. Only unconverged entries are iterated.
    Returns psi, x, y at psi and the residual alpha(psi) - target.
    """
    n = targets.size
    psi = np.clip(guess, _PSI_FLOOR, hi)
    x = np.empty(n)
    y = np.empty(n)
    res = np.empty(n)
    act = np.arange(n)
    w, tg, cv = omega, targets, curv
    lo = np.full(n, _PSI_FLOOR)
    hi = hi.copy()
    p = psi
    for _ in range(_MAX_ITER):
        alpha, slope, xa, ya = _fused(w, p)
        r = alpha - tg
        below = r < 0.0
        lo = np.where(below, np.maximum(lo, p), lo)
        hi = np.where(below, hi, np.minimum(hi, p))
        with np.errstate(divide="ignore", invalid="ignore"):
            a = slope / -cv
            model = a - np.sqrt(np.maximum(a * a + 2.0 * r / -cv, 0.0))
            step = np.where(cv < 0.0, model, -r / slope)
        new = p + step
        bad = ~((new >= lo) & (new <= hi))  # also catches NaN
        new = np.where(bad, 0.5 * (lo + hi), new)
        # converged: step below tolerance, bracket closed, or alpha met to rounding (near the fold
        # a rounding-level residual over a tiny slope would otherwise keep psi flickering)
        done = (np.abs(new - p) < _NEWTON_TOL) | (hi - lo < _NEWTON_TOL) | (np.abs(r) <= _ROUNDING * (1.0 + tg))
        idx = act[done]
        psi[idx], x[idx], y[idx], res[idx] = p[done], xa[done], ya[done], r[done]
        if done.all():
            return psi, x, y, res
        keep = ~done
        act, p, lo, hi, w, tg, cv = act[keep], new[keep], lo[keep], hi[keep], w[keep], tg[keep], cv[keep]
    # Just above Pcr the closed form is evaluated with ~1e-11 rad of cancellation noise, on which
    # Newton can flicker between two neighbours: accept them at that noise floor.
    alpha, _, xa, ya = _fused(w, p)
    r = alpha - tg
    if np.all(np.abs(r) <= _RESIDUAL_TOL):
        psi[act], x[act], y[act], res[act] = p, xa, ya, r
        return psi, x, y, res
    raise RuntimeError("stable-branch Newton solve did not converge (please report this as a bug)")


def _solve_scalar(omega, target, hi, curv, guess):
    """Scalar twin of ``_solve``."""
    lo = _PSI_FLOOR
    psi = min(max(guess, lo), hi)
    for _ in range(_MAX_ITER):
        alpha, slope, x, y = _fused_scalar(omega, psi)
        res = alpha - target
        if res < 0.0:
            lo = max(lo, psi)
        else:
            hi = min(hi, psi)
        if curv < 0.0:
            a = slope / -curv
            step = a - math.sqrt(max(a * a + 2.0 * res / -curv, 0.0))
        else:
            step = -res / slope if slope != 0.0 else math.inf
        new = psi + step
        if not lo <= new <= hi:
            new = 0.5 * (lo + hi)
        if abs(new - psi) < _NEWTON_TOL or hi - lo < _NEWTON_TOL or abs(res) <= _ROUNDING * (1.0 + target):
            return psi, x, y, res
        psi = new
    if abs(res) <= _RESIDUAL_TOL:  # flicker on the evaluation noise just above Pcr (see _solve)
        return psi, x, y, res
    raise RuntimeError("stable-branch Newton solve did not converge (please report this as a bug)")


# ------------------------------------------------------------------------------------ tables


def _bilinear(table, row, col):
    """Bilinear interpolation on a uniform grid; row, col in index units (clipped to the grid)."""
    nr, nc = table.shape
    row = np.clip(row, 0.0, nr - 1.000001)
    col = np.clip(col, 0.0, nc - 1.000001)
    i = row.astype(np.intp)
    j = col.astype(np.intp)
    fr = row - i
    fc = col - j
    top = (1.0 - fc) * table[i, j] + fc * table[i, j + 1]
    bottom = (1.0 - fc) * table[i + 1, j] + fc * table[i + 1, j + 1]
    return (1.0 - fr) * top + fr * bottom


def _cubic_1d(values, pos):
    """4-point Lagrange interpolation on a uniform grid, pos in index units (arrays)."""
    n = values.size
    pos = np.clip(pos, 0.0, n - 1.0)
    i = np.clip(np.floor(pos).astype(np.intp) - 1, 0, n - 4)
    t = pos - i
    v0, v1, v2, v3 = values[i], values[i + 1], values[i + 2], values[i + 3]
    return (
        -v0 * (t - 1.0) * (t - 2.0) * (t - 3.0) / 6.0
        + v1 * t * (t - 2.0) * (t - 3.0) / 2.0
        - v2 * t * (t - 1.0) * (t - 3.0) / 2.0
        + v3 * t * (t - 1.0) * (t - 2.0) / 6.0
    )


def _cubic_1d_scalar(values, pos):
    n = len(values)
    pos = min(max(pos, 0.0), n - 1.0)
    i = min(max(int(pos) - 1, 0), n - 4)
    t = pos - i
    v0, v1, v2, v3 = values[i], values[i + 1], values[i + 2], values[i + 3]
    return (
        -v0 * (t - 1.0) * (t - 2.0) * (t - 3.0) / 6.0
        + v1 * t * (t - 2.0) * (t - 3.0) / 2.0
        - v2 * t * (t - 1.0) * (t - 3.0) / 2.0
        + v3 * t * (t - 1.0) * (t - 2.0) / 6.0
    )


def _bilinear_scalar(table, row, col):
    nr, nc = len(table), len(table[0])
    row = min(max(row, 0.0), nr - 1.000001)
    col = min(max(col, 0.0), nc - 1.000001)
    i, j = int(row), int(col)
    fr, fc = row - i, col - j
    t0, t1 = table[i], table[i + 1]
    return (1.0 - fr) * ((1.0 - fc) * t0[j] + fc * t0[j + 1]) + fr * ((1.0 - fc) * t1[j] + fc * t1[j + 1])


def _folds(omegas):
    """psi_s, alpha_s and alpha''(psi_s) for many loads above Pcr at once (vectorised bisection)."""
    grid = np.concatenate([np.geomspace(1e-9, 0.1, 300), np.linspace(0.1, PI, 900)[1:]])
    slope = _elliptic.clamp_angle_slope(omegas[:, None], grid[None, :])
    first = np.argmax(slope[:, :-1] * slope[:, 1:] <= 0.0, axis=1)
    lo, hi = grid[first], grid[first + 1]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        pos = _elliptic.clamp_angle_slope(omegas, mid) > 0.0
        lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
    psi_s = 0.5 * (lo + hi)
    h = 1e-5
    curv = (_elliptic.clamp_angle_slope(omegas, psi_s + h) - _elliptic.clamp_angle_slope(omegas, psi_s - h)) / (2 * h)
    return psi_s, _elliptic.clamp_angle(omegas, psi_s), curv


def _rows(omegas, targets, psi_hi, curv):
    """Exact psi_l at targets[i, :] for load i: monotone dense inversion, then Newton polish.

    The last column is the branch end psi_hi itself (fold, or psi_l = pi at alpha = pi).
    """
    dense_u = np.concatenate([np.geomspace(1e-9, 1e-2, 100), np.linspace(1e-2, 1.0, 800)[1:]])
    dense = psi_hi[:, None] * dense_u[None, :]
    a = np.maximum.accumulate(_elliptic.clamp_angle(omegas[:, None], dense), axis=1)
    inner = targets[:, :-1]
    guess = np.array([np.interp(inner[i], a[i], dense[i]) for i in range(inner.shape[0])])
    shape = inner.shape
    w = np.broadcast_to(omegas[:, None], shape).ravel()
    hi = np.broadcast_to(psi_hi[:, None], shape).ravel()
    cv = np.broadcast_to(curv[:, None], shape).ravel()
    tg = inner.ravel()
    psi, _, _, _ = _solve(w, np.maximum(tg, 1e-300), hi, cv, guess.ravel())
    psi = np.where(tg <= 0.0, 0.0, psi).reshape(shape)
    return np.hstack([psi, psi_hi[:, None]])


class _Tables:
    """Initial-guess tables (exact psi_l at the nodes) and the fold of every high-load row."""

    def __init__(self):
        cols = np.linspace(0.0, 1.0, _N_COLS)
        # P <= Pcr: rows r in [0, 1]; columns alpha = pi (1 - (1 - c)^3).
        self.low_scale = float(_N_LOW_ROWS - 1)
        r_low = np.linspace(0.0, 1.0, _N_LOW_ROWS)[1:]
        targets = np.broadcast_to(PI * (1.0 - (1.0 - cols) ** 3), (r_low.size, _N_COLS))
        low = _rows(omega_of(1.0) * np.sqrt(r_low), np.array(targets), np.full(r_low.size, PI), np.zeros(r_low.size))
        self.low = np.vstack([PI * (1.0 - (1.0 - cols) ** 3), low])  # rigid row: psi_l = alpha
        # P > Pcr: rows sigma = sqrt(r - 1) in (0, sigma_max]; columns alpha = alpha_s (1 - (1 - c)^2).
        sigma_max = math.sqrt(MAX_LOAD_RATIO - 1.0)
        sig = np.linspace(0.0, sigma_max, _N_HIGH_ROWS)
        w = omega_of(1.0) * np.sqrt(1.0 + sig[1:] ** 2)
        psi_s, alpha_s, curv = _folds(w)
        # at P = Pcr the fold degenerates into the inflection alpha = psi_l = pi
        self.psi_s = np.concatenate([[PI], psi_s])
        self.alpha_s = np.concatenate([[PI], alpha_s])
        self.curv_s = np.concatenate([[0.0], curv])
        w = np.concatenate([[omega_of(1.0)], w])
        targets = self.alpha_s[:, None] * (1.0 - (1.0 - cols[None, :]) ** 2)
        self.high = _rows(w, targets, self.psi_s, self.curv_s)
        self.high_scale = (_N_HIGH_ROWS - 1) / sigma_max
        # Plain lists for the scalar path (indexing a list is ~10x cheaper than a numpy scalar).
        self.low_list = self.low.tolist()
        self.high_list = self.high.tolist()
        self.psi_s_list = self.psi_s.tolist()
        self.alpha_s_list = self.alpha_s.tolist()
        self.curv_s_list = self.curv_s.tolist()


@lru_cache(maxsize=1)
def _tables() -> _Tables:
    return _Tables()


def snap_angle_fast(load_ratio):
    """alpha_s [rad] for P/Pcr in [1e-8, 25] (inf for P/Pcr <= 1, where the branch has no fold).

    For P > Pcr it is the exact clamp angle at the tabulated fold tip angle psi_s (interpolation
    error ~1e-7): alpha is stationary there, so this is alpha_s to ~|alpha''| 1e-14 and never above
    it, and ``stable_branch_state(r, snap_angle_fast(r))`` is always valid.
    """
    r = reals("load_ratio", load_ratio, MIN_LOAD_RATIO, MAX_LOAD_RATIO)
    t = _tables()
    rs = np.maximum(r, 1.0)
    psi_s = np.minimum(_cubic_1d(t.psi_s, np.sqrt(rs - 1.0) * t.high_scale), PI)
    alpha_s = _fused(0.5 * PI * np.sqrt(rs), psi_s)[0]
    return np.where(r > 1.0, alpha_s, np.inf)


# ------------------------------------------------------------------------------------ public entry


def _past_fold(r, alpha, alpha_s, branch):
    shift = " - 2 pi" if branch == "mirrored" else ""
    return ValueError(
        f"alpha = {alpha!r} is past the snap-back fold: for load_ratio = {r!r} the {branch} branch exists only "
        f"for |alpha{shift}| <= alpha_s = {alpha_s!r} rad"
    )


def _check_branch(branch):
    if branch not in ("primary", "mirrored"):
        raise ValueError(f"branch must be 'primary' or 'mirrored', got {branch!r}")


def _state_scalar(r: float, alpha: float, branch: str):
    if not MIN_LOAD_RATIO <= r <= MAX_LOAD_RATIO:  # False for NaN
        raise ValueError(f"load_ratio must lie in [{MIN_LOAD_RATIO}, {MAX_LOAD_RATIO}] for the fast path, got {r!r}")
    if not abs(alpha) <= MAX_ABS_ANGLE:
        raise ValueError(f"alpha must be finite and in [-{MAX_ABS_ANGLE}, {MAX_ABS_ANGLE}] rad, got {alpha!r}")
    t = _tables()
    a = alpha - TWO_PI if branch == "mirrored" else alpha
    neg = a < 0.0
    a = abs(a)
    turns = 0.0
    back = False
    if r <= 1.0:
        turns = math.floor(a / TWO_PI + 0.5)
        a -= TWO_PI * turns
        back = a < 0.0
        a = abs(a)
        hi, curv = PI, 0.0
        guess = _bilinear_scalar(t.low_list, r * t.low_scale, (1.0 - (1.0 - a / PI) ** (1.0 / 3.0)) * (_N_COLS - 1))
        alpha_s = math.inf
    else:
        hpos = math.sqrt(r - 1.0) * t.high_scale
        alpha_s = _cubic_1d_scalar(t.alpha_s_list, hpos)
        if a > alpha_s + _FOLD_SLACK:
            raise _past_fold(r, alpha, alpha_s, branch)
        hi = min(_cubic_1d_scalar(t.psi_s_list, hpos), PI)
        curv = min(_cubic_1d_scalar(t.curv_s_list, hpos), 0.0)
        if a > alpha_s - _FOLD_SLACK:  # near the fold: compare with the exact fold angle
            alpha_s = _fused_scalar(0.5 * PI * math.sqrt(r), hi)[0]
            if a > alpha_s + _PAST_FOLD_TOL:
                raise _past_fold(r, alpha, alpha_s, branch)
            a = min(a, alpha_s)
        col = (1.0 - math.sqrt(max(1.0 - a / alpha_s, 0.0))) * (_N_COLS - 1)
        guess = _bilinear_scalar(t.high_list, hpos, col)
    if a <= 0.0:
        psi, x, y = 0.0, 0.0, -1.0
    else:
        w = 0.5 * PI * math.sqrt(r)
        psi, x, y, res = _solve_scalar(w, a, hi, curv, guess)
        if abs(res) > _RESIDUAL_TOL * max(1.0, abs(_fused_scalar(w, psi)[1])):
            raise _past_fold(r, alpha, alpha_s, branch)
    if neg != back:
        x = -x
    if back:
        psi = -psi
    psi += TWO_PI * turns
    if neg:
        psi = -psi
    if branch == "mirrored":
        psi += TWO_PI
    return x, y, psi - alpha, -x, psi


def stable_branch_state(load_ratio, alpha, branch: str = "primary") -> BranchState:
    """Tip state on a stable branch for arrays of P/Pcr and clamp angle (exact elastica, vectorised).

    Parameters
    ----------
    load_ratio : array_like, P/Pcr in [1e-8, 25] (MIN_LOAD_RATIO, MAX_LOAD_RATIO).
    alpha : array_like [rad], clamp angle from the downward vertical, counterclockwise, |alpha| <= 1e4.
        ``branch="primary"``: the branch through alpha = 0, valid for |alpha| <= alpha_s(P) when
        P > Pcr and for every alpha when P <= Pcr (2 pi periodic).
        ``branch="mirrored"``: the branch through alpha = 2 pi that the rod snaps onto, valid for
        |alpha - 2 pi| <= alpha_s(P); it is the primary branch shifted by 2 pi, and at alpha in
        [0, 2 pi] the mirror image (x -> -x) of the primary branch at 2 pi - alpha.
    branch : "primary" or "mirrored".

    Returns
    -------
    BranchState with arrays of the broadcast shape; agrees with the closed form to ~1e-12
    (Newton to |d psi_l| < 1e-12). Up to 1e-9 rad past the fold the fold state itself is returned,
    so ``alpha = snap_angle_fast(P/Pcr)`` is always valid.

    Raises
    ------
    ValueError for load_ratio outside [1e-8, 25] or NaN, alpha non-finite, beyond 1e4 rad or past
    the fold, and for bools or strings in place of numbers.
    """
    _check_branch(branch)
    if np.ndim(load_ratio) == 0 and np.ndim(alpha) == 0:
        r = real("load_ratio", load_ratio, MIN_LOAD_RATIO, MAX_LOAD_RATIO)
        vals = _state_scalar(r, real("alpha", alpha, -MAX_ABS_ANGLE, MAX_ABS_ANGLE), branch)
        return BranchState(*(np.asarray(v) for v in vals))
    r, a = np.broadcast_arrays(
        reals("load_ratio", load_ratio, MIN_LOAD_RATIO, MAX_LOAD_RATIO),
        reals("alpha", alpha, -MAX_ABS_ANGLE, MAX_ABS_ANGLE),
    )
    shape = r.shape
    r = r.ravel()
    alpha_in = a.ravel()
    t = _tables()
    a = alpha_in - TWO_PI if branch == "mirrored" else alpha_in
    # Fold the problem onto alpha in [0, pi] (P <= Pcr) or [0, alpha_s] (P > Pcr).
    neg = a < 0.0
    a = np.abs(a)
    low = r <= 1.0
    turns = np.where(low, np.floor(a / TWO_PI + 0.5), 0.0)  # nearest multiple of 2 pi (P <= Pcr)
    a = a - TWO_PI * turns
    back = a < 0.0  # alpha -> -alpha about the nearest turn (P <= Pcr only)
    a = np.abs(a)
    hpos = np.sqrt(np.maximum(r - 1.0, 0.0)) * t.high_scale
    alpha_s = np.where(low, np.inf, _cubic_1d(t.alpha_s, hpos))
    past = a > alpha_s + _FOLD_SLACK
    if past.any():
        i = int(np.flatnonzero(past)[0])
        raise _past_fold(r[i], alpha_in[i], alpha_s[i], branch)
    hi = np.where(low, PI, np.minimum(_cubic_1d(t.psi_s, hpos), PI))
    curv = np.where(low, 0.0, np.minimum(_cubic_1d(t.curv_s, hpos), 0.0))
    near = np.flatnonzero(a > alpha_s - _FOLD_SLACK)
    if near.size:  # near the fold: compare with the exact fold angle alpha(psi_s)
        a_f = _fused(0.5 * PI * np.sqrt(r[near]), hi[near])[0]
        over = a[near] > a_f + _PAST_FOLD_TOL
        if over.any():
            i = int(near[np.flatnonzero(over)[0]])
            raise _past_fold(r[i], alpha_in[i], float(a_f[np.flatnonzero(over)[0]]), branch)
        alpha_s[near] = a_f
        a[near] = np.minimum(a[near], a_f)
    col_low = (1.0 - np.cbrt(np.maximum(1.0 - a / PI, 0.0))) * (_N_COLS - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        col_high = (1.0 - np.sqrt(np.maximum(1.0 - a / alpha_s, 0.0))) * (_N_COLS - 1)
    guess = np.where(low, _bilinear(t.low, r * t.low_scale, col_low), _bilinear(t.high, hpos, np.nan_to_num(col_high)))
    straight = a <= 0.0
    w = 0.5 * PI * np.sqrt(r)
    psi, x, y, res = _solve(w, np.where(straight, 1e-300, a), hi, curv, guess)
    unmet = ~straight & (np.abs(res) > _RESIDUAL_TOL)
    if unmet.any():
        # Where alpha(psi) is steep (large loads, small tip angles) one psi-ulp moves alpha by
        # more than 1e-9 rad: judge the residual against the slope there (the fold has slope 0).
        i = np.flatnonzero(unmet)
        slope = _fused(w[i], psi[i])[1]
        unmet[i] = np.abs(res[i]) > _RESIDUAL_TOL * np.maximum(1.0, np.abs(slope))
    if unmet.any():
        i = int(np.flatnonzero(unmet)[0])
        raise _past_fold(r[i], alpha_in[i], alpha_s[i], branch)
    psi = np.where(straight, 0.0, psi)
    x = np.where(straight, 0.0, x)
    y = np.where(straight, -1.0, y)
    # Undo the reductions: psi -> -psi about the turn, the 2 pi turns, alpha -> -alpha, the branch shift.
    x = np.where(neg ^ back, -x, x)
    psi = np.where(back, -psi, psi) + TWO_PI * turns
    psi = np.where(neg, -psi, psi)
    if branch == "mirrored":
        psi = psi + TWO_PI
    return BranchState(
        x=x.reshape(shape),
        y=y.reshape(shape),
        tip_rotation=(psi - alpha_in).reshape(shape),
        clamp_moment=(-x).reshape(shape),
        tip_angle=psi.reshape(shape),
    )


# ------------------------------------------------------------------------------------ env helpers


def primary_tip_or_none(load_ratio: float, alpha: float):
    """Scalar tip (x/l, y/l) on the primary stable branch at clamp angle ``alpha`` [rad], or None past its fold.

    The same numbers as ``stable_branch_state(load_ratio, alpha)`` (the same scalar solve, exact
    closed form to |d psi_l| < 1e-12), for use inside ``env.step``: no BranchState of 0-d arrays
    is built, and an alpha beyond the tabulated fold (|alpha| > alpha_s + 1e-6, which raises
    there) returns None without building an exception. ValueError for load_ratio outside
    [1e-8, 25] or alpha non-finite or beyond 1e4 rad, as ``stable_branch_state``.
    """
    r = float(load_ratio)
    a = float(alpha)
    if r > 1.0 and r <= MAX_LOAD_RATIO and math.isfinite(a):
        if abs(a) > tabulated_snap_angle(r) + _FOLD_SLACK:
            return None  # the first test of _state_scalar, which would raise
    try:
        x, y = _state_scalar(r, a, "primary")[:2]
    except ValueError:
        if r > 1.0 and r <= MAX_LOAD_RATIO and math.isfinite(a):
            return None  # past the exact fold angle (within 1e-6 rad of the tabulated one)
        raise
    return x, y


def tabulated_snap_angle(load_ratio: float) -> float:
    """alpha_s [rad] of the fast path's table for a scalar P/Pcr in [1e-8, 25] (cubic, ~1e-7 rad; inf at or below 1).

    The value ``stable_branch_state`` first tests an alpha against (it accepts |alpha| <=
    alpha_s + 1e-6 and then checks against the exact fold); ~0.5 us.
    """
    r = float(load_ratio)
    if not MIN_LOAD_RATIO <= r <= MAX_LOAD_RATIO:
        raise ValueError(
            f"load_ratio must lie in [{MIN_LOAD_RATIO}, {MAX_LOAD_RATIO}] for the fast path, got {load_ratio!r}"
        )
    if r <= 1.0:
        return math.inf
    t = _tables()
    return _cubic_1d_scalar(t.alpha_s_list, math.sqrt(r - 1.0) * t.high_scale)
