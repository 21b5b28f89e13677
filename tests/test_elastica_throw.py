"""The predicted farthest throw and best arm length (softarm_env.elastica.throw) against an
independent numerical solution of the same model, its limits and its scaling.

The oracle shares no code with the module: the fold is found by shooting the elastica
psi'' = omega_l^2 sin psi from the free end (scipy's DOP853) and maximising the clamp angle over
the tip angle; the release is optimised numerically over the release point (radius and polar
angle) and the launch angle, with the flight time from the kinematics of a projectile.
"""

import math

import numpy as np
import pytest
from scipy import integrate, optimize

from softarm_env.elastica import optimal_throw_length, predicted_throw
from softarm_env.elastica.throw import THROW_LOAD_RATIO_RANGE

# The SoftArmCatapult-v1 device at its reference length (catapult_short preset at P/Pcr = 3):
# B [N m^2], P [N], ground H = 2 l0 [m], motor limit [rad/s].
B, P, L0 = 0.1321875, 8.220783438998108, 0.345
H, OMEGA, G = 2.0 * L0, 2.0, 9.81


def _shoot(r, psi_tip):
    """Integrate from the free end (psi = psi_tip, psi' = 0) to the clamp, s/l from 1 to 0.

    Returns (alpha, tip - clamp (x, y) / l, bending energy l / B)."""
    w2 = 0.25 * math.pi**2 * r  # omega_l^2 = P l^2 / B

    def rhs(s, z):
        psi, dpsi = z[0], z[1]
        return [dpsi, w2 * math.sin(psi), math.sin(psi), -math.cos(psi), 0.5 * dpsi * dpsi]

    sol = integrate.solve_ivp(rhs, (1.0, 0.0), [psi_tip, 0.0, 0.0, 0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-13)
    psi0, _, x, y, u = sol.y[:, -1]
    # Integrated backwards: the clamp sits at -(x, y) from the tip and the energy came out negative.
    return psi0, np.array([-x, -y]), -u


def _oracle_fold(r):
    """(V_f / (P l), tip (x, y) / l) of the configuration at the first maximum of alpha(psi_tip)."""
    grid = np.linspace(1e-4, math.pi - 1e-4, 60)
    alphas = np.array([_shoot(r, p)[0] for p in grid])
    i = int(np.flatnonzero((alphas[1:-1] >= alphas[:-2]) & (alphas[1:-1] >= alphas[2:]))[0]) + 1
    psi = optimize.minimize_scalar(
        lambda p: -_shoot(r, p)[0], bounds=(grid[i - 1], grid[i + 1]), method="bounded", options={"xatol": 1e-12}
    ).x
    _, tip, u = _shoot(r, psi)
    w2 = 0.25 * math.pi**2 * r
    return (u + w2 * tip[1]) / w2, tip  # (bending + P y) / (P l), with P l / (B / l) = omega_l^2


def _oracle_throw(ell, omega=OMEGA, ground=H):
    """Farthest landing x [m] of the model, optimised over (release radius, polar angle, launch angle)."""
    r = 4.0 * P * ell * ell / (math.pi**2 * B)
    v_f, q_f = _oracle_fold(r)
    e = v_f * ell + (omega * np.hypot(*q_f) * ell) ** 2 / (2.0 * G)

    def landing(z):
        rho, phi, beta = z
        x0, y0 = rho * ell * math.sin(phi), -rho * ell * math.cos(phi)
        v = math.sqrt(2.0 * G * max(e - y0, 0.0))
        vy = v * math.sin(beta)
        t = (vy + math.sqrt(vy * vy + 2.0 * G * (y0 + ground))) / G
        return x0 + v * math.cos(beta) * t

    best = optimize.minimize(
        lambda z: -landing(z),
        x0=[0.9, 0.25 * math.pi, 0.25 * math.pi],
        bounds=[(0.0, 1.0), (-math.pi, math.pi), (-0.5 * math.pi, 0.5 * math.pi)],
        method="L-BFGS-B",
        options={"ftol": 1e-15, "gtol": 1e-11},
    )
    return -best.fun, best.x


@pytest.mark.parametrize("ratio", [1.5, 3.0, 8.0])
def test_predicted_throw_matches_the_oracle(ratio):
    ell = L0 * math.sqrt(ratio / 3.0)
    got = predicted_throw(ell, B, P, H, OMEGA, G)
    ref, (rho, phi, beta) = _oracle_throw(ell)
    assert got.load_ratio == pytest.approx(ratio, rel=1e-12)
    assert got.distance == pytest.approx(ref, rel=1e-7)
    # The best release is on the edge of the disc, moving along its tangent (a swinging straight rod).
    assert rho == pytest.approx(1.0, abs=1e-6)
    assert got.release_polar_angle == pytest.approx(phi, abs=1e-4)
    assert got.release_elevation == pytest.approx(beta, abs=1e-4)
    assert got.release_elevation == pytest.approx(got.release_polar_angle, abs=1e-9)


def test_predicted_flight_lands_where_integrated():
    """The closed-form range against an integrated projectile from the predicted release state."""
    got = predicted_throw(L0, B, P, H, OMEGA, G)
    v = got.release_speed * np.array([math.cos(got.release_elevation), math.sin(got.release_elevation)])

    def ground(t, z):
        return z[1] + H

    ground.terminal, ground.direction = True, -1
    sol = integrate.solve_ivp(
        lambda t, z: [z[2], z[3], 0.0, -G], (0.0, 10.0), [*got.release_point, *v], events=ground, rtol=1e-12, atol=1e-14
    )
    assert sol.y_events[0][0][0] == pytest.approx(got.distance, rel=1e-9)


def test_energy_head_is_the_fold_energy_plus_the_motor():
    """e = V_f / P + (omega |q_f|)^2 / (2 g), and E_R / P = (V_f - V_d) / P < e - y_d."""
    ell = L0
    v_f, q_f = _oracle_fold(3.0)
    got = predicted_throw(ell, B, P, H, OMEGA, G)
    assert got.energy_head == pytest.approx(v_f * ell + (OMEGA * np.hypot(*q_f) * ell) ** 2 / (2 * G), rel=1e-8)
    still = predicted_throw(ell, B, P, H, 0.0, G)
    assert still.energy_head == pytest.approx(v_f * ell, rel=1e-8)
    assert 0.0 < got.energy_release < got.energy_head + ell


def test_optimal_length_is_the_oracles_maximum():
    """The oracle's distance at l* beats its distance at l* (1 +- 2 %), and equals the module's there."""
    best = optimal_throw_length(B, P, H, OMEGA, G)
    assert not best.at_bound
    at, _ = _oracle_throw(best.length)
    assert best.distance == pytest.approx(at, rel=1e-7)
    for f in (0.98, 1.02):
        assert _oracle_throw(f * best.length)[0] < at
    # Recorded values of the device (docs/validation.md).
    assert best.length == pytest.approx(0.643, abs=2e-3)
    assert best.distance == pytest.approx(2.284, abs=2e-3)


@pytest.mark.slow
def test_optimal_length_against_the_oracles_own_search():
    best = optimal_throw_length(B, P, H, OMEGA, G)
    res = optimize.minimize_scalar(
        lambda v: -_oracle_throw(v)[0], bounds=(0.5, 0.689), method="bounded", options={"xatol": 1e-5}
    )
    # The curve is flat at its top (d^2 R / dl^2 small), so the lengths agree less closely than the distances.
    assert -res.fun == pytest.approx(best.distance, rel=1e-7)
    assert res.x == pytest.approx(best.length, abs=2e-3)


def test_depends_only_on_the_dimensionless_groups():
    """l* / l_P and R / l_P depend only on H / l_P and omega^2 l_P / g: scale l_P by s at fixed g."""
    s = 1.7
    a = optimal_throw_length(B, P, H, OMEGA, G)
    b = optimal_throw_length(B * s * s, P, H * s, OMEGA / math.sqrt(s), G)
    assert b.length == pytest.approx(s * a.length, rel=1e-6)
    assert b.distance == pytest.approx(s * a.distance, rel=1e-9)
    c = optimal_throw_length(B * 3.0, P * 3.0, H, OMEGA, G)  # same l_P, heavier load: nothing changes
    assert c.length == pytest.approx(a.length, rel=1e-6)
    assert c.distance == pytest.approx(a.distance, rel=1e-9)


def test_limits():
    # Just above Pcr the fold is the straight rod pointing up: no bending, e = l (+ the motor's
    # (omega l)^2 / 2 g), and almost no released energy.
    ell = 0.5 * math.pi * math.sqrt(B / P * THROW_LOAD_RATIO_RANGE[0])
    near = predicted_throw(ell, B, P, H, 0.0, G)
    assert near.energy_head == pytest.approx(ell, rel=2e-2)
    assert near.energy_release < 1e-3 * ell
    # A deep ground: the release moves to the bottom of the circle (phi -> 0), where the speed is
    # largest, and R -> 2 sqrt((e + l)(e + H)).
    deep = predicted_throw(L0, B, P, 1e4, OMEGA, G)
    assert deep.release_polar_angle < 0.05
    assert deep.distance == pytest.approx(2.0 * math.sqrt((deep.energy_head + L0) * (deep.energy_head + 1e4)), rel=1e-4)
    # A heavy load folds so low that the energy head is negative: the points above y = e are out of
    # reach, and the best release is still the best reachable point of a dense scan.
    ell = 0.5 * math.pi * math.sqrt(B / P * 100.0)
    heavy = predicted_throw(ell, B, P, 3.0 * ell, 0.0, G)
    assert heavy.energy_head < 0.0
    phi = np.linspace(0.0, 0.5 * math.pi, 200001)
    kinetic = heavy.energy_head + ell * np.cos(phi)
    scan = np.where(
        kinetic >= 0.0, ell * np.sin(phi) + 2.0 * np.sqrt(np.abs(kinetic) * (heavy.energy_head + 3 * ell)), -1
    )
    assert heavy.distance == pytest.approx(scan.max(), rel=1e-9)
    assert heavy.release_point[1] <= heavy.energy_head
    # The motor only adds energy: a faster one throws farther.
    d = [predicted_throw(L0, B, P, H, w, G).distance for w in (0.0, 1.0, 2.0, 4.0)]
    assert all(np.diff(d) > 0)


def test_search_range():
    sub = optimal_throw_length(B, P, H, OMEGA, G, length_range=(0.3, 0.5))
    assert sub.at_bound and sub.length == pytest.approx(0.5, rel=1e-12)  # the curve still rises at 0.5 m
    assert sub.length_range == (0.3, 0.5)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(bending_stiffness=0.0), "bending_stiffness"),
        (dict(tip_load=-1.0), "tip_load"),
        (dict(ground_depth=float("nan")), "ground_depth"),
        (dict(max_clamp_speed=-0.1), "max_clamp_speed"),
        (dict(gravity=0.0), "gravity"),
        (dict(ground_depth=0.1), "ground_depth"),  # shallower than the shortest arm that snaps (0.2 m)
        (dict(length_range=(0.3,)), "length_range"),
        (dict(length_range=(0.5, 0.3)), "length_range[1]"),
        (dict(length_range=(0.3, 0.8)), "length_range[1]"),  # below the ground
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    args = dict(bending_stiffness=B, tip_load=P, ground_depth=H, max_clamp_speed=OMEGA)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name.replace("[", r"\[").replace("]", r"\]")):
        optimal_throw_length(**args)


@pytest.mark.parametrize("length", [0.1, 0.69, 0.9, "0.3"])
def test_bad_length(length):
    with pytest.raises(ValueError, match="length"):
        predicted_throw(length, B, P, H, OMEGA)
