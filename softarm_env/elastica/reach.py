r"""Reach of the soft arm along its stable branch, and arm design for maximum reach (thesis ch. 4-5).

All extrema are taken over the stable branch before any snap-back (eq. 5.1): clamp angle
alpha in [0, pi] for the compass (P <= Pcr; by symmetry the rest of the turn mirrors it) and in
[0, alpha_s] for the catapult (P > Pcr). Along it the tip angle psi_l runs monotonically over
[0, pi] resp. [0, psi_s], and every tip quantity is a smooth function of psi_l, so extrema are
located on a psi_l grid and refined with Brent's method.

Units: lengths / l unless stated; "design" lengths are multiplied by sqrt(P/B), i.e. measured in
units of sqrt(B/P), for a fixed weight P and stiffness B (eq. 5.3-5.9); angles in rad; the tip
polar angle phi is measured from the downward vertical, counterclockwise (eq. 4.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from . import _elliptic
from ._checks import real, reals
from ._elliptic import LOAD_RATIO_RANGE, TWO_PI, omega_of
from .clamp import check_load_ratio, fold_tip_angle
from .tables import OPTIMAL_ARM_FIELDS, shipped_optimal_arms

_N_GRID = 801


def _branch_end(r: float) -> float:
    return fold_tip_angle(r) if r > 1.0 else math.pi


def _psi_grid(r: float, n: int = _N_GRID) -> np.ndarray:
    end = _branch_end(r)
    # Large loads put most of alpha in a small range of psi near 0: grade the grid there.
    return np.concatenate(
        [np.geomspace(1e-9 * end, 0.02 * end, n // 4, endpoint=False), np.linspace(0.02 * end, end, n - n // 4)]
    )


def _tip(r: float, psi):
    alpha, x, y, _ = _elliptic.tip_state(omega_of(r), psi)
    return alpha, x, y


def _tip_phi(x, y):
    return np.mod(np.arctan2(x, -y), TWO_PI)


def _extremum(fun, grid: np.ndarray, sense: float):
    """(psi, value) maximising sense * fun(psi) on [grid[0], grid[-1]]: grid search, then Brent."""
    vals = sense * fun(grid)
    i = int(np.argmax(vals))
    if i in (0, grid.size - 1):
        return float(grid[i]), float(vals[i] * sense)
    res = optimize.minimize_scalar(
        lambda p: -sense * float(fun(np.array([p]))[0]),
        bounds=(grid[i - 1], grid[i + 1]),
        method="bounded",
        options={"xatol": 1e-13},
    )
    p = float(res.x)
    return p, float(fun(np.array([p]))[0])


@dataclass(frozen=True)
class ReachExtrema:
    """Extreme tip positions on the stable branch (eq. 5.1-5.2), lengths / l, angles in rad.

    Fields
    ------
    load_ratio : P/Pcr.
    d_x, alpha_x : largest horizontal distance of the tip from the clamp and the clamp angle there.
    d_y, alpha_y : largest height of the tip above the clamp (negative if always below).
    r_min, alpha_r : smallest distance of the tip from the clamp.
    d_h, alpha_h : horizontal distance where the tip is level with the clamp (y = 0), the
        'longest horizontal reach'; None when no stable configuration has y = 0 (P/Pcr > 7.464).
    """

    load_ratio: float
    d_x: float
    alpha_x: float
    d_y: float
    alpha_y: float
    r_min: float
    alpha_r: float
    d_h: float | None
    alpha_h: float | None


def reach_extrema(load_ratio) -> ReachExtrema:
    """d_x, d_y, r_min and d_h (all / l) with their clamp angles, thesis Fig. 5.1."""
    r = check_load_ratio(load_ratio)
    grid = _psi_grid(r)

    def alpha_of(p):
        return float(_tip(r, p)[0])

    px, dx = _extremum(lambda p: _tip(r, p)[1], grid, +1.0)
    py, dy = _extremum(lambda p: _tip(r, p)[2], grid, +1.0)
    pr, rmin = _extremum(lambda p: np.hypot(*_tip(r, p)[1:]), grid, -1.0)
    _, _, y = _tip(r, grid)
    up = np.flatnonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))
    if up.size:
        i = int(up[0])
        ph = optimize.brentq(lambda p: float(_tip(r, p)[2]), grid[i], grid[i + 1], xtol=1e-15)
        _, xh, _ = _tip(r, ph)
        d_h, alpha_h = float(xh), alpha_of(ph)
    else:
        d_h = alpha_h = None
    return ReachExtrema(r, dx, alpha_of(px), dy, alpha_of(py), rmin, alpha_of(pr), d_h, alpha_h)


def phi_max(load_ratio) -> float:
    """Largest tip polar angle phi [rad] on the stable branch, P/Pcr > 1 (thesis Fig. 4.6, left)."""
    r = check_load_ratio(load_ratio, above_critical=True)
    return _phi_max(r)[1]


def _phi_max(r: float):
    return _extremum(lambda p: _tip_phi(*_tip(r, p)[1:]), _psi_grid(r), +1.0)


def phi_snap(load_ratio) -> float:
    """Tip polar angle phi_s [rad] at the verge of the snap-back, P/Pcr > 1 (thesis Fig. 4.6, left)."""
    r = check_load_ratio(load_ratio, above_critical=True)
    _, x, y = _tip(r, fold_tip_angle(r))
    return float(_tip_phi(x, y))


@dataclass(frozen=True)
class RadialReach:
    """Stable configuration whose tip lies on the ray of polar angle phi (largest radius if several).

    Fields: load_ratio; phi [rad]; radius r/l; alpha, the clamp angle [rad]; tip_angle psi_l [rad].
    """

    load_ratio: float
    phi: float
    radius: float
    alpha: float
    tip_angle: float


def radial_reach(load_ratio, phi) -> RadialReach:
    """Where the stable branch meets the ray of polar angle phi (eq. 4.3); ValueError if it never does.

    phi must lie in [0, pi] for P/Pcr <= 1 and in [0, phi_max(P/Pcr)] otherwise.
    """
    r = check_load_ratio(load_ratio)
    top = math.pi if r <= 1.0 else phi_max(r)
    phi = real("phi", phi, 0.0, top)
    out = _radial_reach(r, phi)
    if out is None:
        raise ValueError(
            f"phi must lie in [0, {top!r}] rad for load_ratio = {r} (the stable tip never reaches {phi!r})"
        )
    return out


def _radial_reach(r: float, phi: float, n_grid: int = _N_GRID) -> RadialReach | None:
    if phi == 0.0:  # the hanging rod, where the search below has no sign change to bracket
        return RadialReach(r, 0.0, 1.0, 0.0, 0.0)
    grid = _psi_grid(r, n_grid)
    _, x, y = _tip(r, grid)
    g = _tip_phi(x, y) - phi
    g[0] = -phi  # the hanging rod, phi = 0 (avoid the 2 pi wrap of atan2 at x = 0-)
    best = None
    for i in np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:])):
        if abs(g[i] - g[i + 1]) > math.pi:  # the 2 pi wrap of the polar angle, not a crossing
            continue
        # g[0] stands for the hanging rod at psi_l = 0, so the first bracket starts there
        lo = 0.0 if i == 0 else grid[i]
        p = optimize.brentq(lambda q: float(_tip_phi(*_tip(r, q)[1:])) - phi, lo, grid[i + 1], xtol=1e-15)
        a, xp, yp = (float(v) for v in _tip(r, p))
        rad = math.hypot(xp, yp)
        if best is None or rad > best.radius:
            best = RadialReach(r, phi, rad, a, p)
    if best is None and abs(g[-1]) < 1e-12:
        a, xp, yp = (float(v) for v in _tip(r, grid[-1]))
        best = RadialReach(r, phi, math.hypot(xp, yp), a, float(grid[-1]))
    return best


@dataclass(frozen=True)
class OptimalArm:
    """Arm length maximising the radial reach along polar angle phi for fixed P and B (eq. 5.9, Fig. 5.2).

    Fields
    ------
    phi : target polar angle of the tip [rad].
    load_ratio : optimal P/Pcr.
    arm_length : optimal l sqrt(P/B) = (pi/2) sqrt(P/Pcr) [-] (eq. 5.5).
    radius : r_max sqrt(P/B) [-], the reach in units of sqrt(B/P).
    radius_over_length : r_max / l.
    alpha : clamp angle that puts the tip on the ray [rad].
    on_boundary : True when the optimum has phi = phi_max(P/Pcr) (phi beyond the kink at 0.794 pi).
    """

    phi: float
    load_ratio: float
    arm_length: float
    radius: float
    radius_over_length: float
    alpha: float
    on_boundary: bool


PHI_RANGE = (0.25 * math.pi, math.pi)


_LOAD_SCAN = np.concatenate([np.linspace(1.0 + 1e-6, 10.0, 181), np.linspace(10.05, 40.0, 120)])


def _phi_max_scan() -> np.ndarray:
    global _PHI_MAX_SCAN
    if _PHI_MAX_SCAN is None:
        _PHI_MAX_SCAN = np.array([_phi_max(r)[1] for r in _LOAD_SCAN])
    return _PHI_MAX_SCAN


_PHI_MAX_SCAN = None


def _feasible_load_intervals(phi: float) -> list[tuple[float, float]]:
    """Intervals of P/Pcr whose stable tip reaches polar angle phi, i.e. phi_max(P/Pcr) >= phi.

    Every load up to Pcr reaches any phi in [0, pi]. Above it phi_max is not monotone (a shallow
    dip near 0.794 pi around P/Pcr ~ 2.7, Fig. 4.6), so the set can be two intervals; their ends
    are refined with Brent's method on phi_max - phi.
    """
    if phi >= math.pi:
        return [(1e-6, 1.0)]
    g = _phi_max_scan() - phi

    def f(r):
        return _phi_max(r)[1] - phi

    intervals, start = [], 1e-6
    for i in range(g.size - 1):
        if g[i] >= 0.0 > g[i + 1]:
            intervals.append((start, optimize.brentq(f, _LOAD_SCAN[i], _LOAD_SCAN[i + 1], xtol=1e-12)))
            start = None
        elif g[i] < 0.0 <= g[i + 1]:
            start = optimize.brentq(f, _LOAD_SCAN[i], _LOAD_SCAN[i + 1], xtol=1e-12)
    if start is not None:
        raise RuntimeError("phi_max does not fall below phi within the scanned loads")
    return intervals


def _best_in_interval(objective, lo: float, hi: float):
    grid = np.linspace(lo if lo > 1e-3 else 0.05, hi, 30)
    vals = np.array([objective(r) for r in grid])
    i = int(np.argmax(vals))
    if i == grid.size - 1:
        return hi, objective(hi), True
    a, b = grid[max(i - 1, 0)], grid[i + 1]
    r = optimize.minimize_scalar(lambda q: -objective(q), bounds=(a, b), method="bounded", options={"xatol": 1e-9}).x
    if objective(hi) >= objective(r):
        return hi, objective(hi), True
    return float(r), objective(r), False


def optimal_arm(phi) -> OptimalArm:
    """Arm length, reach and clamp angle maximising sqrt(P/Pcr) r(P/Pcr, phi)/l (eq. 5.9), phi in [pi/4, pi]."""
    phi = real("phi", phi)
    if not (PHI_RANGE[0] - 1e-12 <= phi <= PHI_RANGE[1] + 1e-12):
        raise ValueError(f"phi must lie in [pi/4, pi] = [{PHI_RANGE[0]!r}, {PHI_RANGE[1]!r}] rad, got {phi!r}")
    phi = min(max(phi, PHI_RANGE[0]), PHI_RANGE[1])
    # The arms the reaching environment tabulates are shipped, bit for bit the solved ones.
    shipped = shipped_optimal_arms().get(phi)
    if shipped is not None:
        fields = dict(zip(OPTIMAL_ARM_FIELDS, shipped))
        return OptimalArm(**{**fields, "on_boundary": bool(fields["on_boundary"])})
    return _solve_optimal_arm(phi)


def _solve_optimal_arm(phi: float) -> OptimalArm:
    """:func:`optimal_arm` solved (phi checked and in [pi/4, pi])."""

    def objective(r):
        rr = _radial_reach(r, phi)
        return -math.inf if rr is None else math.sqrt(r) * rr.radius

    # The feasibility limit itself is reached only to the root tolerance: evaluate just inside it.
    candidates = [_best_in_interval(objective, lo, hi * (1.0 - 1e-10)) for lo, hi in _feasible_load_intervals(phi)]
    r_opt, _, boundary = max(candidates, key=lambda c: c[1])
    rr = _radial_reach(r_opt, phi)
    arm = 0.5 * math.pi * math.sqrt(r_opt)
    return OptimalArm(
        phi=phi,
        load_ratio=float(r_opt),
        arm_length=arm,
        radius=arm * rr.radius,
        radius_over_length=rr.radius,
        alpha=rr.alpha,
        on_boundary=bool(boundary),
    )


@dataclass(frozen=True)
class ReachingArm:
    """Shortest arm whose stable quasi-static tip lies on a given point (inverse of eq. 4.3).

    Fields: arm_length l sqrt(P/B) [-] and load_ratio P/Pcr = (2 l sqrt(P/B) / pi)^2 (eq. 5.5);
    alpha, the clamp angle [rad] in [0, pi] (the point's side); error, the distance [-, in
    sqrt(B/P)] between the point and that tip: 0 up to the root tolerance when the point is
    reachable in the length range, else the arm of the range that comes closest along the ray.
    """

    arm_length: float
    load_ratio: float
    alpha: float
    error: float


#: Arm lengths l sqrt(P/B) = (pi/2) sqrt(P/Pcr) (eq. 5.5) of the load ratios in LOAD_RATIO_RANGE.
ARM_LENGTH_RANGE = tuple(omega_of(r) for r in LOAD_RATIO_RANGE)

# The psi grid only brackets the crossings that Brent's method then refines: a quarter of the
# default is enough on the stable branch and makes the inverse ~3x cheaper (it runs at every reset).
_N_GRID_INVERSE = 201


def reaching_arm(phi, radius, arm_range) -> ReachingArm:
    r"""Shortest arm length in ``arm_range`` whose stable tip reaches the point (phi, radius).

    For a fixed weight P and stiffness B, an arm of length l has the load ratio
    P/Pcr = 4 P l^2 / (pi^2 B) (eq. 5.5), and its stable tip meets the ray of polar angle phi
    (from the downward vertical) at the radius rho(l) = l r(P/Pcr, phi)/l of :func:`radial_reach`.
    The point is reached where rho(l) = radius: rho is unimodal in l with its maximum at the
    optimal arm of eq. (5.9), so there are up to two roots; the shorter one (the lower load ratio,
    further from any snap-back) is returned. Lengths are in units of sqrt(B/P): ``radius`` and
    ``arm_range`` = (lo, hi) with lo < hi inside ARM_LENGTH_RANGE = [1.57e-4, 22.2], the arms
    whose load ratio lies in ``LOAD_RATIO_RANGE``; phi in [0, pi] rad. Grid scan of rho over 16
    lengths (and a refined maximum, when the band of lengths that reach lies between grid
    points), then Brent's method to 1e-10. If no length in the range reaches the point, the arm
    whose rho comes closest to ``radius`` is returned with its ``error`` > 0 (or the shortest arm,
    if even that one reaches beyond the point).
    """
    phi = real("phi", phi, 0.0, math.pi)
    radius = real("radius", radius, 0.0, math.inf, low_open=True)
    ends = reals("arm_range", arm_range, *ARM_LENGTH_RANGE)
    if ends.shape != (2,) or not ends[0] < ends[1]:
        raise ValueError(f"arm_range must be a pair (lo, hi) of lengths [sqrt(B/P)] with lo < hi, got {arm_range!r}")
    lo, hi = float(ends[0]), float(ends[1])

    def load(arm):
        return (2.0 * arm / math.pi) ** 2

    def reach(arm):
        rr = _radial_reach(load(arm), phi, _N_GRID_INVERSE)
        return (-math.inf, math.nan) if rr is None else (arm * rr.radius, rr.alpha)

    grid = np.linspace(lo, hi, 16)
    rho = np.array([reach(a)[0] for a in grid])
    if not np.isfinite(rho).any():
        raise ValueError(f"phi = {phi!r} rad is beyond the stable reach of every arm in arm_range {arm_range!r}")
    above = np.flatnonzero(rho >= radius)
    if above.size == 0:
        # The band of lengths that reach can be narrower than the grid (points near r_max): refine the maximum.
        i = int(np.argmax(rho))
        left, right = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        res = optimize.minimize_scalar(
            lambda a: -reach(a)[0], bounds=(left, right), method="bounded", options={"xatol": 1e-10}
        )
        peak = float(res.x)
        reached = reach(peak)[0] >= radius
        arm = float(optimize.brentq(lambda a: reach(a)[0] - radius, left, peak, xtol=1e-10)) if reached else peak
    elif above[0] == 0:
        arm = lo
    else:
        i = int(above[0])
        arm = float(optimize.brentq(lambda a: reach(a)[0] - radius, grid[i - 1], grid[i], xtol=1e-10))
    rho_arm, alpha = reach(arm)
    return ReachingArm(arm, load(arm), float(alpha), abs(radius - rho_arm))
