"""The massless-rod model of the snap-back (thesis ch. 6.1), against the elastica and beam theory.

Its statics are checked against the elliptic-integral elastica of ``clamp_fast`` (an independent
solution of eq. 3.3) and the linear cantilever; its dynamics against the quasi-static snap angle
here, and against the MuJoCo chain and flex rods in tests/test_models_chain.py (slow).
"""

import math

import numpy as np
import pytest

from softarm_env.elastica.clamp import snap_angle
from softarm_env.elastica.clamp_fast import stable_branch_state
from softarm_env.elastica.massless import _shoot, _static_state, massless_rod_rotation, tip_load
from softarm_env.models import ArmParams

CASES = [(0.5, 1.0), (1.5, 2.5), (3.0, 3.5), (5.0, 4.5)]


@pytest.mark.parametrize(("load_ratio", "alpha"), CASES)
def test_static_state_is_the_elliptic_integral_elastica(load_ratio, alpha):
    zeta = 0.25 * math.pi**2 * load_ratio
    kappa0, (x, y) = _static_state(zeta, alpha)
    st = stable_branch_state(load_ratio, alpha)
    assert abs(x - float(st.x)) < 1e-6 and abs(y - float(st.y)) < 1e-6
    assert kappa0 / zeta == pytest.approx(float(st.clamp_moment), abs=1e-6)  # M(0) / (P l), eq. 4.4


@pytest.mark.parametrize(("load_ratio", "alpha"), CASES)
def test_the_tip_load_of_a_static_tip_is_the_weight(load_ratio, alpha):
    """Inverting the elastica at the static tip gives back the dead load q = (0, -zeta)."""
    zeta = 0.25 * math.pi**2 * load_ratio
    kappa0, tip = _static_state(zeta, alpha)
    (qx, qy, k0), _ = tip_load(alpha, tip, [0.3, -0.8 * zeta, 0.9 * kappa0])
    assert abs(qx) < 1e-6 and qy == pytest.approx(-zeta, abs=1e-6) and k0 == pytest.approx(kappa0, abs=1e-6)


def test_small_tip_load_deflects_the_cantilever_by_q_over_3():
    """Linear beam theory: a transverse tip load Q deflects a cantilever by Q l^3 / (3 B)."""
    q = 1e-4
    theta0 = -0.5 * math.pi  # hanging straight down (alpha = 0)
    k = -q  # theta'(0) = -q l for the linear beam; one Newton step on theta'(1) = 0 refines it
    for _ in range(3):
        k1 = _shoot(theta0, k, q, 0.0)[2]
        k -= k1 * 1e-9 / (_shoot(theta0, k + 1e-9, q, 0.0)[2] - k1)
    x, y, _ = _shoot(theta0, k, q, 0.0)
    assert x == pytest.approx(q / 3.0, rel=1e-3) and y == pytest.approx(-1.0, abs=1e-6)


def test_the_clamp_compliance_takes_the_axial_load():
    """A straight hanging rod stretched by delta along its axis carries q = kappa_c delta there."""
    kappa_c, delta = 310.0, 2e-3
    (qx, qy, k0), _ = tip_load(0.0, (0.0, -1.0 - delta), [0.0, -0.5, 0.0], kappa_c)
    assert abs(qx) < 1e-8 and abs(k0) < 1e-8 and qy == pytest.approx(-kappa_c * delta, rel=1e-8)


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="omega_t0"):
        massless_rod_rotation(1.5, 3.0, 3.5, 0.0)
    with pytest.raises(ValueError, match="alpha_end"):
        massless_rod_rotation(1.5, 3.0, 2.0, 0.005)
    with pytest.raises(ValueError, match="ramp_t0"):
        massless_rod_rotation(1.5, 3.0, 3.5, 0.005, ramp_t0=-1.0)
    with pytest.raises(ValueError, match="load_ratio"):
        massless_rod_rotation(float("nan"), 3.0, 3.5, 0.005)


def test_slow_rotation_snaps_just_past_the_static_snap_angle():
    """P/Pcr = 5 at the experiment's clamp speed: the mass leaves the quasi-static branch within
    0.01 pi after alpha_s (the fold's slow divergence delays it), and - as in the thesis above
    P/Pcr ~ 2 - the first-mode elastica is lost soon after (t_lost)."""
    r = 5.0
    a_s = snap_angle(r)
    p = ArmParams.from_load_ratio(r, preset="catapult_short")
    t0 = math.sqrt(p.tip_mass * p.length**3 / p.bending_stiffness)  # T0 of eq. 6.4 [s]
    run = massless_rod_rotation(r, a_s - 0.01 * math.pi, a_s + 0.04 * math.pi, omega_t0=0.014 * t0)
    before = run.alpha < a_s - 0.002 * math.pi
    assert run.tip_acceleration[before].max() < 0.005  # quasi-static until the fold
    onset = run.alpha[np.flatnonzero(run.tip_acceleration > 0.005)[0]]
    assert a_s <= onset < a_s + 0.01 * math.pi
    assert run.t_lost is not None and run.alpha[-1] > onset
