"""Independent oracles for the rotating-clamp elastica: direct shooting and a discretised second variation.

Neither oracle uses the elliptic-function solution to find its answer:
* shooting integrates theta'' = omega^2 sin(theta + alpha) from the clamp (theta(0) = 0) on the unknown
  theta'(0), with Newton on theta'(1) = 0 (sensitivity equations give the derivative), and follows
  the stable branch by continuation in alpha from the straight hanging rod at alpha = 0;
* stability is the sign of the smallest eigenvalue of a finite-difference discretisation of
  delta^2 V = 1/2 int (eta'^2 + omega^2 cos(psi) eta^2) ds, eta(0) = 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, linalg

from softarm_env.elastica import clamp as ec
from softarm_env.elastica._elliptic import TWO_PI


def _rhs(w2, alpha):
    """theta, theta', x, y, d/dk (theta, theta'), d/dalpha (theta, theta') for N rods at once."""

    def f(z):
        th, dth, x, y, e, de, z1, dz1 = z
        psi = th + alpha
        c = w2 * np.cos(psi)
        return np.array([dth, w2 * np.sin(psi), np.sin(psi), -np.cos(psi), de, c * e, dz1, c * (z1 + 1.0)])

    return f


def _initial(k):
    n = k.size
    zero = np.zeros(n)
    return np.array([zero, k, zero, zero, zero, np.ones(n), zero, zero])


def _shoot_rk4(w2, alpha, k, n_steps=500):
    """Fixed-step RK4 from the clamp: cheap, ~1e-7 accurate, used to follow the branch."""
    f = _rhs(w2, alpha)
    z = _initial(k)
    h = 1.0 / n_steps
    for _ in range(n_steps):
        k1 = f(z)
        k2 = f(z + 0.5 * h * k1)
        k3 = f(z + 0.5 * h * k2)
        k4 = f(z + h * k3)
        z = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return z


def _shoot_accurate(w2, alpha, k):
    """Adaptive DOP853 (rtol 1e-12) from the clamp, for the final Newton polish."""
    f = _rhs(w2, alpha)
    n = alpha.size
    sol = integrate.solve_ivp(
        lambda _s, y: f(y.reshape(8, n)).ravel(),
        (0.0, 1.0),
        _initial(k).ravel(),
        method="DOP853",
        rtol=1e-12,
        atol=1e-13,
    )
    return sol.y[:, -1].reshape(8, n)


def shooting_tips(load_ratio, alpha, n_steps=40):
    """Tip (x, y)/l on the stable branch: continuation in alpha from the hanging rod, Newton shooting.

    Predictor: dk/dalpha = -(d g/d alpha)/(d g/d k) with g = theta'(1), both from sensitivity
    equations; corrector: Newton on g(k) = 0. Finally Newton with the accurate integrator.
    """
    load_ratio = np.asarray(load_ratio, float)
    alpha = np.asarray(alpha, float)
    w2 = (0.5 * math.pi) ** 2 * load_ratio
    k = np.zeros_like(alpha)
    ts = np.linspace(0.0, 1.0, n_steps + 1)
    z = _shoot_rk4(w2, 0.0 * alpha, k)
    for t0, t1 in zip(ts[:-1], ts[1:]):
        k = k - z[7] / z[5] * (t1 - t0) * alpha  # Euler predictor along the branch
        for _ in range(20):
            z = _shoot_rk4(w2, t1 * alpha, k)
            step = z[1] / z[5]
            k = k - step
            if np.max(np.abs(step)) < 1e-10:
                break
        z = _shoot_rk4(w2, t1 * alpha, k)
    for _ in range(4):
        z = _shoot_accurate(w2, alpha, k)
        step = z[1] / z[5]
        k = k - step
        if np.max(np.abs(step)) < 1e-13:
            break
    z = _shoot_accurate(w2, alpha, k)
    return z[2], z[3]


def _oracle_points(n, seed):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.05, 16.0, n)
    frac = rng.uniform(0.0, 0.995, n)
    top = np.array([ec.snap_angle(v) if v > 1.0 else TWO_PI for v in r])
    return r, frac * top


def _check_against_oracle(n, seed):
    r, alpha = _oracle_points(n, seed)
    xs, ys = shooting_tips(r, alpha)
    tips = np.array([ec.stable_equilibrium(v, a).tip for v, a in zip(r, alpha)])
    err = np.hypot(tips[:, 0] - xs, tips[:, 1] - ys)
    assert err.max() < 1e-8, (err.max(), r[np.argmax(err)], alpha[np.argmax(err)])


def test_closed_form_matches_shooting_default():
    """50 random (P/Pcr, alpha) on the stable branch: closed form vs shooting, 1e-8 l."""
    _check_against_oracle(50, seed=11)


@pytest.mark.slow
def test_closed_form_matches_shooting_many():
    """300 random points (slow): closed form vs shooting, 1e-8 l."""
    for seed in (1, 2, 3):
        _check_against_oracle(100, seed)


def smallest_second_variation_eigenvalue(load_ratio, tip_angle, n=3000):
    """Smallest eigenvalue of the FD matrix of delta^2 V l/B on eta(0) = 0 (trapezoid, free end)."""
    w = ec.omega_of(load_ratio)
    h = 1.0 / n
    s = np.linspace(0.0, 1.0, n + 1)[1:]
    from softarm_env.elastica import _elliptic

    _, _, psi = _elliptic.shape(w, tip_angle, s)
    weight = np.full(n, h)
    weight[-1] = 0.5 * h
    diag = np.full(n, 2.0 / h)
    diag[-1] = 1.0 / h
    diag = diag + w * w * np.cos(psi) * weight
    off = np.full(n - 1, -1.0 / h)
    # Scale by the (diagonal, positive) mass so that the eigenvalue approximates the SL one.
    scale = 1.0 / np.sqrt(weight)
    d = diag * scale * scale
    e = off * scale[:-1] * scale[1:]
    return float(linalg.eigh_tridiagonal(d, e, select="i", select_range=(0, 0), eigvals_only=True)[0])


@pytest.mark.parametrize(
    "load_ratio, alpha",
    [
        (0.5, 1.0),
        (3.0, 0.6 * math.pi),
        (3.0, 1.2 * math.pi),
        (5.0, math.pi),
        (9.161, 1.0 * math.pi),
        (12.0, 1.5 * math.pi),
    ],
)
def test_stability_matches_discretised_second_variation(load_ratio, alpha):
    eqs = ec.equilibria(load_ratio, alpha)
    assert eqs
    for eq in eqs:
        mu = smallest_second_variation_eigenvalue(load_ratio, eq.tip_angle)
        assert abs(mu) > 1e-2, "too close to neutral for a sign test"
        assert (mu > 0) == eq.stable, (eq.tip_angle, mu, eq.instability_index)
