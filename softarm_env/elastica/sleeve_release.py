r"""Sudden release of a straight rod from a frictionless sliding sleeve: massless-rod dynamics.

Thesis ch. 11-12. The rod's inertia is neglected, so the only inertia is the lumped mass m at the
tip; the rod is an elastica at every instant (closed form, eqs. 11.7-11.12) and the sleeve imposes
the axial balance with the configurational force (eq. 12.1_3). Conventions (binding, package-wide):
sleeve inclination alpha from the *upward* vertical (alpha = 0: the rod points up), origin at the
sleeve exit, sleeve frame x_bar along the outward sleeve axis e = (sin alpha, cos alpha) and
y_bar = e turned by +90 degrees (eq. 10.6); dimensionless load p = m g ell0^2 / B (eq. 12.12),
time tau = t / sqrt(ell0 / g) (eq. 12.10), lambda = ell / ell0, xi = x/ell0, eta = y/ell0 (eq. 12.11,
global frame: x right, y up).

Model actually integrated
-------------------------
:mod:`.sleeve_family` shows that the sleeve condition makes the rod's end orthogonal to the
resultant at all times, so the admissible shapes form one universal curve and the rod's energy at a
tip position r = rho (cos phi, sin phi) (sleeve frame) is W = (B/rho) w(phi). Eqs. (12.1) are then
the index-1 DAE whose algebraic unknown (ell, or theta_l and beta) is an explicit function of the
mass position, and the motion is the ODE

    m r'' = -m g (cos alpha, sin alpha) - grad W(r) - c(ell) r',   ell = rho L(phi),     (12.1)
    c(ell) = 2 zeta sqrt(3 m B / ell^3)                                                    (12.3)

(dimensionless damping upsilon = 2 sqrt(3) zeta / sqrt(p lambda^3), eq. 12.13). The resultant is
R = |grad W| and beta is the *clockwise* angle, from +x_bar, of the force that the rod exerts on
the mass, R (cos beta, -sin beta) in the sleeve frame, so that the elastica reads
B theta'' + R sin(theta - beta) = 0 (eq. 11.4) with theta the clockwise rotation.

Small-displacement regime (eqs. 12.6-12.9), switched in and out as the thesis does: while
|y_bar| < ell/200 the end position is x_bar = ell, y_bar = N_y ell^3 / (3B), i.e.

    m x_bar'' = -m g cos alpha + 9 B y_bar^2 / (2 x_bar^4) - c x_bar',
    m y_bar'' = -m g sin alpha - 3 B y_bar / x_bar^3 - c y_bar',                          (12.9)

the Lagrangian system of the energy 3 B y_bar^2 / (2 x_bar^3). The release starts in it (12.14).
(The thesis needs it against the stiffening of its DAE near the straight rod; the reduced ODE has
no such stiffness, and the tests show that the switching changes lambda(tau) by < 1e-4.)
At each switch the mass state is continuous while ell and ell' jump (eq. 12.15); the jumps are
reported. Switches are located on the dense output (to ~1e-10 in tau) with the switching function
|y_bar| - x_bar/200 in both directions; the small regime is left as soon as a step ends outside
the band.

Outcome. Injection when lambda reaches ``injection_ratio`` (the rod then keeps sliding in: the
axial pull of gravity beats the configurational force ~ p lambda^2); ejection when lambda reaches
``length_ratio`` (= l/ell0, the whole rod out of the sleeve) or when the tip reaches the fold of
the admissible family, |phi| = phi_f = 0.5532 pi: there the first-mode shape (a minimum of the rod
energy over ell at fixed tip) merges with the second-branch shape (omega > omega_f, longer ell)
and past it no massless shape satisfies the sleeve balance; ell' diverges on the approach (the
rod slides out without bound), so the rod is thrown out. At 15 deg most ejections end this way.
The default length_ratio 3 and injection_ratio 0.05 are not tuning knobs: the outcomes are the
same for length_ratio 2..6 and injection_ratio 0.01..0.1 (0.2 misses rebounds).

Energy balance (eq. 12.16): with E = m |r'|^2/2 + m g y + W (the regime's W) and D(t) the energy
dissipated by the damper (integrated with the motion), the residual is
|E(t) + D(t) - E(0)| / (m g ell0); the thesis demands < 2e-4.

Time integration: an adaptive Dormand-Prince 5(4) with dense output, vectorised over a batch of
releases that each keep their own time and step size (so a whole map of releases costs little more
than its slowest member).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import sleeve_family
from ._checks import real

SMALL_REGIME_RATIO = 1.0 / 200.0  # eq. (12.6)
DEFAULT_DAMPING_RATIO = 0.04
DEFAULT_LENGTH_RATIO = 3.0
DEFAULT_INJECTION_RATIO = 0.05
DEFAULT_TAU_MAX = 100.0
ENERGY_TOLERANCE = 2e-4  # eq. (12.16)
#: Smallest load p = m g ell0^2 / B released: the rod's bending period scales as sqrt(p) in tau,
#: so below it one release takes millions of steps, and as p -> 0 the force scale B/m overflows.
MIN_LOAD = 1e-6

# Dormand-Prince 5(4) (Dormand & Prince 1980) with Shampine's dense output, as in scipy's RK45.
# (The right-hand side does not depend on time, so the nodes c_i are not needed.)
_A = [
    [],
    [1 / 5],
    [3 / 40, 9 / 40],
    [44 / 45, -56 / 15, 32 / 9],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
]
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array(
    [
        [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0, 0, 0, 0],
        [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)

# Termination codes.
RUNNING, INJECTED, LENGTH_OUT, FOLD, TIME_OUT = 0, 1, 2, 3, 4
TERMINATION_NAMES = {INJECTED: "injection", LENGTH_OUT: "length_ratio", FOLD: "fold", TIME_OUT: "tau_max"}


def check_release_settings(length_ratio, tau_max, injection_ratio, rtol):
    """Validate the stopping criteria and the tolerance of a release; returns them as floats."""
    lout = real("length_ratio", length_ratio, 1.0, math.inf, low_open=True)
    tmax = real("tau_max", tau_max, 0.0, math.inf, low_open=True)
    lin = real("injection_ratio", injection_ratio, 0.0, 1.0, low_open=True, high_open=True)
    tol = real("rtol", rtol, 0.0, 0.1, low_open=True)
    return lout, tmax, lin, tol


@dataclass
class _Params:
    """Per-release constants of a batch (arrays of length n)."""

    kw: np.ndarray  # B / m [m^3/s^2 or dimensionless 1/p]
    g: np.ndarray  # gravity [m/s^2 or 1]
    ell0: np.ndarray  # initial outer length [m or 1]
    ca: np.ndarray  # cos(alpha)
    sa: np.ndarray  # sin(alpha)
    zeta: np.ndarray  # damping ratio

    def take(self, idx):
        return _Params(*(getattr(self, k)[idx] for k in ("kw", "g", "ell0", "ca", "sa", "zeta")))


def _mechanics(Y, prm, large):
    """Rod force on the mass per unit mass, rod energy per unit mass and ell, in either regime.

    Y: (n, 5) states [x_bar, y_bar, x_bar', y_bar', D]; large: (n,) bool, True = full regime.
    """
    table = sleeve_family.table()
    x, yb = Y[:, 0], Y[:, 1]
    kw = prm.kw
    rho = np.hypot(x, yb)
    phi = np.arctan2(yb, x)
    sg = np.where(phi < 0.0, -1.0, 1.0)
    w, G, L = table(np.abs(phi))
    # Full regime: grad of W = (B/rho) w(phi), polar components -> sleeve frame.
    inv = kw / (rho * rho * rho)
    fr = w * inv
    fp = -sg * G * inv
    fx = fr * x - fp * yb
    fy = fr * yb + fp * x
    W = kw * w / rho
    ell = rho * L
    if not large.all():
        # Small-displacement regime, eqs. (12.7)-(12.9), with x_bar = ell.
        small = ~large
        xs = np.where(small, x, 1.0)
        b = kw * yb / (xs * xs * xs)
        fx = np.where(small, 1.5 * b * yb / xs * 3.0, fx)
        fy = np.where(small, -3.0 * b, fy)
        W = np.where(small, 1.5 * b * yb, W)
        ell = np.where(small, x, ell)
    return fx, fy, W, ell, rho, phi, sg, L


def _switch_value(Y):
    """Event function of eq. (12.6), |y_bar| - ell/200, with ell -> x_bar in both regimes.

    Using one continuous function for both directions (ell and x_bar differ by 0.6 y_bar^2/ell,
    i.e. 1.5e-5 relative on the threshold) keeps the switch free of chattering.
    """
    return np.abs(Y[:, 1]) - SMALL_REGIME_RATIO * Y[:, 0]


def _rhs(Y, prm, large):
    fx, fy, _, ell, *_ = _mechanics(Y, prm, large)
    u, v = Y[:, 2], Y[:, 3]
    # A trial stage can overshoot to ell < 0; its NaN fails the error norm and the step is retried.
    with np.errstate(invalid="ignore"):
        cm = 2.0 * prm.zeta * np.sqrt(3.0 * prm.kw / ell**3)  # c / m, eq. (12.3)
    out = np.empty_like(Y)
    out[:, 0] = u
    out[:, 1] = v
    out[:, 2] = fx - prm.g * prm.ca - cm * u
    out[:, 3] = fy - prm.g * prm.sa - cm * v
    out[:, 4] = cm * (u * u + v * v)
    return out


def _ell_rate(Y, large, ell_parts):
    """d ell / dt: x_bar' in the small regime, d(rho L(phi))/dt in the full one."""
    _, _, _, _, rho, phi, sg, L = ell_parts
    x, yb, u, v = Y[:, 0], Y[:, 1], Y[:, 2], Y[:, 3]
    rho_dot = (x * u + yb * v) / rho
    phi_dot = (x * v - yb * u) / rho**2
    slope = sleeve_family.table().length_slope(np.abs(phi))
    full = rho_dot * L + rho * slope * sg * phi_dot
    return np.where(large, full, u)


def _energy(Y, prm, large):
    """Mechanical energy per unit mass, E/m = |r'|^2/2 + g y + W/m."""
    _, _, W, *_ = _mechanics(Y, prm, large)
    u, v = Y[:, 2], Y[:, 3]
    return 0.5 * (u * u + v * v) + prm.g * (Y[:, 0] * prm.ca + Y[:, 1] * prm.sa) + W


def _events(Y, prm, large):
    """Event functions: (switch, lambda, fold margin) at states Y in regime ``large``."""
    _, _, _, ell, _, phi, *_ = _mechanics(Y, prm, large)
    switch = _switch_value(Y)
    fold = np.where(large, np.abs(phi) - sleeve_family.table().phi_f, -1.0)
    return switch, ell / prm.ell0, fold


def _dense(y_old, Q, h, theta):
    """Dense-output state at fraction theta in [0, 1] of the step (per member); Q: (n, 5, 4)."""
    th = theta[:, None]
    poly = ((Q[:, :, 3] * th + Q[:, :, 2]) * th + Q[:, :, 1]) * th + Q[:, :, 0]
    return y_old + (h * theta)[:, None] * poly


def _locate(fun, y_old, Q, h, lo_sign, iters=28):
    """Bisection on the dense output for a zero of fun(theta) in (0, 1]; fun(0) has sign lo_sign.

    28 halvings locate the event to 4e-9 of the step (~1e-10 in tau).
    """
    lo = np.zeros(len(h))
    hi = np.ones(len(h))
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        same = np.sign(fun(_dense(y_old, Q, h, mid))) == lo_sign
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
    return hi


@dataclass
class _BatchResult:
    termination: np.ndarray
    t_end: np.ndarray
    lam_end: np.ndarray
    energy_residual_max: np.ndarray
    n_steps: np.ndarray
    switch_times: list = field(default_factory=list)
    switch_length_jumps: list = field(default_factory=list)
    switch_rate_jumps: list = field(default_factory=list)
    records: list | None = None  # per member: (t, Y, large) arrays


def integrate_batch(
    prm: _Params,
    *,
    lam_in,
    lam_out,
    t_max,
    rtol=1e-9,
    atol=1e-11,
    max_step=np.inf,
    record=False,
    switching=True,
    progress=None,
    max_iterations=2_000_000,
):
    """Integrate n releases at once (each with its own time step). Units are those of ``prm``.

    ``t_max``, ``max_step`` are in the units of prm (seconds, or tau in dimensionless use);
    ``lam_in`` / ``lam_out`` are outer lengths / ell0; ``switching=False`` never uses the small
    regime (the full regime, exact also near the straight rod, from the first step).
    Members are integrated with their own step sizes; finished members drop out of the batch.
    ``progress`` is an optional tqdm bar updated by the number of finished members.
    """
    n = len(prm.kw)
    T = np.sqrt(prm.ell0 / prm.g)
    scale_atol = atol * np.stack([prm.ell0, prm.ell0, prm.ell0 / T, prm.ell0 / T, prm.g * prm.ell0], axis=1)
    lam_in = np.broadcast_to(np.asarray(lam_in, float), (n,))
    lam_out = np.broadcast_to(np.asarray(lam_out, float), (n,))
    t_max = np.broadcast_to(np.asarray(t_max, float), (n,))
    max_step = np.broadcast_to(np.asarray(max_step, float), (n,))

    Y = np.zeros((n, 5))
    Y[:, 0] = prm.ell0
    large = np.full(n, not switching)
    t = np.zeros(n)
    h = 1e-4 * T
    F = _rhs(Y, prm, large)
    E0 = _energy(Y, prm, large)
    g_prev, _, _ = _events(Y, prm, large)
    term = np.zeros(n, dtype=int)
    res_max = np.zeros(n)
    n_steps = np.zeros(n, dtype=int)
    sw_t = [[] for _ in range(n)]
    sw_l = [[] for _ in range(n)]
    sw_r = [[] for _ in range(n)]
    recs = [[(0.0, Y[i].copy(), bool(large[i]))] for i in range(n)] if record else None
    K = np.empty((7, n, 5))

    for _ in range(max_iterations):
        ia = np.flatnonzero(term == RUNNING)
        if ia.size == 0:
            break
        p = prm.take(ia)
        y0 = Y[ia]
        lg = large[ia]
        hh = np.minimum(np.minimum(h[ia], t_max[ia] - t[ia]), max_step[ia])
        Ka = K[:, : ia.size]
        Ka[0] = F[ia]
        for st in range(1, 6):
            dy = sum(_A[st][j] * Ka[j] for j in range(st))
            Ka[st] = _rhs(y0 + hh[:, None] * dy, p, lg)
        y_new = y0 + hh[:, None] * np.tensordot(_B, Ka[:6], axes=1)
        f_new = _rhs(y_new, p, lg)
        Ka[6] = f_new
        err = hh[:, None] * np.tensordot(_E, Ka, axes=1)
        sc = scale_atol[ia] + rtol * np.maximum(np.abs(y0), np.abs(y_new))
        norm = np.sqrt(np.mean((err / sc) ** 2, axis=1))
        ok = np.isfinite(norm) & (norm <= 1.0)
        with np.errstate(divide="ignore"):
            fac = np.where(norm == 0.0, 10.0, np.clip(0.9 * norm**-0.2, 0.2, 10.0))
        fac = np.where(np.isfinite(norm), fac, 0.2)
        fac = np.where(ok, fac, np.minimum(fac, 1.0))
        h[ia] = hh * fac
        if not np.any(ok):
            if np.any(h[ia] < 1e-14 * T[ia]):
                raise RuntimeError("sleeve release: step size underflow")
            continue
        ka = np.flatnonzero(ok)
        idx = ia[ka]
        pk = p.take(ka)
        yo, yn, hk, lk = y0[ka], y_new[ka], hh[ka], lg[ka]
        fn = f_new[ka]
        Q = np.einsum("knj,kl->njl", Ka[:, ka], _P)  # (m, 5, 4)
        sw_new, lam_new, fold_new = _events(yn, pk, lk)
        gp = g_prev[idx]
        # Enter the small regime on a downward crossing of the band edge; leave it as soon as a step
        # ends outside the band (a state test: a step that starts on the edge, dips in and comes out
        # again must not be missed). A full-regime step that grazes the band is harmless: the full
        # regime is exact there too.
        crossed = switching & np.where(lk, (gp > 0.0) & (sw_new <= 0.0), sw_new > 0.0)
        theta = np.ones(len(ka))
        if np.any(crossed):
            c = np.flatnonzero(crossed)
            pc = pk.take(c)
            lc = lk[c]
            theta[c] = _locate(_switch_value, yo[c], Q[c], hk[c], np.where(lc, 1.0, -1.0))
            ys = _dense(yo[c], Q[c], hk[c], theta[c])
            parts_old = _mechanics(ys, pc, lc)
            parts_new = _mechanics(ys, pc, ~lc)
            ell_o, ell_n = parts_old[3], parts_new[3]
            rate_o, rate_n = _ell_rate(ys, lc, parts_old), _ell_rate(ys, ~lc, parts_new)
            for j, i in enumerate(idx[c]):
                sw_t[i].append(t[i] + theta[c][j] * hk[c][j])
                sw_l[i].append(abs(ell_n[j] - ell_o[j]) / ell_o[j])
                sw_r[i].append(abs(rate_n[j] - rate_o[j]) / max(abs(rate_o[j]), 1e-300))
            yn[c] = ys
            lk[c] = ~lc
            fn[c] = _rhs(ys, pc, lk[c])
            sw_new[c], lam_new[c], fold_new[c] = _events(ys, pc, lk[c])
        t[idx] = t[idx] + theta * hk
        Y[idx] = yn
        F[idx] = fn
        large[idx] = lk
        g_prev[idx] = sw_new
        n_steps[idx] += 1
        # Terminal events: locate the earliest crossing on the dense output and stop there, so that
        # the recorded end state (and its energy) is that of the event itself. A step already cut
        # short by a regime switch simply ends at the switch point.
        ends = np.stack([lam_new <= lam_in[idx], lam_new >= lam_out[idx], fold_new >= 0.0])
        code = np.zeros(len(ka), dtype=int)
        hit = ends.any(axis=0)
        if np.any(hit):
            th = np.where(ends, 1.0, np.inf)
            for k in range(3):
                sel = np.flatnonzero(ends[k] & (theta == 1.0))
                if sel.size:
                    ps_, ls_ = pk.take(sel), lk[sel]
                    bound = (lam_in[idx[sel]], lam_out[idx[sel]], 0.0)[k]

                    def fun(yy, k=k, ps_=ps_, ls_=ls_, bound=bound):
                        return _events(yy, ps_, ls_)[(1, 1, 2)[k]] - bound

                    th[k, sel] = _locate(fun, yo[sel], Q[sel], hk[sel], np.sign(fun(yo[sel])))
            first = np.argmin(th, axis=0)
            e = np.flatnonzero(hit)
            code[e] = np.array([INJECTED, LENGTH_OUT, FOLD])[first[e]]
            cut = e[th[first[e], e] < 1.0]
            if cut.size:
                ys = _dense(yo[cut], Q[cut], hk[cut], th[first[cut], cut])
                t[idx[cut]] += (th[first[cut], cut] - 1.0) * hk[cut]
                Y[idx[cut]] = ys
                yn[cut] = ys
        code = np.where((code == 0) & (t[idx] >= t_max[idx] * (1 - 1e-14)), TIME_OUT, code)
        term[idx] = code
        res = np.abs(_energy(yn, pk, lk) + yn[:, 4] - E0[idx]) / (pk.g * pk.ell0)
        res_max[idx] = np.maximum(res_max[idx], res)
        if record:
            for _, i in enumerate(idx):
                recs[i].append((t[i], Y[i].copy(), bool(large[i])))
        if progress is not None:
            done = int(np.count_nonzero(code))
            if done:
                progress.update(done)
    else:
        raise RuntimeError("sleeve release: iteration limit reached")

    records = None
    if record:
        records = []
        for r in recs:
            tt = np.array([e[0] for e in r])
            yy = np.array([e[1] for e in r])
            ll = np.array([e[2] for e in r])
            records.append((tt, yy, ll))
    lam_end = _events(Y, prm, large)[1]
    return _BatchResult(term, t, lam_end, res_max, n_steps, sw_t, sw_l, sw_r, records)


def observables(Y, prm, large):
    """ell, d ell/dt, rod force on the mass per unit mass (sleeve frame), energy residual terms."""
    parts = _mechanics(Y, prm, large)
    fx, fy, W, ell = parts[:4]
    rate = _ell_rate(Y, large, parts)
    return ell, rate, fx, fy
