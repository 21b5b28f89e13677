"""The best open-loop Catapult throw of softarm_env.baselines (constant clamp speed + release step)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import softarm_env  # noqa: F401
from softarm_env.baselines import CATAPULT_SCRIPTED_SCORE, best_open_loop_throw, open_loop_throw, rigid_arm_throw
from softarm_env.envs import register_envs

ENV_ID = "SoftArmCatapult-v0"
# Full speed; release steps around the snap-back (alpha_s = 1.35 pi is passed after ~106 steps).
SMALL = dict(seeds=range(2), speeds=(1.0,), release_steps=(110, 120, 130, 140, 150), refine=0)


def _rigid_arm():
    register_envs()
    env = gym.make(ENV_ID)
    u = env.unwrapped
    x, _ = rigid_arm_throw(
        u.arm_length, u.max_clamp_speed, ground_depth=-u.ground_y / u.arm_length, gravity=u.arm.params.gravity
    )
    env.close()
    return x


@pytest.fixture(scope="module")
def small():
    return best_open_loop_throw(ENV_ID, load_ratio=3.0, **SMALL)


def test_small_grid_best_is_the_best_grid_point_and_replays(small):
    grid = np.array(small["grid"])
    assert grid.shape == (5, 3)
    assert sorted(grid[:, 1]) == [110, 120, 130, 140, 150]
    assert small["mean_landing_distance"] >= grid[:, 2].max()
    assert small["mean_landing_distance"] == pytest.approx(np.mean(small["landing_distances"]))
    assert small["episodes"] == 10 and small["seeds"] == [0, 1] and small["load_ratio"] == 3.0
    # the reported throw is what a fresh episode with that speed and release step gives
    register_envs()
    env = gym.make(ENV_ID, load_ratio_range=(3.0, 3.0))
    replay = [open_loop_throw(env, small["speed"], small["release_step"], s) for s in (0, 1)]
    env.close()
    assert replay == pytest.approx(small["landing_distances"], abs=1e-12)


def test_small_grid_beats_the_rigid_arm(small):
    assert small["mean_landing_distance"] > _rigid_arm()


def test_load_ratio_reaches_the_env():
    register_envs()
    env = gym.make(ENV_ID, load_ratio_range=(4.0, 4.0))
    env.reset(seed=0)
    assert env.unwrapped.load_ratio == 4.0
    at3 = open_loop_throw(gym.make(ENV_ID, load_ratio_range=(3.0, 3.0)), 1.0, 140, 0)
    r4 = best_open_loop_throw(ENV_ID, load_ratio=4.0, seeds=[0], speeds=(1.0,), release_steps=[140], refine=0)
    assert r4["load_ratio"] == 4.0
    assert r4["mean_landing_distance"] == pytest.approx(open_loop_throw(env, 1.0, 140, 0), abs=1e-12)
    assert r4["mean_landing_distance"] != pytest.approx(at3)
    env.close()
    with pytest.raises(ValueError, match="load_ratio"):
        best_open_loop_throw(ENV_ID, load_ratio=3.0, load_ratio_range=(3.0, 3.0))


@pytest.mark.slow
def test_full_search_beats_rigid_arm_and_scripted_score():
    best = best_open_loop_throw(ENV_ID, load_ratio=3.0)
    assert best["mean_landing_distance"] >= max(g[2] for g in best["grid"])
    assert best["mean_landing_distance"] > _rigid_arm()
    assert best["mean_landing_distance"] >= CATAPULT_SCRIPTED_SCORE
