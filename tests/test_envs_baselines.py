"""The scripted baselines reach their documented scores on the environments' own metric."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize

import softarm_env  # noqa: F401
from softarm_env.baselines import (
    CATAPULT_SCRIPTED_SCORE,
    REACH_SCRIPTED_SUCCESS,
    SLEEVE_SCRIPTED_SUCCESS,
    ElasticaCatapultPolicy,
    ElasticaReachPolicy,
    SleeveEquilibriumPolicy,
    evaluate,
    rigid_arm_throw,
    sleeve_equilibrium_angle,
)
from softarm_env.elastica.sleeve_static import sleeve_equilibrium_load
from softarm_env.envs import register_envs

register_envs()
import gymnasium as gym  # noqa: E402


def test_rigid_arm_throw_limits():
    # omega -> 0: the mass drops from the hanging position, x = 0 at best from the side: x = l.
    x, a = rigid_arm_throw(1.0, 1e-6, ground_depth=2.0)
    assert x == pytest.approx(1.0, abs=1e-4) and a == pytest.approx(math.pi / 2, abs=1e-3)
    # Release from (0, 0) level with speed v at 45 deg onto a ground far below ~ range formula bound.
    x_fast, _ = rigid_arm_throw(1.0, 10.0, ground_depth=2.0)
    v = 10.0
    assert x_fast > v * v / 9.81  # at least the level-ground range v^2/g (ground is below the clamp)


def test_catapult_scripted_beats_rigid_arm():
    env = gym.make("SoftArmCatapult-v0")
    u = env.unwrapped
    m = evaluate(env, ElasticaCatapultPolicy(env), episodes=3, seed=0)
    rigid, _ = rigid_arm_throw(u.arm_length, u.max_clamp_speed, ground_depth=2.0)
    assert m["mean_landing_distance"] >= CATAPULT_SCRIPTED_SCORE
    assert m["mean_landing_distance"] > 2.0 * rigid
    env.close()


def test_reach_scripted_policy_success_rate():
    env = gym.make("SoftArmReach-v0")
    m = evaluate(env, ElasticaReachPolicy(env), episodes=8, seed=0)
    assert m["success_rate"] >= REACH_SCRIPTED_SUCCESS
    env.close()


@pytest.mark.parametrize("alpha", [0.05, 0.3, 0.7854, 1.2, 1.5])
def test_sleeve_equilibrium_angle_inverts_p_eq(alpha):
    assert sleeve_equilibrium_angle(sleeve_equilibrium_load(alpha)) == pytest.approx(alpha, abs=1e-9)


def test_sleeve_scripted_policy_holds_the_rod():
    env = gym.make("SoftArmSleeve-v1")
    held = evaluate(env, SleeveEquilibriumPolicy(env), episodes=4, seed=0)
    # The same episodes with the sleeve left at its release inclination: all are lost, so the
    # documented share is more than the releases give by themselves.
    fixed = evaluate(env, lambda obs: np.zeros(1, dtype=np.float32), episodes=4, seed=0)
    env.close()
    assert held["success_rate"] >= SLEEVE_SCRIPTED_SUCCESS
    assert fixed["success_rate"] < SLEEVE_SCRIPTED_SUCCESS


@pytest.mark.parametrize("p, alpha", [(2.0, 0.6), (1.2, 1.0)])
def test_sleeve_policy_model_rests_at_p_eq_and_is_unstable(p, alpha):
    """The policy's massless-rod model balances the weight exactly at the thesis' p_eq(alpha), and
    a fixed sleeve ejects a tip put slightly further out and injects one put slightly further in."""
    env = gym.make("SoftArmSleeve-v1")
    policy = SleeveEquilibriumPolicy(env)
    env.close()
    policy._start_episode(p)

    def net_force(r):
        fx, fy, *_ = policy._rod(np.array([r[0]]), np.array([r[1]]), alpha)
        return [fx[0], fy[0] - 1.0]

    guess = alpha + 0.5  # the tip hangs clockwise of the sleeve axis
    x, y = optimize.fsolve(net_force, [math.sin(guess), math.cos(guess)], xtol=1e-12)
    _, _, ell, *_ = policy._rod(np.array([x]), np.array([y]), alpha)
    assert p * ell[0] ** 2 == pytest.approx(sleeve_equilibrium_load(alpha), rel=1e-5)
    fixed = np.full((50, 1), alpha)
    rest, _ = policy.predict((x, y, 0.0, 0.0, alpha, 0.0), fixed)
    assert np.abs(rest - ell[0]).max() < 1e-9
    out, _ = policy.predict((1.01 * x, 1.01 * y, 0.0, 0.0, alpha, 0.0), fixed)
    inside, _ = policy.predict((0.99 * x, 0.99 * y, 0.0, 0.0, alpha, 0.0), fixed)
    assert out[-1, 0] > out[0, 0] > ell[0] > inside[0, 0] > inside[-1, 0]
