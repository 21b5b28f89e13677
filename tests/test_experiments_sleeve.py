"""Sliding-sleeve experiments on the -v0 flex rod and its spring channel against the analysis (thesis Part II).

The chain rod and its ideal sleeve, the default, have their own bars in tests/test_models_sleeve_ideal.py.

Configurational force: the feed force that holds the rod is P cos(alpha) - M^2/(2B) within 3 % of P
(M from the closed-form elastica, and, once present, the analytical module's M^2/(2B)).
Release: the outcome at 0.5 and 1.5 p_tr matches the analytical massless-rod model.
"""

import math

import pytest

from softarm_env.elastica import sleeve
from softarm_env.experiments import hold_in_sleeve, predicted_feed_force, release_in_sleeve

FEED_TOL = 0.03  # of P
P_TR = {15: 9.87, 30: 3.74, 45: 1.84, 60: 0.946}  # thesis ch. 13 (docs/design.md)


def test_prediction_uses_the_configurational_force_of_the_analytical_module():
    p, alpha = 2.0, math.radians(45)
    pred, _, m = predicted_feed_force(p, alpha)
    # In units of P (B = 1, l0 = 1, P = p): M^2/(2B) / P with M = m P l0.
    assert pred == pytest.approx(math.cos(alpha) - sleeve.configurational_force(m * p, 1.0) / p, rel=1e-12)


@pytest.mark.parametrize("p, alpha_deg", [(2.0, 45.0), (1.0, 30.0)])
def test_feed_force_matches_configurational_prediction(p, alpha_deg):
    r = hold_in_sleeve(p, math.radians(alpha_deg), backend=None)
    assert abs(r.feed_force - r.predicted_feed_force) < FEED_TOL, (r.feed_force, r.predicted_feed_force)
    assert abs(r.tip[0] - r.tip_predicted[0]) < 5e-3 and abs(r.tip[1] - r.tip_predicted[1]) < 1e-2
    assert r.outer_length == pytest.approx(1.0, abs=1e-3)
    assert r.out_of_plane < 1e-6


@pytest.mark.slow
@pytest.mark.parametrize("p, alpha_deg", [(0.5, 15.0), (3.0, 20.0), (1.5, 60.0), (0.8, 75.0), (4.0, 10.0)])
def test_feed_force_sweep(p, alpha_deg):
    r = hold_in_sleeve(p, math.radians(alpha_deg), backend=None)
    assert abs(r.feed_force - r.predicted_feed_force) < FEED_TOL, (r.feed_force, r.predicted_feed_force)


def _check_release(alpha_deg, factor):
    p = factor * P_TR[alpha_deg]
    alpha = math.radians(alpha_deg)
    sim = release_in_sleeve(p, alpha, backend=None)
    ref = sleeve.simulate_release(p, alpha)
    assert sim.outcome == ref.outcome, f"alpha={alpha_deg} deg, p={p:.3f}: sim {sim.outcome}, analysis {ref.outcome}"
    assert sim.outcome == ("injection" if factor < 1 else "ejection")
    assert sim.out_of_plane < 1e-6


@pytest.mark.parametrize("factor", [0.5, 1.5])
def test_release_outcome_45deg(factor):
    _check_release(45, factor)


@pytest.mark.slow
@pytest.mark.parametrize("alpha_deg", [15, 30, 60])
@pytest.mark.parametrize("factor", [0.5, 1.5])
def test_release_outcome_sweep(alpha_deg, factor):
    _check_release(alpha_deg, factor)


def test_invalid_sleeve_arguments():
    with pytest.raises(ValueError, match="alpha"):
        hold_in_sleeve(1.0, -0.1)
    with pytest.raises(ValueError, match="p"):
        release_in_sleeve(-1.0, 0.3)
    with pytest.raises(ValueError, match="damping_ratio"):
        release_in_sleeve(1.0, 0.3, damping_ratio=-0.1)
