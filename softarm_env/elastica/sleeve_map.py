r"""Injection / ejection after a sudden release: outcome maps and the transition load (thesis ch. 13).

Conventions as in :mod:`.sleeve` (alpha from the upward vertical, p = m g ell0^2 / B).

The outcome is not monotone in p at small alpha: at 15 and 20 degrees there are narrow ejection
windows (some only ~0.1 % of p wide) inside the injection range, where the rod first slides in
nearly to the end and then rebounds out. The thesis's p_tr is the *upper* boundary: the load above
which every release ejects. :func:`transition_load` therefore never scans upwards for the first
ejection (it would land in a window); it

1. runs a coarse geometric grid p_eq(alpha) * 1.25^k and takes the highest injecting load p_a that
   is followed by at least three ejecting grid loads;
2. scans [p_a, 1.25 p_a] (plus four steps) with relative step ``scan_step`` (0.25 %, finer than
   the injection gaps found just below p_tr, ~1 %) and takes the highest injecting load p_in and
   the next load p_out;
3. bisects as eqs. (13.4)-(13.5): p^(j) = (p_max,in + p_min,out)/2, stopping when
   |p^(k) - p^(k-1)| / p^(k-1) < rtol (5e-4).

:func:`lowest_ejecting_load` scans the injection range upwards instead, for the first window.
Batches of releases are integrated together (see :func:`.sleeve_release.integrate_batch`) and,
for large batches, split across processes.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from . import sleeve_release as _sr
from ._checks import flag, integer, real, reals
from .sleeve_release import (
    DEFAULT_DAMPING_RATIO,
    DEFAULT_INJECTION_RATIO,
    DEFAULT_LENGTH_RATIO,
    DEFAULT_TAU_MAX,
    MIN_LOAD,
    check_release_settings,
)
from .sleeve_static import sleeve_equilibrium_load

# A batch smaller than this runs in-process: the pool's start-up costs more than it saves.
_PARALLEL_MIN_MEMBERS = 48
_COARSE_FACTOR = 1.25


def _chunk_codes(args):
    ps, alphas, zeta, lam_in, lam_out, tau_max, rtol = args
    one = np.ones_like(ps)
    prm = _sr._Params(1.0 / ps, one, one, np.cos(alphas), np.sin(alphas), zeta * one)
    res = _sr.integrate_batch(prm, lam_in=lam_in, lam_out=lam_out, t_max=tau_max, rtol=rtol, atol=rtol * 1e-2)
    return res.termination, res.energy_residual_max


def release_codes(
    ps,
    alphas,
    damping_ratio,
    *,
    length_ratio=DEFAULT_LENGTH_RATIO,
    tau_max=DEFAULT_TAU_MAX,
    injection_ratio=DEFAULT_INJECTION_RATIO,
    processes=None,
    progress=False,
    desc="releases",
    rtol=1e-8,
):
    """Termination codes and energy residuals of releases at paired (p, alpha) arrays.

    ``rtol`` is the integrator's relative tolerance: 1e-8 gives the same p_tr at 15-60 deg as 1e-9
    (to all digits) in 0.6 times the steps, with energy residuals ~1e-7.
    """
    ps, alphas = (a.ravel() for a in np.broadcast_arrays(np.asarray(ps, float), np.asarray(alphas, float)))
    n = ps.size
    if processes is None:
        processes = os.cpu_count() or 1
    processes = max(1, min(int(processes), n // (_PARALLEL_MIN_MEMBERS // 2) or 1))
    # Sort by load so that a chunk's members take similar times; several chunks per process let
    # the progress bar move and balance the load.
    order = np.argsort(ps, kind="stable")
    n_chunks = 1 if n < _PARALLEL_MIN_MEMBERS or processes == 1 else 3 * processes
    if progress and n_chunks == 1 and n > 1:
        n_chunks = min(n, 4)
    chunks = [c for c in np.array_split(order, n_chunks) if c.size]
    jobs = [(ps[c], alphas[c], float(damping_ratio), injection_ratio, length_ratio, tau_max, rtol) for c in chunks]
    codes = np.empty(n, dtype=int)
    resid = np.empty(n)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n, desc=desc, unit="release")
    if processes > 1 and n >= _PARALLEL_MIN_MEMBERS:
        import multiprocessing as mp

        with mp.get_context("fork" if hasattr(os, "fork") else "spawn").Pool(processes) as pool:
            for c, (code, res) in zip(chunks, pool.imap(_chunk_codes, jobs)):
                codes[c], resid[c] = code, res
                if bar is not None:
                    bar.update(c.size)
    else:
        for c, job in zip(chunks, jobs):
            codes[c], resid[c] = _chunk_codes(job)
            if bar is not None:
                bar.update(c.size)
    if bar is not None:
        bar.close()
    return codes, resid


def _ejects(codes):
    if np.any(codes == _sr.TIME_OUT):
        raise RuntimeError("a release reached tau_max undecided; raise tau_max")
    return (codes == _sr.LENGTH_OUT) | (codes == _sr.FOLD)


@dataclass
class ReleaseMap:
    """Outcome of releases on a grid: ``ejected[i, j]`` for alphas[i], ps[j]."""

    alphas: np.ndarray
    ps: np.ndarray
    damping_ratio: float
    ejected: np.ndarray
    termination: np.ndarray  # codes of sleeve_release (1 injection, 2 length_ratio, 3 fold, 4 tau_max)
    energy_residual_max: np.ndarray


def release_map(
    alphas,
    ps,
    damping_ratio=DEFAULT_DAMPING_RATIO,
    *,
    length_ratio=DEFAULT_LENGTH_RATIO,
    tau_max=DEFAULT_TAU_MAX,
    injection_ratio=DEFAULT_INJECTION_RATIO,
    processes=None,
    progress=True,
    integration_rtol=1e-8,
):
    r"""Injection/ejection outcome of the sudden release over a grid (thesis Fig. 13.3).

    Parameters
    ----------
    alphas : 1-d array [rad], sleeve inclinations from the upward vertical, each in [0, pi].
    ps : 1-d array, loads p = m g ell0^2 / B > 0.
    damping_ratio : zeta >= 0 (default 0.04).
    processes : worker processes (default: all cores; batches under 48 releases run in-process).
    progress : show a tqdm bar.
    integration_rtol : relative tolerance of the time integration.

    Returns
    -------
    :class:`ReleaseMap`; ``ejected`` has shape (len(alphas), len(ps)).
    """
    alphas = np.atleast_1d(reals("alphas", alphas, 0.0, math.pi))
    ps = np.atleast_1d(reals("ps", ps, MIN_LOAD, math.inf))
    zeta = real("damping_ratio", damping_ratio, 0.0, math.inf)
    check_release_settings(length_ratio, tau_max, injection_ratio, integration_rtol)
    processes = _check_processes(processes)
    progress = flag("progress", progress)
    A, P = np.meshgrid(alphas, ps, indexing="ij")
    codes, resid = release_codes(
        P,
        A,
        zeta,
        length_ratio=length_ratio,
        tau_max=tau_max,
        injection_ratio=injection_ratio,
        processes=processes,
        progress=progress,
        desc="release map",
        rtol=integration_rtol,
    )
    codes = codes.reshape(A.shape)
    return ReleaseMap(alphas, ps, zeta, _ejects(codes), codes, resid.reshape(A.shape))


@dataclass
class TransitionResult:
    """Full output of :func:`transition_load`."""

    alpha: float
    damping_ratio: float
    p_tr: float
    p_max_injection: float
    p_min_ejection: float
    n_releases: int
    samples: list = field(default_factory=list)  # (p, ejected) of every release run


def _check_processes(processes):
    return None if processes is None else integer("processes", processes, 1)


def _check_alpha_zeta(alpha, damping_ratio):
    a = real("alpha", alpha, 0.0, 0.5 * math.pi)
    z = real("damping_ratio", damping_ratio, 0.0, math.inf)
    return a, z


def _transition_search(alpha, zeta, rtol, scan_step):
    """The search of :func:`transition_load` as a generator: yields load arrays to release at
    ``alpha``, receives their ejection flags, returns the :class:`TransitionResult`."""
    samples = []

    def run(ps):
        ps = np.atleast_1d(np.asarray(ps, dtype=float))
        ej = yield ps
        samples.extend(zip(ps.tolist(), np.asarray(ej).tolist()))
        return ej

    if alpha == 0.0 or alpha == 0.5 * math.pi:
        edge = math.inf if alpha == 0.0 else 0.0
        return TransitionResult(alpha, zeta, edge, edge, edge, 0, samples)

    base = max(sleeve_equilibrium_load(alpha), 0.05)
    ks = np.arange(-6, 15)
    while True:
        coarse = base * _COARSE_FACTOR ** ks.astype(float)
        ej = yield from run(coarse)
        inj = np.flatnonzero(~ej)
        if inj.size == 0:
            if coarse[0] < 1e-4:
                raise RuntimeError(f"no injecting load found down to p = {coarse[0]:.2e} at alpha = {alpha}")
            ks = ks - len(ks)
            continue
        top = inj[-1]
        if top <= len(ks) - 4:
            break
        ks = ks + len(ks) // 2
    p_a = coarse[top]
    # up to a few fine steps past the next coarse load, which ejects (as do the two after it)
    n_fine = int(math.ceil(math.log(_COARSE_FACTOR) / math.log1p(scan_step))) + 4
    fine = p_a * (1.0 + scan_step) ** np.arange(n_fine + 1)
    ej = yield from run(fine)
    j = np.flatnonzero(~ej)[-1]
    if j == len(fine) - 1:
        raise RuntimeError("fine scan ended on an injection; the coarse bracket is inconsistent")
    p_in, p_out = fine[j], fine[j + 1]
    est = 0.5 * (p_in + p_out)  # eq. (13.4)
    while True:
        if (yield from run([est]))[0]:
            p_out = est
        else:
            p_in = est
        new = 0.5 * (p_in + p_out)
        done = abs(new - est) / est < rtol  # eq. (13.5)
        est = new
        if done:
            return TransitionResult(alpha, zeta, est, p_in, p_out, len(samples), samples)


def _drive(searches, alphas, zeta, kw):
    """Run several searches in lockstep, releasing all their pending loads as one batch."""
    results = [None] * len(searches)
    pending = {}
    for i, g in enumerate(searches):
        try:
            pending[i] = next(g)
        except StopIteration as stop:
            results[i] = stop.value
    while pending:
        keys = list(pending)
        ps = np.concatenate([pending[i] for i in keys])
        al = np.concatenate([np.full(pending[i].size, alphas[i]) for i in keys])
        ej = _ejects(release_codes(ps, al, zeta, **kw)[0])
        bounds = np.cumsum([0] + [pending[i].size for i in keys])
        for n, i in enumerate(keys):
            try:
                pending[i] = searches[i].send(ej[bounds[n] : bounds[n + 1]])
            except StopIteration as stop:
                results[i] = stop.value
                del pending[i]
    return results


def transition_loads(
    alphas,
    damping_ratio=DEFAULT_DAMPING_RATIO,
    *,
    rtol=5e-4,
    scan_step=0.0025,
    length_ratio=DEFAULT_LENGTH_RATIO,
    tau_max=DEFAULT_TAU_MAX,
    injection_ratio=DEFAULT_INJECTION_RATIO,
    processes=None,
    integration_rtol=1e-8,
):
    """:func:`transition_load` at several inclinations at once (their releases share batches).

    Returns a list of :class:`TransitionResult`, one per alpha.
    """
    alphas = reals("alphas", alphas, 0.0, 0.5 * math.pi).ravel().tolist()
    checked = [_check_alpha_zeta(a, damping_ratio) for a in alphas]
    zeta = checked[0][1] if checked else real("damping_ratio", damping_ratio, 0.0, math.inf)
    rtol = real("rtol", rtol, 0.0, 0.1, low_open=True)
    scan_step = real("scan_step", scan_step, 0.0, 0.1, low_open=True)
    check_release_settings(length_ratio, tau_max, injection_ratio, integration_rtol)
    processes = _check_processes(processes)
    kw = dict(
        length_ratio=length_ratio,
        tau_max=tau_max,
        injection_ratio=injection_ratio,
        processes=processes,
        rtol=integration_rtol,
    )
    searches = [_transition_search(a, zeta, rtol, scan_step) for a, _ in checked]
    return _drive(searches, [a for a, _ in checked], zeta, kw)


def transition_load(
    alpha,
    damping_ratio=DEFAULT_DAMPING_RATIO,
    *,
    rtol=5e-4,
    scan_step=0.0025,
    length_ratio=DEFAULT_LENGTH_RATIO,
    tau_max=DEFAULT_TAU_MAX,
    injection_ratio=DEFAULT_INJECTION_RATIO,
    processes=None,
    full_output=False,
    integration_rtol=1e-8,
):
    r"""Transition load p_tr(alpha): above it every sudden release ejects (thesis ch. 13, eq. 13.3).

    Algorithm in the module docstring (coarse grid, fine downward-safe scan, bisection of eqs.
    13.4-13.5 to ``rtol``). With the default zeta = 0.04 it gives p_tr = 9.865 (15 deg),
    3.739 (30 deg), 1.840 (45 deg), 0.9458 (60 deg); the thesis prints 9.87, 3.74, 1.84, 0.946.
    At alpha = 0 the rod stays straight and slides in for every load: p_tr = inf. At alpha = pi/2
    gravity has no axial component and the outward configurational force ejects every loaded rod
    (lambda never drops below 1; slowly for small p): p_tr = 0.

    Parameters
    ----------
    alpha : float [rad] in [0, pi/2].
    damping_ratio : zeta >= 0.
    rtol : relative tolerance of eq. (13.5).
    scan_step : relative step of the fine scan.
    full_output : return a :class:`TransitionResult` instead of the float.
    integration_rtol : relative tolerance of the time integration of each release.
    """
    alpha, zeta = _check_alpha_zeta(alpha, damping_ratio)
    (res,) = transition_loads(
        [alpha],
        zeta,
        rtol=rtol,
        scan_step=scan_step,
        length_ratio=length_ratio,
        tau_max=tau_max,
        injection_ratio=injection_ratio,
        processes=processes,
        integration_rtol=integration_rtol,
    )
    return res if full_output else res.p_tr


def lowest_ejecting_load(
    alpha,
    damping_ratio=DEFAULT_DAMPING_RATIO,
    *,
    p_min=None,
    p_max=None,
    rtol=5e-4,
    scan_step=0.0025,
    length_ratio=DEFAULT_LENGTH_RATIO,
    tau_max=DEFAULT_TAU_MAX,
    injection_ratio=DEFAULT_INJECTION_RATIO,
    processes=None,
    progress=False,
    integration_rtol=1e-8,
):
    r"""Lowest load that ejects, found by an upward scan of [p_min, p_max] and bisection of its edge.

    Below p_tr this is the lower edge of the first ejection window (at 15 and 20 degrees it lies well
    below p_tr); where there is no window it equals p_tr up to the scan and bisection tolerances.
    Defaults: p_min = p_eq(alpha)/2, p_max = transition_load(alpha, damping_ratio).
    The scan resolves windows wider than ``scan_step`` (relative); narrower ones may be missed.
    Returns ``inf`` at alpha = 0 (never ejects) and 0 at alpha = pi/2 (always ejects).
    """
    alpha, zeta = _check_alpha_zeta(alpha, damping_ratio)
    rtol = real("rtol", rtol, 0.0, 0.1, low_open=True)
    scan_step = real("scan_step", scan_step, 0.0, 0.1, low_open=True)
    check_release_settings(length_ratio, tau_max, injection_ratio, integration_rtol)
    processes = _check_processes(processes)
    progress = flag("progress", progress)
    if alpha == 0.0:
        return math.inf
    if alpha == 0.5 * math.pi:
        return 0.0
    kw = dict(length_ratio=length_ratio, tau_max=tau_max, injection_ratio=injection_ratio, processes=processes)
    if p_max is None:
        p_max = transition_load(
            alpha, zeta, rtol=rtol, scan_step=scan_step, integration_rtol=integration_rtol, **kw
        ) * (1.0 + scan_step)
    kw["rtol"] = integration_rtol
    if p_min is None:
        p_min = max(0.5 * sleeve_equilibrium_load(alpha), 0.01)
    p_min = real("p_min", p_min, MIN_LOAD, math.inf)
    p_max = real("p_max", p_max, p_min, math.inf, low_open=True)
    n = int(math.ceil(math.log(p_max / p_min) / math.log1p(scan_step)))
    ps = p_min * (1.0 + scan_step) ** np.arange(n + 1)
    ej = _ejects(release_codes(ps, alpha, zeta, progress=progress, desc="ejection scan", **kw)[0])
    first = np.flatnonzero(ej)
    if first.size == 0:
        raise RuntimeError("no ejection up to p_max")
    i = first[0]
    if i == 0:
        return float(ps[0])
    p_in, p_out = ps[i - 1], ps[i]
    est = 0.5 * (p_in + p_out)
    while True:
        if _ejects(release_codes([est], alpha, zeta, **kw)[0])[0]:
            p_out = est
        else:
            p_in = est
        new = 0.5 * (p_in + p_out)
        done = abs(new - est) / est < rtol
        est = new
        if done:
            return est
