"""Feed-sleeve mode (slide="feed") of ArmModel: static tip vs the elastica, the configurational force, divergence.

The set-up is that of SoftArmReach-v0: catapult_short strip, tip mass with load length
sqrt(B/P) = 0.1 m (P/Pcr = 4 l^2 / (pi^2 0.01 m^2)), 10 elements over the mid length 0.31 m
(h = 0.0295 m, so only 6.9 elements lie outside the sleeve at l = 0.203 m), rod length
l_max + 2h. The elastica (which neglects the rod weight, as the model does by default) is the
exact closed form ``stable_branch_state``; the comparison is on the branch the rod is on (the
nearer of primary and mirrored, which at alpha = pi with P > Pcr are mirror images), and the test
also asserts that it is the primary one, since the rod is rotated there from alpha = 0.

Measured (this file's settle, 4 s; 8 s gives the same to 1e-4): tip error / l = 0.021
(l = 0.203, 0.84 pi), 0.002 (0.33, pi/2), 0.021 (0.393, pi; 1.03 from the mirrored branch), and
0.002-0.010 at pi/2 over a whole cell of lengths l = 0.30 + k h / 6. With the former channel
(tapered over [-h, h] in the spatial sleeve coordinate): 0.124, 0.032, 0.81 (the channel caught
the outer rod bent back behind the exit plane) and 0.008-0.053. The locked clamp at the same h
gives 0.031-0.041 at (0.203, 0.84 pi), 0.010 at (0.31, pi/2) and 0.027 at (0.393, pi): the feed
mode is now at the resolution limit of the rod. Default run: ~15 s (2 workers, loaded box).
"""

import math

import numpy as np
import pytest
from conftest import requires_flex

from softarm_env.elastica import stable_branch_state
from softarm_env.models import ArmModel, Damping, SimulationDiverged
from softarm_env.models.params import PRESETS

pytestmark = requires_flex

BASE = PRESETS["catapult_short"]
LOAD_LENGTH = 0.1  # sqrt(B/P) [m]
TIP_MASS = BASE.bending_stiffness / (BASE.gravity * LOAD_LENGTH**2)
L_MID, L_MAX, N_EL = 0.31, 0.42, 10
H = L_MID / (N_EL + 0.5)


def load_ratio(ell):
    return 4.0 * TIP_MASS * BASE.gravity * ell**2 / (math.pi**2 * BASE.bending_stiffness)


def feed_arm(zeta=1.0, clamp_control="position", feed_control="position", **kw):
    prm = BASE.replace(length=L_MID, tip_mass=TIP_MASS, damping=Damping(1e-2, 5e-3, zeta))
    return ArmModel(
        prm,
        backend=None,
        n_elements=N_EL,
        slide="feed",
        clamp_control=clamp_control,
        feed_control=feed_control,
        rod_length=L_MAX + 2.0 * H,
        **kw,
    )


@pytest.fixture(scope="module")
def arm():
    return feed_arm()


def settle(arm, ell, alpha, t_end=4.0):
    """Feed held at ``ell``; clamp ramped 0 -> alpha by a half cosine over t_end/2, then held."""
    arm.reset(0.0, length=ell)
    arm.set_feed_target(ell)
    n = int(round(t_end / arm.timestep))
    for i in range(n):
        s = min(1.0, i / (0.5 * n))
        arm.set_clamp_target(alpha * 0.5 * (1.0 - math.cos(math.pi * s)))
        arm.step(1)
    arm.check()
    return arm.tip_position()


def branch_errors(tip, ell, alpha):
    """|tip - elastica| / l on the primary and (where it exists) the mirrored branch."""
    out = {}
    for branch in ("primary", "mirrored"):
        try:
            st = stable_branch_state(load_ratio(ell), alpha, branch=branch)
        except ValueError:  # alpha outside that branch's range
            continue
        out[branch] = float(np.hypot(tip[0] - float(st.x) * ell, tip[1] - float(st.y) * ell)) / ell
    return out


# (l [m], alpha/pi, tolerance / l): the cases of the environment helper's report (short l,
# alpha = pi/2, alpha = pi with P/Pcr = 6.3, where the rod bends back behind the exit plane).
# Tolerances: the rod's resolution (the locked clamp at the same h: 0.031-0.041 at (0.203, 0.84 pi),
# 0.010 at (0.31, pi/2), 0.027 at (0.393, pi)), not the exit.
CASES = [(0.203, 0.84, 0.03), (0.33, 0.5, 0.01), (0.393, 1.0, 0.03)]


@pytest.mark.parametrize("ell, alpha_pi, tol", CASES)
def test_feed_static_tip_matches_elastica(arm, ell, alpha_pi, tol):
    alpha = alpha_pi * math.pi
    tip = settle(arm, ell, alpha)
    assert arm.outer_length() == pytest.approx(ell, abs=1e-4)
    errs = branch_errors(tip, ell, alpha)
    on = min(errs, key=errs.get)
    assert on == "primary", errs
    assert errs[on] < tol, errs
    assert arm.out_of_plane() < 1e-6 * ell


def test_feed_static_tip_over_one_cell_of_lengths(arm):
    """The exit vertex sweeps a whole element cell: the bending length stays l (no O(h) jump)."""
    alpha = 0.5 * math.pi
    errs = []
    for k in range(6):
        ell = 0.30 + k * H / 6
        errs.append(branch_errors(settle(arm, ell, alpha), ell, alpha)["primary"])
    assert max(errs) < 0.015, errs


def test_feed_configurational_force_stays_stable_through_snaps():
    """Reach load, l = 0.393 m (P/Pcr = 6.3), clamp at 2 rad/s for 3 s (alpha to 1.9 pi, past the
    snap at ~1.7 pi), velocity-servo feed: no divergence; M_e^2 / (2B) is computed from the exit
    moment and, not being applied in feed mode, subtracted in the feed force reading."""
    arm = feed_arm(zeta=0.0, clamp_control="velocity", feed_control="velocity")
    assert arm.sleeve.configurational_force_on and not arm.sleeve.apply_configurational_force
    arm.reset(0.0, length=0.393)
    arm.set_clamp_target(2.0)
    arm.set_feed_target(0.0)
    peak = 0.0
    for _ in range(15):
        arm.step(100)
        assert not arm.is_unstable()
        f, me = arm.configurational_force(), arm.exit_moment()
        assert f == pytest.approx(me * me / (2.0 * arm.params.bending_stiffness), rel=1e-12)
        servo = arm._servo_force(arm._feed_act, arm._slide_qadr, arm._slide_dadr)
        assert arm.feed_force() == pytest.approx(servo - f, rel=1e-12, abs=1e-12)
        assert arm.data.qfrc_applied[arm._slide_dadr] == 0.0
        peak = max(peak, f)
    assert arm.clamp_angle() > 1.8 * math.pi
    # The moment of the tip load about the exit reaches ~P l: M^2 / 2B ~ (P l)^2 / 2B = 2 P here.
    assert peak > 1.0 * arm.params.load
    assert abs(arm.outer_length() - 0.393) < 0.01


def random_feed_run(apply, n_control=400, seed=0):
    """SoftArmReach-v0 actuation on ArmModel: velocity servos, random clamp (+-2 rad/s) and feed
    (+-0.2 m/s, cut to keep l in [0.2, 0.42] m) commands held for 10 physics steps each, with
    bursts to the limits, tip damper zeta = 0.5. Returns the control step of divergence or None."""
    arm = feed_arm(zeta=0.5, clamp_control="velocity", feed_control="velocity")
    arm.sleeve.apply_configurational_force = apply
    rng = np.random.default_rng(seed)
    arm.reset(0.0, length=0.3)
    dt = 10 * arm.timestep
    for i in range(n_control):
        a0, a1 = rng.uniform(-1.0, 1.0, 2) if i % 50 < 40 else (1.0, 1.0)
        ell = arm.outer_length()
        arm.set_clamp_target(2.0 * a0)
        arm.set_feed_target(min(max(min(max(0.2 * a1, (0.2 - ell) / dt), (L_MAX - ell) / dt), -0.2), 0.2))
        arm.step(10)
        if arm.is_unstable():
            return i
    return None


def test_feed_mode_configurational_force_applied_or_not_stays_finite():
    """Feed mode computes the force and, by default, only subtracts it in feed_force(); applied, it
    made this run diverge (at control step 45) until the servo joints got their armature
    (builder._servo_armature: the saturated feed servo chattered between its force limits). Both
    now stay finite for the 8 s. The free sleeve applies it."""
    prm = BASE.replace(length=L_MID, tip_mass=0.1)
    assert not ArmModel(prm, backend=None, n_elements=N_EL, slide="feed").sleeve.apply_configurational_force
    assert random_feed_run(apply=False) is None
    assert random_feed_run(apply=True) is None
    assert ArmModel(prm, backend=None, n_elements=N_EL, slide="free").sleeve.apply_configurational_force


@pytest.mark.parametrize("field", ["qvel", "qpos"])
def test_feed_divergence_is_detected(field):
    arm = feed_arm()
    arm.reset(0.3, length=0.3)
    arm.step(5)
    assert not arm.is_unstable()
    getattr(arm.data, field)[3] = np.nan  # MuJoCo flags it in the next step and resets the state
    arm.step()
    assert np.isfinite(arm.data.qpos).all()  # the auto-reset state is finite...
    assert arm.is_unstable()  # ...but the warning counter says what happened
    with pytest.raises(SimulationDiverged, match="diverged"):
        arm.check()
    arm.reset(0.0, length=0.3)  # reset clears the counters
    assert not arm.is_unstable()


def test_non_finite_state_without_a_step_is_detected():
    arm = feed_arm()
    arm.reset(0.0, length=0.3)
    arm.data.qvel[-1] = np.inf
    assert arm.is_unstable()
    arm.reset(0.0, length=0.3)
    arm.data.qpos[0] = np.nan
    assert arm.is_unstable()


def test_exit_profile_gives_the_compliance_of_the_missing_length():
    """k(xi) = B (h - c) / (h^3 c), c = xi - h/2: the first edge then turns about the last pinned
    vertex with stiffness B/h (its own bending cell) + k h^2 = B/c, the compliance of the free rod
    between the exit and the end of that cell."""
    from softarm_env.models.spring_channel import exit_profile

    b, h = BASE.bending_stiffness, H
    k_in = 1e3 * b / h**3
    x, k = exit_profile(b, h, k_in)
    assert np.interp(np.array([-5 * h, -h, 0.0, 0.5 * h]), x, k) == pytest.approx(k_in)
    xi = np.linspace(0.6, 1.45, 9) * h
    c = xi - 0.5 * h
    k_xi = np.interp(xi, x, k)
    assert k_xi == pytest.approx(b * (h - c) / (h**3 * c), rel=0.02)
    assert b / h + k_xi * h * h == pytest.approx(b / c, rel=0.02)
    assert np.interp(np.array([1.5 * h, 2 * h, 10 * h]), x, k) == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(k) <= 0.0)  # monotone, continuous to 0: no stiff spot outside the sleeve
