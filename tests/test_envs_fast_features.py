"""The features of the -v1 configuration (synchronous observations) computed by cheaper code.

Reach and Sleeve read the quasi-static elastica tip from ``BranchSurface`` and Sleeve p_eq from
``EquilibriumLoadTable``, distances come from math.hypot and Sleeve p_tr from math.exp; each
feature must stay within the table's stated bound of the exact value the -v0 configuration
computes (which must stay the exact one, bit for bit). The divergence test of the -v1
configuration, MuJoCo's counters alone, must still end an episode whose state goes bad.
"""

import math

import gymnasium as gym
import numpy as np
import pytest

import softarm_env  # noqa: F401  (registration)
from softarm_env.elastica.clamp_fast import primary_tip_or_none
from softarm_env.elastica.sleeve_static import sleeve_equilibrium_load
from softarm_env.elastica.tables import BranchSurface, EquilibriumLoadTable, branch_prediction

TWO_PI = 2.0 * math.pi
N_STEPS = 120


def _rollout(env_id, seed, n=N_STEPS):
    """(info before the step's branch choice, info) pairs of a seeded random rollout; resets at episode ends."""
    env = gym.make(env_id)
    env.action_space.seed(seed)
    _, info = env.reset(seed=seed)
    out = []
    for _ in range(n):
        prev = info
        _, _, term, trunc, info = env.step(env.action_space.sample())
        if info["unstable"]:
            continue
        out.append((prev, info))
        if term or trunc:
            _, info = env.reset()
    env.close()
    return out


def _reach_case(info):
    ell = info["outer_length"]
    x, y = info["tip_position"]
    return info["load_ratio"], info["clamp_angle"], (x / ell, y / ell), ell


def _sleeve_case(info):
    ell = max(info["outer_length"], 1e-6)
    x, y = info["tip_position"]
    r = min(max(info["load"] * math.pi**2 / 4.0, 1e-9), 25.0)
    return r, info["clamp_angle"], (x / ell, y / ell), ell


CASES = {"SoftArmReach": _reach_case, "SoftArmSleeve": _sleeve_case}


def _exact_tips(r, alpha):
    """k -> exact primary-branch tip at alpha - 2 pi k, for the branches that exist."""
    out = {}
    for k in (-1, 0, 1):
        ak = alpha - TWO_PI * k
        if r <= 1.0 and k:
            continue
        if abs(ak) < TWO_PI or r <= 1.0:
            t = primary_tip_or_none(r, ak)
            if t is not None:
                out[k] = t
    return out


def _branch_of(info, tips, got):
    """The branch the env reported (Reach), or the exact branch nearest the env's tip (Sleeve: not reported)."""
    if "elastica_branch" in info:
        return info["elastica_branch"]
    return min(tips, key=lambda k: math.hypot(tips[k][0] - got[0], tips[k][1] - got[1]))


@pytest.mark.parametrize("task", sorted(CASES))
def test_v1_elastica_tip_within_the_table_bound(task):
    steps = _rollout(f"{task}-v1", seed=3)
    assert len(steps) > N_STEPS // 2
    worst, same_choice = 0.0, 0
    for prev, info in steps:
        r, alpha, tip, ell = CASES[task](info)
        got = np.asarray(info["elastica_tip"]) / ell
        tips = _exact_tips(r, alpha)
        k = _branch_of(info, tips, got)
        x, y = tips[k]
        worst = max(worst, math.hypot(got[0] - x, got[1] - y))
        if "elastica_branch" in info:  # the exact rule, from the same preferred branch
            same_choice += branch_prediction(r, alpha, tip, prefer=prev["elastica_branch"])[2] == k
    assert worst < BranchSurface.ERROR_BOUND, worst
    assert worst > 0.0  # the table answered, not the exact solve
    if task == "SoftArmReach":
        assert same_choice >= len(steps) - 2  # another branch only at a near tie


@pytest.mark.parametrize("task", sorted(CASES))
def test_v0_elastica_tip_is_the_exact_solve(task):
    for _, info in _rollout(f"{task}-v0", seed=4, n=40):
        r, alpha, tip, ell = CASES[task](info)
        px, py = info["elastica_tip"]
        tips = _exact_tips(r, alpha)
        x, y = tips[_branch_of(info, tips, (px / ell, py / ell))]
        assert (px, py) == (x * ell, y * ell)


def test_v1_sleeve_loads_and_distances():
    worst_peq = 0.0
    for _, info in _rollout("SoftArmSleeve-v1", seed=5):
        a = info["sleeve_angle"]
        exact = sleeve_equilibrium_load(a) if 0.0 <= a <= 0.5 * math.pi else 0.0
        worst_peq = max(worst_peq, abs(info["p_eq"] - exact))
        ell = info["outer_length"]
        want = float(np.hypot(*(info["tip_position"] - info["elastica_tip"]))) / ell
        assert info["verification_error"] == pytest.approx(want, rel=1e-14, abs=1e-300)
    assert worst_peq < EquilibriumLoadTable.ERROR_BOUND


def test_v1_sleeve_transition_load_is_the_spline():
    env = gym.make("SoftArmSleeve-v1").unwrapped
    v0 = gym.make("SoftArmSleeve-v0").unwrapped
    for a in np.linspace(0.3, 1.2, 37):
        assert env._p_tr(float(a)) == pytest.approx(v0._p_tr(float(a)), rel=1e-14)
    env.close()
    v0.close()


@pytest.mark.parametrize("env_id", ["SoftArmReach-v1", "SoftArmCatapult-v1", "SoftArmSleeve-v1"])
@pytest.mark.parametrize("what", ["qpos", "qvel"])
def test_v1_divergence_on_the_counters(env_id, what):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.step(np.zeros(env.action_space.shape, np.float32))
    getattr(env.unwrapped.data, what)[-1] = np.inf  # corrupted between two steps
    _, r, term, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert term and info["unstable"] and r == 0.0
    _, info = env.reset(seed=0)
    _, _, term, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert not info["unstable"]
    env.close()
