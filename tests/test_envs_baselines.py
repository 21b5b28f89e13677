"""The scripted baselines reach their documented scores on the environments' own metric."""

from __future__ import annotations

import math

import pytest

import softarm_env  # noqa: F401
from softarm_env.baselines import (
    CATAPULT_SCRIPTED_SCORE,
    REACH_SCRIPTED_SUCCESS,
    ElasticaCatapultPolicy,
    ElasticaReachPolicy,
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
