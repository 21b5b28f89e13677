r"""Analytical sliding sleeve (thesis Part II, ch. 10-13): public API.

* :func:`configurational_force` — M^2/(2B), outward (eq. 10.28).
* :func:`sleeve_equilibrium_load` — p_eq(alpha), quasi-static equilibrium (eq. 13.1, re-derived).
* :func:`simulate_release` — sudden release of the straight rod at rest, massless-rod model of
  ch. 11-12 (see :mod:`.sleeve_release` for the model and the integrator).
* :func:`simulate_release_physical` — the same in SI units (used to prove the scaling).
* :func:`transition_load` (and :func:`transition_loads` for several angles in shared batches),
  :func:`lowest_ejecting_load`, :func:`release_map` — ch. 13
  (see :mod:`.sleeve_map`).

Conventions: sleeve inclination alpha [rad] from the *upward* vertical (alpha = 0: the rod points
up); p = m g ell0^2 / B; tau = t / sqrt(ell0 / g); lambda = ell / ell0; (xi, eta) = tip / ell0 in the
global frame (x right, y up, origin at the sleeve exit).

Default damping ratio. The thesis does not print the zeta behind its transition loads. It was
identified independently: zeta = 0.04 reproduces p_tr = 9.87 (15 deg), 3.74 (30 deg), 1.84 (45 deg)
and 0.946 (60 deg) within the thesis's bisection tolerance; it is :data:`DEFAULT_DAMPING_RATIO`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import sleeve_release as _sr
from ._checks import flag, real
from .sleeve_release import (
    DEFAULT_DAMPING_RATIO,
    DEFAULT_INJECTION_RATIO,
    DEFAULT_LENGTH_RATIO,
    DEFAULT_TAU_MAX,
    ENERGY_TOLERANCE,
    MIN_LOAD,
    check_release_settings,
)
from .sleeve_static import configurational_force, sleeve_equilibrium_load

OUTCOMES = {_sr.INJECTED: "injection", _sr.LENGTH_OUT: "ejection", _sr.FOLD: "ejection", _sr.TIME_OUT: "undecided"}


@dataclass
class ReleaseResult:
    """One sudden release (all quantities dimensionless, see the module docstring).

    Arrays are sampled at the integrator's accepted steps (spacing <= ``max_step``).

    Attributes
    ----------
    tau, lam, lam_dot : time, outer length ell/ell0 and d lambda/d tau.
    xi, eta : tip (mass) position / ell0, global frame.
    x_bar, y_bar : the same in the sleeve frame (x_bar along the outward sleeve axis).
    R : resultant / (m g).   beta : clockwise angle [rad] of the rod's force on the mass from +x_bar.
    full_regime : False where the small-displacement regime (eqs. 12.6-12.9) was used.
    energy_residual : |E(tau) + D(tau) - E(0)| / (m g ell0), eq. (12.16); ``energy_residual_max``.
    switch_tau : times of the regime switches; ``switch_length_jumps`` = |Delta ell| / ell and
        ``switch_rate_jumps`` = |Delta ell'| / |ell'| there (eq. 12.15); ``switch_rate_jumps_speed``
        = |Delta ell'| / |r'| (the same jump relative to the mass speed, meaningful where ell' ~ 0).
    outcome : "injection" or "ejection" ("undecided" only if tau_max came first).
    terminated_by : "injection" (lambda reached injection_ratio), "length_ratio" (the whole rod
        out), "fold" (tip reached the end of the admissible family: thrown out) or "tau_max".
    """

    p: float
    alpha: float
    damping_ratio: float
    tau: np.ndarray
    lam: np.ndarray
    lam_dot: np.ndarray
    xi: np.ndarray
    eta: np.ndarray
    x_bar: np.ndarray
    y_bar: np.ndarray
    R: np.ndarray
    beta: np.ndarray
    full_regime: np.ndarray
    energy_residual: np.ndarray
    energy_residual_max: float
    switch_tau: np.ndarray
    switch_length_jumps: np.ndarray
    switch_rate_jumps: np.ndarray
    switch_rate_jumps_speed: np.ndarray
    outcome: str
    terminated_by: str
    n_steps: int


def _check_release_args(p, alpha, damping_ratio, length_ratio, tau_max, injection_ratio, rtol):
    p = real("p", p, MIN_LOAD, math.inf)
    alpha = real("alpha", alpha, 0.0, np.pi)
    zeta = real("damping_ratio", damping_ratio, 0.0, math.inf)
    return (p, alpha, zeta, *check_release_settings(length_ratio, tau_max, injection_ratio, rtol))


def _run_one(prm, *, lam_in, lam_out, t_max, max_step, rtol, switching, T, ell0, g):
    """Integrate one release with units (prm) and return the dimensionless ReleaseResult pieces."""
    res = _sr.integrate_batch(
        prm,
        lam_in=lam_in,
        lam_out=lam_out,
        t_max=t_max,
        max_step=max_step,
        rtol=rtol,
        atol=rtol * 1e-2,
        record=True,
        switching=switching,
    )
    t, Y, large = res.records[0]
    ell, rate, fx, fy = _sr.observables(Y, prm.take(np.zeros(len(t), dtype=int)), large)
    pr = prm.take(np.zeros(len(t), dtype=int))
    E = _sr._energy(Y, pr, large)
    resid = np.abs(E + Y[:, 4] - E[0]) / (g * ell0)
    ca, sa = float(prm.ca[0]), float(prm.sa[0])
    xb, yb = Y[:, 0] / ell0, Y[:, 1] / ell0
    speed = np.hypot(Y[:, 2], Y[:, 3])
    sw_t = np.asarray(res.switch_times[0]) / T
    # |Delta ell'| / |r'| at the switches, from the stored relative jumps and the recorded speed.
    rate_rel = np.asarray(res.switch_rate_jumps[0])
    if sw_t.size:
        k = np.clip(np.searchsorted(t / T, sw_t), 0, len(t) - 1)
        rate_speed = rate_rel * np.abs(rate[k]) / np.maximum(speed[k], 1e-300)
    else:
        rate_speed = np.zeros(0)
    code = int(res.termination[0])
    return dict(
        tau=t / T,
        lam=ell / ell0,
        lam_dot=rate * T / ell0,
        xi=xb * sa - yb * ca,
        eta=xb * ca + yb * sa,
        x_bar=xb,
        y_bar=yb,
        R=np.hypot(fx, fy) / g,
        beta=np.arctan2(-fy, fx),
        full_regime=large.copy(),
        energy_residual=resid,
        energy_residual_max=float(resid.max()),
        switch_tau=sw_t,
        switch_length_jumps=np.asarray(res.switch_length_jumps[0]),
        switch_rate_jumps=rate_rel,
        switch_rate_jumps_speed=rate_speed,
        outcome=OUTCOMES[code],
        terminated_by=_sr.TERMINATION_NAMES[code],
        n_steps=int(res.n_steps[0]),
    )


def simulate_release(
    p,
    alpha,
    damping_ratio=DEFAULT_DAMPING_RATIO,
    length_ratio=DEFAULT_LENGTH_RATIO,
    tau_max=DEFAULT_TAU_MAX,
    *,
    injection_ratio=DEFAULT_INJECTION_RATIO,
    max_step=0.01,
    rtol=1e-9,
    small_displacement_regime=True,
):
    r"""Sudden release of the straight rod at rest from a frictionless sleeve (thesis ch. 11-12).

    Massless rod, closed-form spatial integration, DAE (12.1) reduced exactly to an ODE for the mass,
    small-displacement regime (12.6-12.9) switched in and out, damper c = 2 zeta sqrt(3 m B / ell^3)
    (12.3); details and the outcome criteria in :mod:`.sleeve_release`. Initial state (12.14):
    xi = sin(alpha), eta = cos(alpha) (lambda = 1), at rest.

    Parameters
    ----------
    p : float >= 1e-6 (MIN_LOAD), m g ell0^2 / B.
    alpha : float [rad] in [0, pi], sleeve inclination from the upward vertical (for alpha > pi/2
        gravity pulls the rod out and it is always ejected).
    damping_ratio : float >= 0, zeta (default 0.04, identified from the thesis's p_tr values).
    length_ratio : float > 1, l / ell0: the release counts as an ejection when lambda reaches it.
    tau_max : float > 0, dimensionless time limit.
    injection_ratio : float in (0, 1): the release counts as an injection when lambda reaches it
        (outcome maps are unchanged between 0.01 and 0.1; 0.2 misses rebounds at 15 deg).
    max_step : float, largest time step in tau (controls the sampling of the returned arrays).
    rtol : float in (0, 0.1], relative tolerance of the Dormand-Prince integrator (absolute:
        rtol/100 in ell0 units).
    small_displacement_regime : use eqs. (12.6)-(12.9) while |y_bar| < ell/200 (as the thesis does).

    Returns
    -------
    :class:`ReleaseResult`.
    """
    p, alpha, zeta, lout, tmax, lin, rtol = _check_release_args(
        p, alpha, damping_ratio, length_ratio, tau_max, injection_ratio, rtol
    )
    max_step = real("max_step", max_step, 0.0, math.inf, low_open=True)
    small_displacement_regime = flag("small_displacement_regime", small_displacement_regime)
    one = np.ones(1)
    prm = _sr._Params(one / p, one, one, np.cos(alpha) * one, np.sin(alpha) * one, zeta * one)
    out = _run_one(
        prm,
        lam_in=lin,
        lam_out=lout,
        t_max=tmax,
        max_step=max_step,
        rtol=rtol,
        switching=small_displacement_regime,
        T=1.0,
        ell0=1.0,
        g=1.0,
    )
    return ReleaseResult(p=p, alpha=alpha, damping_ratio=zeta, **out)


def simulate_release_physical(
    mass,
    gravity,
    bending_stiffness,
    initial_length,
    alpha,
    damping_ratio=DEFAULT_DAMPING_RATIO,
    total_length=None,
    t_max=None,
    *,
    injection_ratio=DEFAULT_INJECTION_RATIO,
    max_step=None,
    rtol=1e-9,
):
    r"""The release of :func:`simulate_release`, integrated in SI units, returned dimensionless.

    The equations of motion are integrated with m [kg], g [m/s^2], B [N m^2], ell0 [m] themselves
    (the rod force is B/ell0-scaled, the damper c = 2 zeta sqrt(3 m B / ell^3) [kg/s]); the result is
    then expressed in tau, lambda, xi, eta, R/(m g), so that runs with equal p = m g ell0^2 / B can be
    compared (the scaling law). ``total_length`` defaults to DEFAULT_LENGTH_RATIO * ell0, ``t_max``
    [s] to DEFAULT_TAU_MAX * sqrt(ell0 / g), ``max_step`` [s] to 0.01 sqrt(ell0 / g).
    """
    m = real("mass", mass, 0.0, math.inf, low_open=True)
    g = real("gravity", gravity, 0.0, math.inf, low_open=True)
    B = real("bending_stiffness", bending_stiffness, 0.0, math.inf, low_open=True)
    ell0 = real("initial_length", initial_length, 0.0, math.inf, low_open=True)
    T = np.sqrt(ell0 / g)
    l_tot = (
        DEFAULT_LENGTH_RATIO * ell0
        if total_length is None
        else real("total_length", total_length, ell0, math.inf, low_open=True)
    )
    t_max = DEFAULT_TAU_MAX * T if t_max is None else real("t_max", t_max, 0.0, math.inf, low_open=True)
    max_step = 0.01 * T if max_step is None else real("max_step", max_step, 0.0, math.inf, low_open=True)
    p = m * g * ell0**2 / B
    p, alpha, zeta, lout, tmax, lin, rtol = _check_release_args(
        p, alpha, damping_ratio, l_tot / ell0, t_max / T, injection_ratio, rtol
    )
    one = np.ones(1)
    prm = _sr._Params(B / m * one, g * one, ell0 * one, np.cos(alpha) * one, np.sin(alpha) * one, zeta * one)
    out = _run_one(
        prm,
        lam_in=lin,
        lam_out=lout,
        t_max=float(t_max),
        max_step=float(max_step),
        rtol=rtol,
        switching=True,
        T=T,
        ell0=ell0,
        g=g,
    )
    return ReleaseResult(p=p, alpha=alpha, damping_ratio=zeta, **out)


from .sleeve_map import lowest_ejecting_load, release_map, transition_load, transition_loads  # noqa: E402

__all__ = [
    "DEFAULT_DAMPING_RATIO",
    "ENERGY_TOLERANCE",
    "ReleaseResult",
    "configurational_force",
    "lowest_ejecting_load",
    "release_map",
    "simulate_release",
    "simulate_release_physical",
    "sleeve_equilibrium_load",
    "transition_load",
    "transition_loads",
]
