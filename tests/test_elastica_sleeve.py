"""Sliding sleeve (thesis ch. 10-13): configurational force, p_eq, the admissible-shape family.

Oracles: a shooting solution of the rod equations written here from scratch (positions, tangent
angle and bending moment integrated from the sleeve exit with the tip force as unknown), the
closed form of ``_elliptic`` and the asymptotics of eq. (13.2). The release dynamics are tested in
``test_elastica_sleeve_release.py``, the transition loads in ``test_elastica_sleeve_transition.py``.
"""

import math

import numpy as np
import pytest
from scipy import integrate, optimize, special

from softarm_env.elastica import _elliptic, configurational_force, sleeve_equilibrium_load
from softarm_env.elastica import sleeve_family as sf

K_HALF = special.ellipk(0.5)


def shoot(kappa0, ell, Nx, Ny, B=1.0):
    """Rod leaving the exit along +x_bar with curvature kappa0, tip force (Nx, Ny) of the mass on it.

    Kirchhoff: r' = t, theta' = M/B, M' = -(t x N)_z (N constant: massless rod). Returns the tip
    position, the tip moment and the exit moment.
    """

    def rhs(s, z):
        _, _, th, m = z
        tx, ty = math.cos(th), math.sin(th)
        return [tx, ty, m / B, -(tx * Ny - ty * Nx)]

    sol = integrate.solve_ivp(rhs, (0.0, ell), [0.0, 0.0, 0.0, B * kappa0], rtol=1e-12, atol=1e-13)
    x, y, _, m = sol.y[:, -1]
    return x, y, m, B * kappa0


def solve(eqs, guesses):
    for guess in guesses:
        sol, _, ier, _ = optimize.fsolve(eqs, guess, full_output=True, xtol=1e-13)
        if ier == 1 and np.max(np.abs(eqs(sol))) < 1e-10:
            return sol
    raise AssertionError("shooting did not converge")


# --------------------------------------------------------------------------- configurational force


def test_configurational_force_value_and_direction():
    # M^2/(2B) (eq. 10.28): the same outward force for either sign of the moment.
    assert configurational_force(3.0, 2.0) == pytest.approx(2.25, rel=1e-15)
    assert configurational_force(-3.0, 2.0) == pytest.approx(2.25, rel=1e-15)
    np.testing.assert_allclose(configurational_force(np.array([0.0, 1.0, -2.0]), 0.5), [0.0, 1.0, 4.0])


@pytest.mark.parametrize("moment, stiffness", [(1.0, 0.0), (1.0, -1.0), (np.nan, 1.0), (1.0, np.nan), (1.0, np.inf)])
def test_configurational_force_rejects_bad_input(moment, stiffness):
    with pytest.raises(ValueError):
        configurational_force(moment, stiffness)


# --------------------------------------------------------------------------- admissible family


def test_family_is_orthogonality_of_tip_and_resultant():
    """Shooting oracle: impose the sleeve balance N.x_bar = -M0^2/(2B) (not the orthogonality);
    the converged rod has its end orthogonal to N and matches the closed-form family."""
    for omega in (0.7, 1.6, 2.6):
        st = sf.family_state(np.array([omega]))
        nx, ny = st["nx"][0], st["ny"][0]
        F = omega**2  # ell = B = 1

        def eqs(z, F=F):
            k0, ang = z  # unknown exit curvature and force direction (angle of N in the sleeve frame)
            x, y, m, M0 = shoot(k0, 1.0, F * math.cos(ang), F * math.sin(ang))
            return [m, F * math.cos(ang) + M0**2 / 2.0]

        ang0 = math.atan2(ny, nx)
        k0, ang = solve(eqs, [(s * math.sqrt(max(-2 * F * nx, 1e-6)), ang0 + 0.03) for s in (1, -1)])
        x, y, _, _ = shoot(k0, 1.0, F * math.cos(ang), F * math.sin(ang))
        assert x == pytest.approx(st["x"][0], abs=1e-9)
        assert y == pytest.approx(st["y"][0], abs=1e-9)
        # tip tangent angle from the force direction is pi/2 exactly
        sol = integrate.solve_ivp(
            lambda s, z, F=F, ang=ang: [
                z[1] / 1.0,
                -(math.cos(z[0]) * F * math.sin(ang) - math.sin(z[0]) * F * math.cos(ang)),
            ],
            (0, 1),
            [0.0, k0],
            rtol=1e-12,
            atol=1e-13,
        )
        theta_l = sol.y[0, -1]
        assert math.cos(theta_l - ang) == pytest.approx(0.0, abs=1e-9)


def test_family_fold_and_monotonicity():
    omega_f, phi_f = sf.fold()
    assert omega_f == pytest.approx(3.14547, abs=2e-5)
    assert phi_f / math.pi == pytest.approx(0.553158, abs=2e-6)
    om = np.linspace(1e-3, omega_f, 4001)
    assert np.all(np.diff(sf.family_state(om)["phi"]) > 0)  # phi(omega) invertible on the branch
    assert np.all(np.diff(sf.family_state(np.linspace(omega_f, omega_f + 1.0, 200))["phi"]) < 0)


def test_family_energy_is_homogeneous_of_degree_minus_one():
    # Euler's relation r . grad W = -W for W = (B/rho) w(phi): w = -rho^2 omega^2 N_hat . e_rho.
    om = np.linspace(0.05, sf.fold()[0], 300)
    st = sf.family_state(om)
    radial = st["nx"] * np.cos(st["phi"]) + st["ny"] * np.sin(st["phi"])
    np.testing.assert_allclose(st["w"], -(om**2) * st["rho"] ** 2 * radial, atol=1e-13)


def test_table_matches_closed_form():
    T = sf.table()
    rng = np.random.default_rng(1)
    phi = np.concatenate([rng.uniform(0.0, T.phi_f - 1e-6, 400), np.geomspace(1e-7, 1e-2, 20)])
    st = sf.shape_at_angle(phi)
    w, G, L = T(phi)
    np.testing.assert_allclose(w, st["w"], atol=1e-11)
    np.testing.assert_allclose(G, st["G"], atol=1e-9)
    np.testing.assert_allclose(L, 1.0 / st["rho"], atol=1e-9)
    # small-deflection limit: cantilever, W = 3 B y^2 / (2 ell^3), i.e. w = 3/2 phi^2 + O(phi^4)
    dev = [T(np.array([f]))[0][0] / f**2 - 1.5 for f in (2e-2, 1e-2)]
    assert dev[0] / dev[1] == pytest.approx(4.0, rel=0.01)
    assert abs(dev[1]) < 1e-3


@pytest.mark.parametrize("rho, phi", [(1.0, 0.3), (0.8, -1.0), (1.3, 1.6)])
def test_inverse_problem_against_shooting(rho, phi):
    """Tip position -> (ell, N) from the table agrees with a 4-unknown shooting solution."""
    T = sf.table()
    X, Y = rho * math.cos(phi), rho * math.sin(phi)
    w, G, L = (v[0] for v in T(np.array([abs(phi)])))
    Nr, Np = -w / rho**2, math.copysign(G, phi) / rho**2
    Nx, Ny = Nr * math.cos(phi) - Np * math.sin(phi), Nr * math.sin(phi) + Np * math.cos(phi)
    ell = rho * L

    def eqs(z):
        k0, l_, nx, ny = z
        x, y, m, M0 = shoot(k0, l_, nx, ny)
        return [x - X, y - Y, m, nx + M0**2 / 2.0]

    k_guess = math.sqrt(-2.0 * Nx)
    sol = solve(eqs, [(s * k_guess * 1.05, ell * 1.03, Nx * 0.95, Ny * 1.05) for s in (1, -1)])
    np.testing.assert_allclose(sol[1:], [ell, Nx, Ny], atol=1e-9)


def test_shape_at_angle_rejects_beyond_fold():
    with pytest.raises(ValueError):
        sf.shape_at_angle(np.array([sf.fold()[1] + 1e-3]))


# --------------------------------------------------------------------------- p_eq(alpha)


@pytest.mark.parametrize("deg", [5, 15, 30, 45, 60, 80])
def test_equilibrium_load_against_shooting(deg):
    """Static release state: the weight at the tip, the sleeve balance imposed by shooting."""
    a = math.radians(deg)
    p_eq = sleeve_equilibrium_load(a)

    def eqs(z):
        k0, p = z
        # weight (0, -p) in the global frame, expressed in the sleeve frame (B = ell0 = 1)
        nx, ny = -p * math.cos(a), -p * math.sin(a)
        _, _, m, M0 = shoot(k0, 1.0, nx, ny)
        return [m, nx + M0**2 / 2.0]

    k0, p = solve(eqs, [(-math.sqrt(2 * math.cos(a) * p_eq), 0.9 * p_eq)])
    assert p == pytest.approx(p_eq, rel=1e-9)


def test_equilibrium_load_is_closed_form_inversion():
    for a in np.linspace(0.0, 1.5, 7):
        p = sleeve_equilibrium_load(a)
        assert float(_elliptic.clamp_angle(math.sqrt(p), math.pi / 2)) == pytest.approx(math.pi - a, abs=1e-12)


def test_equilibrium_load_limits_and_asymptotics():
    assert sleeve_equilibrium_load(0.0) == pytest.approx(K_HALF**2, rel=1e-15)
    assert sleeve_equilibrium_load(math.pi / 2) == pytest.approx(0.0, abs=1e-15)
    # eq. (13.2)_1: p_eq = K(K - sqrt(2) alpha) + O(alpha^2); the error ratio for alpha halved is 4.
    e = [sleeve_equilibrium_load(a) - K_HALF * (K_HALF - math.sqrt(2) * a) for a in (0.02, 0.01)]
    assert e[0] / e[1] == pytest.approx(4.0, rel=0.02)
    assert abs(e[1]) < 1e-4
    # eq. (13.2)_2: p_eq = (pi - 2 alpha) + o((pi - 2 alpha)^2)
    for d in (1e-2, 1e-3):
        err = sleeve_equilibrium_load((math.pi - d) / 2) - d
        assert abs(err) < 0.01 * d**2
    assert np.all(np.diff([sleeve_equilibrium_load(a) for a in np.linspace(0, math.pi / 2, 50)]) < 0)


@pytest.mark.parametrize("alpha", [-1e-9, math.pi / 2 + 1e-9, 2.0, np.nan, np.inf, "x"])
def test_equilibrium_load_rejects_bad_alpha(alpha):
    with pytest.raises(ValueError, match="alpha"):
        sleeve_equilibrium_load(alpha)
