"""The ideal sleeve of the chain rod (models/ideal_sleeve.py) against the analysis of thesis Part II.

Bars: the held feed force within 3 % of P of the configurational prediction (eq. 10.27) at
(p, alpha) = (2, 45 deg), (1, 30 deg), (3, 20 deg) and two more points, at any position of the exit
between two hinges; release outcomes right at 0.5 and 1.5 p_tr for alpha = 15, 30, 45, 60 deg; the
simulated transition load within 5 % of ``transition_load`` (zeta = 0.04). Nothing of the analysis
enters the model: the exit force comes from the spring torques of the exit hinges.
"""

import math

import numpy as np
import pytest

from softarm_env.elastica import transition_load
from softarm_env.experiments import hold_in_sleeve, release_in_sleeve, simulated_transition_load
from softarm_env.models import ArmModel, ArmParams, Damping

FEED_TOL = 0.03  # of P
TIP_TOL = 5e-3  # of l0
P_TR_TOL = 0.05  # relative


@pytest.mark.parametrize("p, alpha_deg", [(2.0, 45), (1.0, 30), (3.0, 20), (0.5, 60), (4.0, 10)])
def test_held_feed_force_and_tip(p, alpha_deg):
    r = hold_in_sleeve(p, math.radians(alpha_deg), backend="chain", sleeve="ideal")
    assert r.feed_force == pytest.approx(r.predicted_feed_force, abs=FEED_TOL)
    assert np.hypot(*(r.tip - r.tip_predicted)) < TIP_TOL
    assert r.outer_length == pytest.approx(1.0, abs=1e-3)
    assert r.out_of_plane < 1e-6


@pytest.mark.parametrize("fraction", [0.1, 0.35, 0.6, 0.85])
def test_bending_length_is_l_wherever_the_exit_falls_between_hinges(fraction):
    """Shifting the rod by a fraction of a segment moves the exit across the hinges: same statics."""
    prm = ArmParams.from_p(2.0, preset="sleeve_pc_550")
    h = prm.length / 16
    r = hold_in_sleeve(2.0, math.radians(45), backend="chain", n_elements=16, rod_length=2 * prm.length + fraction * h)
    assert r.feed_force == pytest.approx(r.predicted_feed_force, abs=FEED_TOL)
    assert np.hypot(*(r.tip - r.tip_predicted)) < TIP_TOL


def test_exit_force_is_the_hinge_torque_law_and_nothing_else_is_applied():
    """Q = sum w_i M_i^2 / (2B) on the slide dof, from the exit hinges' springs; no other applied force."""
    prm = ArmParams.from_p(2.0, preset="sleeve_pc_550", damping=Damping(1e-2, 5e-3, 1.0))
    arm = ArmModel(prm, backend="chain", slide="free", n_elements=16)
    arm.reset(alpha=math.pi - math.radians(45))
    arm.step(300)
    slide = arm.model.jnt_dofadr[arm.model.joint("sleeve_slide").id]
    applied = arm.data.qfrc_applied.copy()
    assert applied[slide] == pytest.approx(arm.configurational_force(), rel=1e-12)
    applied[slide] = 0.0
    assert not applied.any() and not arm.data.xfrc_applied.any()
    assert arm.configurational_force() == pytest.approx(arm.exit_moment() ** 2 / (2 * prm.bending_stiffness), rel=0.05)
    assert arm.configurational_force() > 0.0


@pytest.mark.parametrize("alpha_deg", [15, 30, 45, 60])
def test_release_outcomes_below_and_above_the_transition(alpha_deg):
    a = math.radians(alpha_deg)
    p_tr = transition_load(a)
    assert release_in_sleeve(0.5 * p_tr, a, backend="chain").outcome == "injection"
    assert release_in_sleeve(1.5 * p_tr, a, backend="chain").outcome == "ejection"


def test_simulated_transition_load_at_45_degrees():
    a = math.radians(45)
    p_sim = simulated_transition_load(a, p_range=(1.0, 3.0), n_scan=5, rel_tol=0.02)
    assert p_sim == pytest.approx(transition_load(a), rel=P_TR_TOL)


@pytest.mark.slow
@pytest.mark.parametrize("alpha_deg", [15, 30, 45, 60])
def test_simulated_transition_load_sweep(alpha_deg):
    """Measured: +1.1 %, -1.3 %, -0.2 %, +0.8 % of the analytical 9.86, 3.74, 1.84, 0.946."""
    a = math.radians(alpha_deg)
    assert simulated_transition_load(a) == pytest.approx(transition_load(a), rel=P_TR_TOL)


def test_simulated_transition_load_rejects_bad_input():
    with pytest.raises(ValueError, match="alpha"):
        simulated_transition_load(float("nan"))
    with pytest.raises(ValueError, match="p_range"):
        simulated_transition_load(0.5, p_range=(3.0, 1.0))
