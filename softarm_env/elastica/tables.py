r"""Lookup tables and closed-form helpers of the clamped elastica that the environments evaluate inside ``step``.

Pure numpy (never imports mujoco or gymnasium), built on the exact fast path of
:mod:`softarm_env.elastica.clamp_fast`:

* :func:`branch_prediction`: the quasi-static tip of the clamped rod on the branch it is on,
  solved exactly (:func:`softarm_env.elastica.clamp_fast.primary_tip_or_none`, ~20-30 us a call)
  only for the branches that can be the nearest (:class:`BranchTipGrid` rules the others out);
* :class:`BranchTable` / :func:`branch_table`: the same prediction tabulated per load ratio
  (~1 us, error < 1e-5 l), where the load ratio is fixed during an episode (Catapult);
* :class:`BranchSurface` / :func:`branch_prediction_tabulated`: the same prediction tabulated
  over (P/Pcr, alpha) (a few us, error < 2e-5 l), where the load ratio changes within an
  episode (Reach, Sleeve: their -v1 configuration);
* :class:`EquilibriumLoadTable`: the sleeve's p_eq(alpha) (error < 1e-7);
* :func:`transition_load_values`: the sleeve's p_tr at given inclinations, stored (shipped for the
  default range, else cached on disk: :mod:`softarm_env.elastica.table_store`);
* :func:`shipped_optimal_arms`: the optimal arms of eq. 5.9 that the reaching env tabulates;
* :class:`SnapAngleTable`: alpha_s(P/Pcr) inside step;
* :func:`ballistic_landing`: where a released point mass meets the ground.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ._elliptic import TWO_PI
from .clamp_fast import (
    MAX_LOAD_RATIO,
    primary_tip_or_none,
    snap_angle_fast,
    stable_branch_state,
    tabulated_snap_angle,
)
from .table_store import read_shipped, stored_table

__all__ = [
    "branch_prediction",
    "ballistic_landing",
    "SnapAngleTable",
    "BranchTable",
    "branch_table",
    "BranchTipGrid",
    "branch_tip_grid",
    "BranchSurface",
    "branch_surface",
    "branch_prediction_tabulated",
    "EquilibriumLoadTable",
    "equilibrium_load_table",
    "transition_load_values",
    "shipped_optimal_arms",
    "OPTIMAL_ARM_FIELDS",
]


def branch_prediction(load_ratio, alpha, tip_xy_over_l=None, prefer=None, accept=0.25):
    r"""Quasi-static tip (x/l, y/l) of the clamped elastica at clamp angle alpha, on the branch the rod is on.

    For P <= Pcr there is one stable branch for every alpha. For P > Pcr the stable branches are
    the primary one (through alpha = 0) shifted by 2 pi k, branch k existing for
    |alpha - 2 pi k| <= alpha_s (thesis ch. 4; a shift by 2 pi is the same configuration with
    psi_l -> psi_l + 2 pi, so branch k at alpha is the primary branch at alpha - 2 pi k). Where two
    branches exist (bistability, e.g. alpha in [2 pi - alpha_s, alpha_s] after a snap-back) the
    branch the rod is on is the one whose tip is nearest the simulated tip ``tip_xy_over_l``.
    Without a simulated tip, branch 0 is returned where it exists.
    ``prefer`` (the branch of the previous step) is accepted without looking at the others when
    its tip lies within ``accept`` (in l) of the simulated tip: the two coexisting tips are then
    far apart, and this halves the cost inside step.

    Returns (x, y, k): tip / l and the branch index k (0 = the branch through alpha = 0).
    Each candidate that can win costs one exact closed-form solve
    (:func:`softarm_env.elastica.clamp_fast.primary_tip_or_none`, the scalar path of
    ``stable_branch_state``); a branch that does not exist at alpha is skipped. A candidate whose
    tip is provably farther from the simulated tip than one already solved, by the coarse table
    :class:`BranchTipGrid` and its error bound, is not solved: the result is the same as solving
    every candidate (tests/test_envs_branch_tables.py), at about half the cost where the preferred
    branch is not accepted (the sleeve).
    """
    r = float(load_ratio)
    a = float(alpha)
    if r <= 1.0:
        x, y = primary_tip_or_none(r, a)
        return x, y, 0

    def primary(ak):
        if abs(ak) >= TWO_PI:  # alpha_s < 2 pi: no branch this far
            return None
        return primary_tip_or_none(r, ak)

    use_grid = tip_xy_over_l is not None and BranchTipGrid.MIN_LOAD_RATIO <= r <= MAX_LOAD_RATIO
    bound = (lambda ak: branch_tip_grid().tip(r, ak)) if use_grid else None  # built on first need
    return _select_branch(a, primary, tip_xy_over_l, prefer, accept, bound, BranchTipGrid.ERROR_BOUND)


def _select_branch(alpha, primary, tip_xy_over_l, prefer, accept, approx=None, approx_error=0.0):
    """Pick the branch k (primary branch shifted by 2 pi k) the rod is on; see branch_prediction.

    ``primary(alpha - 2 pi k)`` returns the tip (x, y) / l of branch k, or None where it does not
    exist. ``approx(alpha - 2 pi k)``, if given, returns that tip to within ``approx_error`` (in l),
    or None only where the branch certainly does not exist; a candidate whose approximate distance
    minus ``approx_error`` exceeds the best exact distance so far cannot be the nearest and is not
    solved. Returns (x, y, k), or None if no candidate branch exists.
    """
    best = None
    if tip_xy_over_l is not None:
        tx, ty = float(tip_xy_over_l[0]), float(tip_xy_over_l[1])
        if prefer is not None:
            # The preferred branch first, before the candidate list is built: the common case
            # inside step, where the rod stays on its branch.
            tip = primary(alpha - TWO_PI * prefer)
            if tip is not None:
                x, y = tip
                d = (x - tx) ** 2 + (y - ty) ** 2
                if d < accept * accept:
                    return x, y, prefer
                best = (d, x, y, prefer)
    elif prefer is None:
        prefer = 0  # no simulated tip to decide: the branch through alpha = 0 where it exists
    k0 = math.floor(alpha / TWO_PI + 0.5)
    cands = (k0, k0 - 1, k0 + 1) if alpha - TWO_PI * k0 >= 0.0 else (k0, k0 + 1, k0 - 1)
    if prefer is not None:
        others = tuple(k for k in cands if k != prefer)
        cands = others if tip_xy_over_l is not None else (prefer,) + others  # with a tip: tried above
    for k in cands:
        ak = alpha - TWO_PI * k
        if approx is not None and best is not None:
            guess = approx(ak)
            if guess is None:
                continue
            lower = math.sqrt((guess[0] - tx) ** 2 + (guess[1] - ty) ** 2) - approx_error
            if lower > 0.0 and lower * lower > best[0]:
                continue  # provably farther than the best candidate solved so far
        tip = primary(ak)
        if tip is None:
            continue
        x, y = tip
        if tip_xy_over_l is None:
            return x, y, k
        d = (x - tx) ** 2 + (y - ty) ** 2
        if best is None or d < best[0]:
            best = (d, x, y, k)
    return None if best is None else best[1:]


class BranchTipGrid:
    r"""Coarse table of the primary-branch tip over (P/Pcr > 1, alpha), to rule out branches quickly.

    Not an elastica result: :func:`branch_prediction` uses it only to skip the exact solve of a
    branch that is provably not the nearest one, with the bound ``ERROR_BOUND`` (in l) on the
    table's error, for P/Pcr in [``MIN_LOAD_RATIO``, 25]. Rows rho = sqrt(sigma / sigma_max),
    sigma = sqrt(P/Pcr - 1) in [sqrt(1e-3), sqrt(24)] (129, uniform in rho: the branch changes
    fastest near Pcr), columns
    c = 1 - sqrt(1 - |alpha|/alpha_s) (129, uniform; the tip has a square-root singularity at the
    fold alpha_s), each row at its own alpha_s; values from one vectorised exact call of
    ``stable_branch_state`` (~0.3 s, once per process); bilinear interpolation, x odd and y even
    in alpha, with alpha_s of the query from the fast path's table
    (:func:`softarm_env.elastica.clamp_fast.tabulated_snap_angle`), so that it says "no branch"
    exactly where the fast path does. The largest error found on random points is given in
    tests/test_envs_branch_tables.py; ``ERROR_BOUND`` is several times that.
    """

    ERROR_BOUND = 0.01
    #: Below this load ratio the table is not used (the branch changes fastest near Pcr).
    MIN_LOAD_RATIO = 1.001
    _ROWS, _COLS = 129, 129

    def __init__(self):
        self._smax = math.sqrt(MAX_LOAD_RATIO - 1.0)
        self._rho0 = math.sqrt(math.sqrt(self.MIN_LOAD_RATIO - 1.0) / self._smax)
        rho = np.linspace(self._rho0, 1.0, self._ROWS)
        r = 1.0 + (self._smax * rho**2) ** 2
        self._row_scale = (self._ROWS - 1) / (1.0 - self._rho0)
        alpha_s = np.asarray(snap_angle_fast(r), float)
        c = np.linspace(0.0, 1.0, self._COLS)
        a = alpha_s[:, None] * (1.0 - (1.0 - c[None, :]) ** 2)
        st = stable_branch_state(np.broadcast_to(r[:, None], a.shape), np.minimum(a, alpha_s[:, None]))
        self._x = st.x.tolist()
        self._y = st.y.tolist()

    def tip(self, load_ratio, alpha):
        """Approximate (x, y) / l on the primary branch at P/Pcr in [MIN_LOAD_RATIO, 25].

        None past the fold (no branch).
        """
        a_s = tabulated_snap_angle(load_ratio)
        u = abs(alpha) / a_s
        if abs(alpha) > a_s + 1e-6:  # the fast path's own first test: no branch
            return None
        rho = math.sqrt(math.sqrt(load_ratio - 1.0) / self._smax)
        pos = min(max(rho - self._rho0, 0.0) * self._row_scale, self._ROWS - 1.000001)
        i = int(pos)
        f = pos - i
        cpos = (1.0 - math.sqrt(max(1.0 - u, 0.0))) * (self._COLS - 1)
        j = min(int(cpos), self._COLS - 2)
        g = cpos - j
        x0, x1, y0, y1 = self._x[i], self._x[i + 1], self._y[i], self._y[i + 1]
        x = (1.0 - f) * (x0[j] + g * (x0[j + 1] - x0[j])) + f * (x1[j] + g * (x1[j + 1] - x1[j]))
        y = (1.0 - f) * (y0[j] + g * (y0[j + 1] - y0[j])) + f * (y1[j] + g * (y1[j + 1] - y1[j]))
        return (-x if alpha < 0.0 else x), y


@functools.cache
def branch_tip_grid():
    """The process-wide :class:`BranchTipGrid` (built on first use)."""
    return BranchTipGrid()


class BranchTable:
    r"""Quasi-static tip of the clamped elastica at one load ratio, tabulated over the clamp angle.

    Built once per load ratio (one vectorised call of the fast path ``stable_branch_state`` on
    ``n`` nodes, ~3 ms) and evaluated by linear interpolation in a coordinate in which the tip is
    smooth: c = 1 - sqrt(1 - |a|/alpha_s) for P > Pcr (the tip has a square-root singularity at
    the fold) and c = 1 - (1 - |a|/pi)^(1/3) for P <= Pcr (cube root at a = pi when P = Pcr), the
    same coordinates as the tables of ``clamp_fast``. With n = 2049 the error is below 1e-5 l
    (checked in tests/test_envs_branch_tables.py); a query costs about a microsecond. Branches: k = 0 is the
    primary branch, k the primary shifted by 2 pi k (see :func:`branch_prediction`).
    """

    def __init__(self, load_ratio, n=2049):
        self.load_ratio = r = float(load_ratio)
        self.high = r > 1.0
        self.alpha_s = float(snap_angle_fast(r)) if self.high else math.pi
        c = np.linspace(0.0, 1.0, n)
        if self.high:
            a = self.alpha_s * (1.0 - (1.0 - c) ** 2)
        else:
            a = math.pi * (1.0 - (1.0 - c) ** 3)
        st = stable_branch_state(np.full(n, r), np.minimum(a, self.alpha_s))
        self._x = st.x.tolist()
        self._y = st.y.tolist()
        self._n1 = n - 1

    def _primary(self, a):
        """Tip (x/l, y/l) on the primary branch at |a| <= alpha_s (P > Pcr) or any a (P <= Pcr)."""
        if not self.high:
            a = math.remainder(a, TWO_PI)  # 2 pi periodic branch, reduced to [-pi, pi]
        sign = -1.0 if a < 0.0 else 1.0
        u = min(abs(a) / self.alpha_s, 1.0)
        c = 1.0 - (math.sqrt(1.0 - u) if self.high else (1.0 - u) ** (1.0 / 3.0))
        pos = c * self._n1
        i = min(int(pos), self._n1 - 1)
        f = pos - i
        x = self._x[i] + f * (self._x[i + 1] - self._x[i])
        y = self._y[i] + f * (self._y[i + 1] - self._y[i])
        return sign * x, y

    def predict(self, alpha, tip_xy_over_l=None, prefer=None, accept=0.25):
        """Same contract as :func:`branch_prediction`, from the table."""
        a = float(alpha)
        if not self.high:
            x, y = self._primary(a)
            return x, y, 0
        a_s = self.alpha_s
        found = _select_branch(
            a, lambda ak: None if abs(ak) > a_s else self._primary(ak), tip_xy_over_l, prefer, accept
        )
        if found is None:  # alpha_s is exceeded by rounding only
            k0 = math.floor(a / TWO_PI + 0.5)
            x, y = self._primary(math.copysign(a_s, a - TWO_PI * k0))
            return x, y, k0
        return found


_BRANCH_TABLES: dict = {}


def branch_table(load_ratio):
    """Cached :class:`BranchTable` for ``load_ratio`` (at most 64 kept)."""
    key = float(load_ratio)
    t = _BRANCH_TABLES.get(key)
    if t is None:
        if len(_BRANCH_TABLES) >= 64:
            _BRANCH_TABLES.clear()
        t = _BRANCH_TABLES[key] = BranchTable(key)
    return t


class SnapAngleTable:
    r"""alpha_s(P/Pcr) [rad] for the observations, interpolated linearly in sigma = sqrt(P/Pcr - 1).

    Built once from the vectorised ``snap_angle_fast`` on 1025 nodes of sigma in
    [0, sqrt(r_max - 1)]; alpha_s is smooth in sigma (it starts like pi + c sigma), so the linear
    interpolation error is below 1e-5 rad. A scalar query costs well under a microsecond-scale
    numpy call. Returns inf for P/Pcr <= 1 (no fold).
    """

    def __init__(self, r_max=MAX_LOAD_RATIO, n=1025):
        self._smax = math.sqrt(max(float(r_max), 1.0 + 1e-6) - 1.0)
        sig = np.linspace(0.0, self._smax, n)
        vals = np.asarray(snap_angle_fast(1.0 + np.maximum(sig, 1e-9) ** 2), float)
        vals[0] = math.pi
        self._vals = vals.tolist()
        self._scale = (n - 1) / self._smax
        self._n = n

    def __call__(self, r):
        if r <= 1.0:
            return math.inf
        pos = min(math.sqrt(r - 1.0) * self._scale, self._n - 1.000001)
        i = int(pos)
        f = pos - i
        return self._vals[i] * (1.0 - f) + self._vals[i + 1] * f


def ballistic_landing(x, y, vx, vy, ground_y, gravity):
    r"""Horizontal position [m] where a point mass released at (x, y) with (vx, vy) meets y = ground_y.

    Free flight without drag: y + vy t - g t^2 / 2 = ground_y, the positive root
    t = (vy + sqrt(vy^2 + 2 g (y - ground_y))) / g, then x + vx t. Needs y >= ground_y (else the
    time is taken as 0).
    """
    h = max(y - ground_y, 0.0)
    t = (vy + math.sqrt(vy * vy + 2.0 * gravity * h)) / gravity
    return x + vx * t


def _cubic_weights(f):
    """Lagrange weights of the 4 nodes -1, 0, 1, 2 at f in [0, 1] (cubic interpolation on a uniform grid)."""
    fm1, fm2, fp1 = f - 1.0, f - 2.0, f + 1.0
    return -f * fm1 * fm2 / 6.0, fp1 * fm1 * fm2 * 0.5, -fp1 * f * fm2 * 0.5, fp1 * f * fm1 / 6.0


def _stencil(pos, n):
    """First node i of the 4-node stencil around pos in [0, n - 1] and the offset f of pos from node i + 1."""
    i = int(pos)
    i = 1 if i < 1 else (n - 3 if i > n - 3 else i)
    return i - 1, pos - i


class BranchSurface:
    r"""Quasi-static tip of the clamped elastica on the primary branch, tabulated over (P/Pcr, alpha).

    For the environments whose load ratio changes within an episode (the feed changes l, the
    sleeve lets the rod slide), where :class:`BranchTable` (one load ratio) does not apply. Two
    tables of the exact fast path ``stable_branch_state``, evaluated by tensor-product cubic
    interpolation in coordinates in which the tip is smooth:

    * P/Pcr in [``HIGH_LOW``, 25]: rows uniform in sigma = sqrt(P/Pcr - 1), columns
      c = 1 - sqrt(1 - |alpha|/alpha_s) (the square-root singularity at the fold), alpha_s of the
      query interpolated from the rows' exact values;
    * P/Pcr in [0, ``LOW_HIGH``]: rows uniform in -log(1 - P/Pcr) (the tip near alpha = pi grows
      like 1 / (1 - P/Pcr) towards the buckling load), columns c = 1 - (1 - |alpha|/pi)^(1/3)
      (alpha reduced to [-pi, pi]: the branch is 2 pi periodic there);

    x odd and y even in alpha. Where the tables are not smooth enough, the exact scalar solve
    (:func:`softarm_env.elastica.clamp_fast.primary_tip_or_none`) answers instead: around
    P/Pcr = 1, where the fold appears, and within ``FOLD_BAND`` of the fold (|alpha| / alpha_s
    > 1 - FOLD_BAND), which also makes "no branch" (None) the exact path's answer. The error of
    the tabulated tip is below ``ERROR_BOUND`` (in l; the largest error found on random points is
    given in tests/test_envs_branch_tables.py). A query costs a few microseconds instead of the
    exact solve's tens. Its values come from one vectorised exact call on about 30 000 nodes
    (:meth:`compute`, ~0.7 s of one core); they are shipped with the package and loaded once per
    process by :func:`branch_surface` (:mod:`softarm_env.elastica.table_store`).
    """

    ERROR_BOUND = 2e-5
    HIGH_LOW = 1.1
    LOW_HIGH = 0.9
    FOLD_BAND = 2e-3
    _HIGH_ROWS, _HIGH_COLS = 97, 193
    _LOW_ROWS, _LOW_COLS = 41, 257

    def __init__(self, tables=None):
        s_lo, s_hi = math.sqrt(self.HIGH_LOW - 1.0), math.sqrt(MAX_LOAD_RATIO - 1.0)
        self._s_lo = s_lo
        self._s_scale = (self._HIGH_ROWS - 1) / (s_hi - s_lo)
        self._r_scale = (self._LOW_ROWS - 1) / -math.log1p(-self.LOW_HIGH)
        self._c_hi = 1.0 - math.sqrt(self.FOLD_BAND)
        if tables is None:
            tables = self.compute()
        hx, hy, a_s, lx, ly = tables
        self._hx, self._hy, self._alpha_s = hx, hy, a_s
        self._lx, self._ly = lx, ly

    @classmethod
    def compute(cls):
        """The table values (exact fast path) as nested lists: high x, high y, alpha_s of the rows, low x, low y."""
        sig = np.linspace(math.sqrt(cls.HIGH_LOW - 1.0), math.sqrt(MAX_LOAD_RATIO - 1.0), cls._HIGH_ROWS)
        r = 1.0 + sig**2
        a_s = np.asarray(snap_angle_fast(r), float)
        # columns up to the edge of the fold band, where the exact solve takes over
        c = np.linspace(0.0, 1.0 - math.sqrt(cls.FOLD_BAND), cls._HIGH_COLS)
        a = a_s[:, None] * (1.0 - (1.0 - c[None, :]) ** 2)
        st = stable_branch_state(np.broadcast_to(r[:, None], a.shape), np.minimum(a, a_s[:, None]))
        rl = -np.expm1(-np.linspace(0.0, -math.log1p(-cls.LOW_HIGH), cls._LOW_ROWS))
        rl[0] = 1e-8  # the fast path's smallest load ratio (the straight rod)
        cl = np.linspace(0.0, 1.0, cls._LOW_COLS)
        al = math.pi * (1.0 - (1.0 - cl) ** 3)
        sl = stable_branch_state(
            np.broadcast_to(rl[:, None], (rl.size, cl.size)), np.broadcast_to(al[None, :], (rl.size, cl.size))
        )
        return st.x.tolist(), st.y.tolist(), a_s.tolist(), sl.x.tolist(), sl.y.tolist()

    @staticmethod
    def _interp(tx, ty, i, wr, j, wc):
        return BranchSurface._weighted(tx, i, wr, j, wc), BranchSurface._weighted(ty, i, wr, j, wc)

    @staticmethod
    def _weighted(t, i, wr, j, wc):
        # unrolled (this runs inside env.step): the sums in the order of a loop over the 4 rows
        c0, c1, c2, c3 = wc
        w0, w1, w2, w3 = wr
        j1, j2, j3 = j + 1, j + 2, j + 3
        a, b, c, d = t[i], t[i + 1], t[i + 2], t[i + 3]
        return (
            w0 * (c0 * a[j] + c1 * a[j1] + c2 * a[j2] + c3 * a[j3])
            + w1 * (c0 * b[j] + c1 * b[j1] + c2 * b[j2] + c3 * b[j3])
            + w2 * (c0 * c[j] + c1 * c[j1] + c2 * c[j2] + c3 * c[j3])
            + w3 * (c0 * d[j] + c1 * d[j1] + c2 * d[j2] + c3 * d[j3])
        )

    def tip(self, load_ratio, alpha):
        """(x, y) / l on the primary branch at (P/Pcr, alpha), or None where the branch does not exist."""
        r, a = load_ratio, alpha
        if self.HIGH_LOW <= r <= MAX_LOAD_RATIO:
            pos = (math.sqrt(r - 1.0) - self._s_lo) * self._s_scale
            i, f = _stencil(pos, self._HIGH_ROWS)
            wr = _cubic_weights(f)
            s = self._alpha_s
            a_s = wr[0] * s[i] + wr[1] * s[i + 1] + wr[2] * s[i + 2] + wr[3] * s[i + 3]
            u = abs(a) / a_s
            c = 1.0 - math.sqrt(1.0 - u) if u < 1.0 else 1.0
            if c > self._c_hi:
                return primary_tip_or_none(r, a)  # the fold band: exact, and None past the fold
            cpos = c * (self._HIGH_COLS - 1) / self._c_hi
            j, g = _stencil(cpos, self._HIGH_COLS)
            x, y = self._interp(self._hx, self._hy, i, wr, j, _cubic_weights(g))
        elif 0.0 <= r <= self.LOW_HIGH and math.isfinite(a):
            if not -math.pi <= a <= math.pi:
                a = math.remainder(a, TWO_PI)
            u = min(abs(a) / math.pi, 1.0)
            i, f = _stencil(-math.log1p(-r) * self._r_scale, self._LOW_ROWS)
            j, g = _stencil((1.0 - (1.0 - u) ** (1.0 / 3.0)) * (self._LOW_COLS - 1), self._LOW_COLS)
            x, y = self._interp(self._lx, self._ly, i, _cubic_weights(f), j, _cubic_weights(g))
        else:
            return primary_tip_or_none(r, a)  # around P/Pcr = 1, and the fast path's own errors
        return (-x if a < 0.0 else x), y


def branch_surface_params():
    """The parameters the :class:`BranchSurface` tables depend on (the key of their stored copy)."""
    s = BranchSurface
    return dict(
        high_low=s.HIGH_LOW,
        low_high=s.LOW_HIGH,
        fold_band=s.FOLD_BAND,
        high_shape=[s._HIGH_ROWS, s._HIGH_COLS],
        low_shape=[s._LOW_ROWS, s._LOW_COLS],
        max_load_ratio=MAX_LOAD_RATIO,
    )


_SURFACE_ARRAYS = ("hx", "hy", "a_s", "lx", "ly")


def compute_branch_surface():
    """The :class:`BranchSurface` tables as float arrays (exact fast path; ~0.7 s of one core)."""
    return dict(zip(_SURFACE_ARRAYS, (np.asarray(t, float) for t in BranchSurface.compute())))


@functools.cache
def branch_surface():
    """The process-wide :class:`BranchSurface`, its values shipped with the package (else cached, else computed)."""
    z = stored_table(
        "branch_surface",
        branch_surface_params(),
        compute_branch_surface,
        what="the tabulated elastica branch surface",
        duration="about a second",
    )
    return BranchSurface(tuple(z[k].tolist() for k in _SURFACE_ARRAYS))


def branch_prediction_tabulated(load_ratio, alpha, tip_xy_over_l=None, prefer=None, accept=0.25):
    """:func:`branch_prediction` from :class:`BranchSurface` (error < ``BranchSurface.ERROR_BOUND`` l, a few us).

    The same branch rule (the preferred branch within ``accept`` of the simulated tip, else the
    nearest existing one); the tips compared are the tabulated ones.
    """
    r = float(load_ratio)
    a = float(alpha)
    surface = branch_surface()
    if r <= 1.0:
        x, y = surface.tip(r, a)
        return x, y, 0
    a_pref = t_pref = None
    if tip_xy_over_l is not None and prefer is not None:
        # The preferred branch first, as _select_branch does (the common case inside step), and
        # kept for it when it is not accepted.
        a_pref = a - TWO_PI * prefer
        t_pref = surface.tip(r, a_pref) if abs(a_pref) < TWO_PI else None
        if t_pref is not None:
            x, y = t_pref
            if (x - float(tip_xy_over_l[0])) ** 2 + (y - float(tip_xy_over_l[1])) ** 2 < accept * accept:
                return x, y, prefer

    def primary(ak):
        if ak == a_pref:
            return t_pref
        if abs(ak) >= TWO_PI:  # alpha_s < 2 pi: no branch this far
            return None
        return surface.tip(r, ak)

    return _select_branch(a, primary, tip_xy_over_l, prefer, accept)


def transition_load_params(alphas, damping_ratio, rtol, scan_step, tau_max):
    """The key parameters of :func:`transition_load_values` (exact floats)."""
    return dict(
        alpha=[float(a) for a in alphas],
        damping_ratio=float(damping_ratio),
        rtol=float(rtol),
        scan_step=float(scan_step),
        tau_max=float(tau_max),
    )


def transition_load_values(alphas, damping_ratio, *, rtol, scan_step, tau_max):
    r"""The sleeve's transition loads p_tr at the inclinations ``alphas`` [rad], stored.

    Each value is ``softarm_env.elastica.sleeve_map.transition_load(alpha, damping_ratio,
    rtol=rtol, scan_step=scan_step, tau_max=tau_max)`` (thesis ch. 13, eq. 13.3), which costs
    about ten seconds of one core per inclination; the values for the default range of the
    sleeve environment are shipped with the package and any others are computed once and cached
    on disk (:func:`softarm_env.elastica.table_store.stored_table`). Returns a list of floats
    (p = m g l0^2 / B), one per alpha.
    """
    from .sleeve_map import transition_load

    params = transition_load_params(alphas, damping_ratio, rtol, scan_step, tau_max)
    alphas = params["alpha"]

    def compute():
        kw = dict(rtol=params["rtol"], scan_step=params["scan_step"], tau_max=params["tau_max"])
        return {"p_tr": [float(transition_load(a, params["damping_ratio"], **kw)) for a in alphas]}

    z = stored_table(
        "p_tr",
        params,
        compute,
        what=(
            f"the sleeve's transition load p_tr at {len(alphas)} inclinations in "
            f"[{min(alphas):.4f}, {max(alphas):.4f}] rad (zeta = {params['damping_ratio']:g})"
        ),
        duration=f"about {10 * len(alphas)} s of one core, once",
    )
    return z["p_tr"].tolist()


#: The fields of :class:`softarm_env.elastica.reach.OptimalArm`, in the order of the shipped arrays.
OPTIMAL_ARM_FIELDS = ("phi", "load_ratio", "arm_length", "radius", "radius_over_length", "alpha", "on_boundary")


@functools.cache
def shipped_optimal_arms():
    r"""{phi: field values} of the optimal arms (eq. 5.9) shipped with the package.

    They are the arms at the target directions the reaching environment tabulates at its
    defaults (the Chebyshev nodes of its ``optimal_phi_range``): ``optimal_arm(phi)`` returns the
    shipped arm for exactly these phi, bit for bit the solved one
    (tests/test_cold_start.py recomputes them), and solves for any other. Empty if the package
    ships none.
    """
    z = read_shipped("optimal_arms")
    if z is None:
        return {}
    rows = np.column_stack([z[f] for f in OPTIMAL_ARM_FIELDS]).tolist()
    return {row[0]: row for row in rows}


class EquilibriumLoadTable:
    r"""The sleeve's quasi-static equilibrium load p_eq(alpha), tabulated.

    The load is that of :func:`softarm_env.elastica.sleeve_static.sleeve_equilibrium_load`.

    p_eq falls from K(1/2)^2 at alpha = 0 to 0 at alpha = pi/2, where it has a half-integer power
    series in pi/2 - alpha; in t = sqrt(pi/2 - alpha) it is smooth, so the table holds ``n`` nodes
    uniform in t and is evaluated by cubic interpolation (error below ``ERROR_BOUND``, the largest
    found being given in tests/test_envs_branch_tables.py), ~1 us instead of ~15. Returns 0 for
    alpha outside [0, pi/2], where the equilibrium does not exist (the environment's convention).
    """

    ERROR_BOUND = 1e-7

    def __init__(self, n=257):
        from .sleeve_static import sleeve_equilibrium_load

        t_max = math.sqrt(0.5 * math.pi)
        t = np.linspace(0.0, t_max, n)
        self._vals = [
            sleeve_equilibrium_load(min(max(0.5 * math.pi - float(v) * float(v), 0.0), 0.5 * math.pi)) for v in t
        ]
        self._vals[0] = 0.0
        self._scale = (n - 1) / t_max
        self._n = n

    def __call__(self, alpha):
        if not 0.0 <= alpha <= 0.5 * math.pi:
            return 0.0
        i, f = _stencil(math.sqrt(0.5 * math.pi - alpha) * self._scale, self._n)
        w0, w1, w2, w3 = _cubic_weights(f)
        v = self._vals
        return max(w0 * v[i] + w1 * v[i + 1] + w2 * v[i + 2] + w3 * v[i + 3], 0.0)


@functools.cache
def equilibrium_load_table():
    """The process-wide :class:`EquilibriumLoadTable`."""
    return EquilibriumLoadTable()
